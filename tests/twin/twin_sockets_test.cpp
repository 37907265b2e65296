// The twin's poll set is sized from the link count: on the largest testbed the format allows
// (one arm on each of the four faces, each 95 links deep: 380 links), commands to links far past
// the 62nd reach their firmware in real time (a fixed 64-slot poll set read past its end and
// never looked at them; under ASan that read is a stack-buffer-overflow).
#include <gtest/gtest.h>

#include <thread>

#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"

namespace fssim {
namespace {

constexpr int kArms = 4;          // one per face
constexpr int kLinksPerArm = 95;  // the deepest chain (docs/TESTBED_FORMAT.md)

// The nominal testbed with its arm replaced by four arms of kLinksPerArm links.
Testbed largestTestbed() {
  std::string text = test::readText(test::modelPath("fss_marsman_nominal.yaml"));
  text = text.substr(0, text.find("\narms:")) + "\narms:\n";
  const char* faces[kArms] = {"+x", "-x", "+y", "-y"};
  for (int a = 0; a < kArms; ++a) {
    text += fmt::format("  - name: arm{}\n    face: \"{}\"\n    links:\n", a, faces[a]);
    for (int i = 0; i < kLinksPerArm; ++i)
      text += fmt::format("      - {{name: L{}_{}, type: marsman}}\n", a, i);
  }
  return parseTestbed(YAML::Load(text), "largest.yaml");
}

TEST(TwinSockets, CommandsReachEveryLinkOfTheLargestTestbedInRealTime) {
  test::MujocoWarningGuard guard;
  const Testbed tb = largestTestbed();
  ASSERT_EQ(tb.numJoints(), kArms * kLinksPerArm);
  Simulation sim(tb, TestbedOptions{});
  twin::TwinOptions to;
  to.config.vicon.enabled = false;
  to.config.duration = 0.02;  // [s] the firmware tick at t = 0 takes the commands sent before
  std::unique_ptr<twin::Twin> tw;
  test::LoopbackBlock block;
  for (int attempt = 0; !tw; ++attempt) {
    block = test::LoopbackBlock::random();
    to.config.bind = block.links_base;  // 380 links: one address, ports 4097 + k
    to.config.ground = block.ground;
    try {
      tw = std::make_unique<twin::Twin>(sim, to);
    } catch (const twin::SocketError&) {
      if (attempt == 5) throw;
    }
  }
  const twin::UdpSocket client = twin::UdpSocket::bound({block.ground, 0}, "test client");
  const int links[] = {0, 61, 62, 63, 200, tb.numJoints() - 1};
  for (int k : links) test::sendCommand(client, tw->linkEndpoint(k), 0.1f);
  std::thread th([&] { tw->run(); });  // ends by itself at the duration
  th.join();
  EXPECT_EQ(tw->error(), "");
  EXPECT_EQ(tw->counters().commands_in, static_cast<int64_t>(std::size(links)));
  const auto& log = tw->recorder().commands();
  ASSERT_EQ(log.size(), std::size(links));
  for (const auto& c : log) EXPECT_EQ(c.status, twin::CommandStatus::Taken) << "link " << c.link;
}

}  // namespace
}  // namespace fssim
