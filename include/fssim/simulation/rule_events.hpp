#pragma once
/// @file rule_events.hpp
/// @brief The 85 deg firmware rule's events (docs/FIRMWARE.md): which command events are the
/// rule's, and how one is written, in summary.json's `rule_events` and in the live viewer's feed
/// (docs/VIEWER.md) alike.

#include <nlohmann/json.hpp>

#include "fssim/devices/firmware.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim {

/// True for the rule's events: a command refused at a tick (|q| beyond the limit) or the link
/// stopped at its limit (CommandEvent::Kind::Refused, LimitStop), the first of each kind in an
/// episode beyond the limit (CommandEvent::repeat): a link held there by zero-velocity commands
/// logs one refusal, not one per tick.
inline bool isRuleEvent(const devices::CommandEvent& e) {
  return (e.kind == devices::CommandEvent::Kind::Refused ||
          e.kind == devices::CommandEvent::Kind::LimitStop) &&
         !e.repeat;
}

/// One rule event as an element of summary.json's `rule_events`: `{"kind": "refused" |
/// "limit_stop", "link": <the testbed link's name>, "t": <the firmware tick [s]>}`.
nlohmann::json ruleEventJson(const Testbed& tb, const devices::CommandEvent& e);

}  // namespace fssim
