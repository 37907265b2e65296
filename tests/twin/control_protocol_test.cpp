// The twin's control port hears only the ground station: requests from another address (a user
// binding 127.200.0.5, or a spoofed source) are ignored and never answered; with a control token
// set, only requests carrying it are heard; the token's text is checked like any setting.
#include "fssim/twin/control_protocol.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"

namespace fssim {
namespace {

using ::testing::StartsWith;
using twin::UdpSocket;

constexpr double kNoReplyWait = 0.3;  // [s] a reply, if any, would come within a millisecond

Testbed nominal() { return loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string()); }

TEST(TwinControlPort, IgnoresAndNeverAnswersOtherSources) {
  test::MujocoWarningGuard guard;
  Simulation sim(nominal(), TestbedOptions{});
  twin::TwinOptions to;
  to.config.lockstep = true;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  // Another user of the machine: any loopback address but the ground station's.
  const UdpSocket stranger = UdpSocket::bound({twin::Ipv4::of(127, 200, 0, 5), 0}, "stranger");
  const UdpSocket ground = UdpSocket::bound({block.ground, 0}, "ground station");
  std::string hello;
  {
    test::TwinThread th(*tw);
    for (const char* msg : {"hello", "tick 0 0", "stop", "garbage"})
      EXPECT_EQ(test::request(stranger, tw->controlEndpoint(), msg, kNoReplyWait), "") << msg;
    // Still at step 0 and running: neither the tick nor the stop was taken.
    hello = test::request(ground, tw->controlEndpoint(), "hello");
    th.join();
  }
  EXPECT_THAT(hello, StartsWith("twin 1 4 0.001 100 0 "));
  EXPECT_EQ(tw->counters().control_refused, 4);
  EXPECT_EQ(tw->counters().control_bad, 0);
}

TEST(TwinControlPort, WithATokenOnlyRequestsCarryingItAreHeard) {
  test::MujocoWarningGuard guard;
  Simulation sim(nominal(), TestbedOptions{});
  twin::TwinOptions to;
  to.config.lockstep = true;
  to.config.control_token = "s3cret-7";
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  const UdpSocket ground = UdpSocket::bound({block.ground, 0}, "ground station");
  std::string hello, stopped;
  {
    test::TwinThread th(*tw);
    for (const char* msg :
         {"hello", "key s3cret-8 hello", "key s3cret-7x hello", "key  hello", "s3cret-7 stop"})
      EXPECT_EQ(test::request(ground, tw->controlEndpoint(), msg, kNoReplyWait), "") << msg;
    hello =
        test::request(ground, tw->controlEndpoint(), twin::withControlToken("s3cret-7", "hello"));
    stopped = test::request(ground, tw->controlEndpoint(), "key s3cret-7 stop");
    th.join();
  }
  EXPECT_THAT(hello, StartsWith("twin 1 4 "));
  EXPECT_THAT(stopped, StartsWith("stopped 0 "));
  EXPECT_EQ(tw->counters().control_refused, 5);
}

TEST(TwinControlPort, TokensAreParsedAndCheckedLikeAnySetting) {
  EXPECT_EQ(twin::parseControlRequest("key abc tick 4 8", "abc").kind, twin::ControlKind::Tick);
  EXPECT_EQ(twin::parseControlRequest("key abc tick 4 8", "abc").seq, 4u);
  EXPECT_EQ(twin::parseControlRequest("tick 4 8", "abc").kind, twin::ControlKind::Refused);
  EXPECT_EQ(twin::parseControlRequest("key ab", "abc").kind, twin::ControlKind::Refused);
  EXPECT_EQ(twin::parseControlRequest("key abc", "abc").kind, twin::ControlKind::Refused);
  EXPECT_EQ(twin::parseControlRequest("key abc hello").kind, twin::ControlKind::Bad);  // no token
  EXPECT_EQ(twin::withControlToken("", "hello"), "hello");
  twin::TwinConfig c;
  c.control_token = "two words";
  const auto bad = twin::checkTwinConfig(c, 4);
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->key, "control_token");
  c.control_token = std::string(twin::TwinConfig::kMaxTokenLength + 1, 'k');
  EXPECT_TRUE(twin::checkTwinConfig(c, 4));
  c.control_token = "fine-Token_1";
  EXPECT_FALSE(twin::checkTwinConfig(c, 4));
}

}  // namespace
}  // namespace fssim
