// The socket wrapper: arrival times are the kernel's receive timestamps, also for a socket that
// was moved (into a growing vector, as the ground station keeps its link sockets).
#include "fssim/twin/udp_socket.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "twin/twin_test_util.hpp"

namespace fssim::twin {
namespace {

TEST(UdpSocket, ArrivalTimestampsSurviveAMove) {
  const test::LoopbackBlock b = test::LoopbackBlock::random();
  std::vector<UdpSocket> socks;  // grows: the first sockets are moved twice
  for (int k = 0; k < 4; ++k) {
    socks.push_back(UdpSocket::bound({b.ground, 0}, "test receiver"));
    socks.back().enableArrivalTimestamps();
  }
  const UdpSocket tx = UdpSocket::bound({b.links_base, 0}, "test sender");
  const std::array<uint8_t, 4> payload{1, 2, 3, 4};
  for (const UdpSocket& s : socks) ASSERT_TRUE(tx.sendTo(s.local(), payload));
  const Clock::time_point sent = Clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  const Clock::time_point read = Clock::now();  // >= 30 ms after the sends
  std::array<uint8_t, 16> buf{};
  for (std::size_t k = 0; k < socks.size(); ++k) {
    std::optional<Received> r;
    const auto until = Clock::now() + std::chrono::seconds(5);
    while (!(r = socks[k].receive(buf)) && Clock::now() < until) std::this_thread::yield();
    ASSERT_TRUE(r) << k;
    EXPECT_EQ(r->size, 4);
    // Stamped when it arrived (during the send on loopback), not when it was read.
    EXPECT_LT(r->at, read) << k;
    EXPECT_LE(r->at, sent + std::chrono::milliseconds(5)) << k;
  }
}

}  // namespace
}  // namespace fssim::twin
