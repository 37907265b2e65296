#pragma once
// The twin's sockets (internal to sim/twin): one per link, bound to the link's address and
// command port, which also sends the link's telemetry (so datagrams come from the link's
// address, as in the lab); the control port and the motion-capture sender on the twin's host
// address; the wake-up event. The poll set is [stop, control, link 0, link 1, ...].

#include <memory>
#include <string>
#include <vector>

#include "fssim/model/testbed.hpp"
#include "fssim/twin/twin_config.hpp"
#include "fssim/twin/udp_socket.hpp"

namespace fssim::twin {

class TwinSockets {
 public:
  /// Binds everything; throws SocketError (EADDRINUSE naming the port, address and role).
  TwinSockets(const TwinConfig& c, const Testbed& tb);

  int numLinks() const { return static_cast<int>(links_.size()); }
  const UdpSocket& link(int k) const { return links_[static_cast<std::size_t>(k)]; }
  const UdpSocket& control() const { return control_; }
  const UdpSocket& vicon() const { return vicon_; }
  /// Where link k's telemetry goes.
  const Endpoint& ground(int k) const { return ground_[static_cast<std::size_t>(k)]; }
  const Endpoint& viconDestination() const { return vicon_to_; }
  const WakeEvent& stop() const { return stop_; }

  /// The poll set (sized from the link count) and its slots.
  PollSet& poll() const { return *poll_; }
  static constexpr int kStopSlot = 0, kControlSlot = 1, kFirstLinkSlot = 2;

 private:
  std::vector<UdpSocket> links_;
  std::vector<Endpoint> ground_;
  UdpSocket control_, vicon_;
  Endpoint vicon_to_;
  WakeEvent stop_;
  std::unique_ptr<PollSet> poll_;
};

}  // namespace fssim::twin
