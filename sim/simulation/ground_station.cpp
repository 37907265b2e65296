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
}

double GroundStation::command(int link, double t) const {
  if (!plan_) return 0.0;
  return groundStationCommand(*plan_, link, t, h_, q_heard_[static_cast<std::size_t>(link)]);
}

void GroundStation::receive(int link, double position) {
  // The last datagram to arrive: the packet carries no send time or sequence number, so a real
  // ground station cannot tell a held-back older datagram from a newer one.
  q_heard_[static_cast<std::size_t>(link)] = position;
}

}  // namespace fssim
