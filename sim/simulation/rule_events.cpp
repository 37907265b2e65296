// The 85 deg rule's events as summary.json writes them (rule_events.hpp).
#include "fssim/simulation/rule_events.hpp"

namespace fssim {

nlohmann::json ruleEventJson(const Testbed& tb, const devices::CommandEvent& e) {
  return {{"t", e.t},
          {"link", tb.links[static_cast<std::size_t>(e.link)].name},
          {"kind", e.kind == devices::CommandEvent::Kind::Refused ? "refused" : "limit_stop"}};
}

}  // namespace fssim
