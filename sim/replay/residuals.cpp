// Residual statistics of a replay (residuals.hpp).
#include "replay/residuals.hpp"

#include <algorithm>

namespace fssim::replay {

ResidualStats::ResidualStats(std::vector<std::string> quantities)
    : names_(std::move(quantities)), acc_(names_.size()) {}

void ResidualStats::add(std::size_t q, double r, bool maneuvering) {
  for (const std::size_t s : {std::size_t{0}, std::size_t{maneuvering ? 1u : 2u}}) {
    Acc& a = acc_[q][s];
    ++a.n;
    a.max_abs = std::max(a.max_abs, std::abs(r));
    a.sum_sq += r * r;
  }
}

nlohmann::ordered_json ResidualStats::json() const {
  static constexpr const char* kSeg[3] = {"all", "maneuvering", "coasting"};
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (std::size_t q = 0; q < names_.size(); ++q) {
    nlohmann::ordered_json per;
    for (std::size_t s = 0; s < 3; ++s) {
      const Acc& a = acc_[q][s];
      per[kSeg[s]] = {{"n", a.n},
                      {"max_abs", a.max_abs},
                      {"rms", a.n ? std::sqrt(a.sum_sq / static_cast<double>(a.n)) : 0.0}};
    }
    j[names_[q]] = per;
  }
  return j;
}

void Segments::at(double t, bool maneuvering) {
  if (starts_.empty() || starts_.back().second != maneuvering) starts_.emplace_back(t, maneuvering);
}

nlohmann::ordered_json Segments::json(double t_end) const {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < starts_.size(); ++i)
    j.push_back({{"kind", starts_[i].second ? "maneuvering" : "coasting"},
                 {"from_s", starts_[i].first},
                 {"to_s", i + 1 < starts_.size() ? starts_[i + 1].first : t_end}});
  return j;
}

}  // namespace fssim::replay
