#include "twin/twin_sockets.hpp"

#include "fssim/twin/twin.hpp"

#include <fmt/format.h>

namespace fssim::twin {

TwinSockets::TwinSockets(const TwinConfig& c, const Testbed& tb) {
  for (int k = 0; k < tb.numJoints(); ++k) {
    const Endpoint at{c.linkAddress(k), c.linkPort(k)};
    links_.push_back(UdpSocket::bound(
        at, fmt::format("link {} commands", tb.links[static_cast<std::size_t>(k)].name)));
    links_.back().enableArrivalTimestamps();
    ground_.push_back({c.ground, c.telemetryPort(k)});
  }
  control_ = UdpSocket::bound({c.hostAddress(), c.control_port}, kControlSocketRole);
  vicon_ = UdpSocket::bound({c.hostAddress(), 0}, kViconSocketRole);
  vicon_to_ = {c.viconAddress(), c.vicon.port};
  std::vector<int> fds = {stop_.fd(), control_.fd()};
  for (const UdpSocket& s : links_) fds.push_back(s.fd());
  poll_ = std::make_unique<PollSet>(std::move(fds));
}

}  // namespace fssim::twin
