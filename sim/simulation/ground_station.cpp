#include "fssim/simulation/ground_station.hpp"

#include <utility>

namespace fssim {

GroundStation::GroundStation(const CommandPlan* plan, const Eigen::VectorXd& q_initial,
                             long steps_per_tick, double dt, std::vector<char> loop_links)
    : plan_(plan),
      q0_(q_initial.data(), q_initial.data() + q_initial.size()),
      loop_links_(std::move(loop_links)),
      steps_per_tick_(steps_per_tick),
      h_(static_cast<double>(steps_per_tick) * dt) {
  reset();
}

void GroundStation::reset() {
  q_heard_ = q0_;
  t_heard_.assign(q0_.size(), -1.0);
}

double GroundStation::command(int link, double t) const {
  if (!plan_) return 0.0;
  return groundStationCommand(*plan_, link, t, h_, q_heard_[static_cast<std::size_t>(link)]);
}

void GroundStation::receive(int link, double t_sent, double position) {
  const auto i = static_cast<std::size_t>(link);
  if (t_sent > t_heard_[i]) {  // a reordered older datagram does not override a newer one
    t_heard_[i] = t_sent;
    q_heard_[i] = position;
  }
}

}  // namespace fssim
