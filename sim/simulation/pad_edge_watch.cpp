#include "fssim/simulation/pad_edge_watch.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fssim {

PadEdgeWatch::PadEdgeWatch(const Simulation& sim)
    : active_(sim.model().options().bearing == BearingModel::Contact),
      half_(sim.model().testbed().table_size / 2) {
  const ModelIndex& ix = sim.model().index();
  site_ = ix.base_pad_site;
  site_.insert(site_.end(), ix.link_pad_site.begin(), ix.link_pad_site.end());
}

void PadEdgeWatch::check(const Simulation& sim) {
  if (!active_ || hit_ >= 0) return;
  const mjtNum* site_xpos = sim.data()->site_xpos;
  for (std::size_t k = 0; k < site_.size(); ++k) {
    const mjtNum* p = site_xpos + 3 * site_[k];
    if (std::abs(p[0]) > half_.x() || std::abs(p[1]) > half_.y()) {
      hit_ = static_cast<int>(k);
      t_hit_ = sim.time();
      p_I_hit_ = Eigen::Vector2d(p[0], p[1]);
      return;
    }
  }
}

void PadEdgeWatch::flag(const Testbed& tb, std::vector<std::string>& flags) const {
  if (hit_ < 0) return;
  const std::size_t nb = tb.base.pads.size();
  const std::size_t k = static_cast<std::size_t>(hit_);
  const std::string which = k < nb ? fmt::format("base pad {}", k)
                                   : fmt::format("the pad of link '{}'", tb.links[k - nb].name);
  flags.push_back(fmt::format(
      "{} left the {} m x {} m table at t = {:.6g} s (centre at x {:.4f} m, y {:.4f} m): "
      "contact bearings do not model the table's edge",
      which, tb.table_size.x(), tb.table_size.y(), t_hit_, p_I_hit_.x(), p_I_hit_.y()));
}

}  // namespace fssim
