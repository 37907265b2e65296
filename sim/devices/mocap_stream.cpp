#include "fssim/devices/mocap_stream.hpp"

#include <cmath>
#include <stdexcept>

namespace fssim::devices {

namespace {
// Schedules compare times with this slack so that j / rate lands on its physics step [s].
constexpr double kTimeEps = 1e-9;
}  // namespace

MocapStream::MocapStream(const CompiledModel& cm, const MocapConfig& noise, double rate_hz,
                         double latency, uint64_t seed)
    : mocap_(cm, noise, seed, kStream), rate_(rate_hz), latency_(latency) {
  if (!(rate_hz > 0.0) || !(latency >= 0.0))
    throw std::invalid_argument("MocapStream: rate must be positive and latency non-negative");
  // Frames in flight: those captured within one latency, the newest delivered one, one spare.
  const int cap = static_cast<int>(std::ceil(latency * rate_hz)) + 3;
  ring_.resize(static_cast<std::size_t>(cap));
  // Sized once: a capture then reuses each frame's storage.
  for (MocapSample& s : ring_) s.ee.resize(cm.index().ee_site.size());
}

void MocapStream::update(const mjModel* m, const mjData* d) {
  const double t = d->time;
  const int cap = static_cast<int>(ring_.size());
  // Deliver first: a frame with zero latency arrives in the step it is captured.
  auto deliver = [&] {
    while (count_ > 0 && ring_[static_cast<std::size_t>(head_)].t + latency_ <= t + kTimeEps) {
      latest_ = head_;
      head_ = (head_ + 1) % cap;
      --count_;
    }
  };
  deliver();
  if (t + kTimeEps >= static_cast<double>(next_frame_) / rate_) {
    if (count_ + 2 > cap) throw std::logic_error("MocapStream: frame buffer overrun");
    const int slot = (head_ + count_) % cap;
    mocap_.capture(m, d, ring_[static_cast<std::size_t>(slot)]);
    ring_[static_cast<std::size_t>(slot)].t = t;
    ++count_;
    while (static_cast<double>(next_frame_) / rate_ <= t + kTimeEps) ++next_frame_;
    deliver();
  }
}

}  // namespace fssim::devices
