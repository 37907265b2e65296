// The `twin:` scenario section, the --fault flags, addresses, and the control-port messages.
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/twin/twin_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fssim/simulation/simulation.hpp"
#include "fssim/twin/control_protocol.hpp"
#include "support/paths.hpp"

namespace fssim::twin {
namespace {

using ::testing::HasSubstr;

Scenario scenarioWith(const std::string& twin_section) {
  const std::string text = "testbed: models/fss_marsman_nominal.yaml\nduration: 1\n" + twin_section;
  const std::filesystem::path file = test::sourceDir() / "scenarios" / "twin_section_test.yaml";
  return parseScenario(YAML::Load(text), file);
}

std::string errorOf(const std::string& twin_section) {
  try {
    scenarioWith(twin_section);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TwinConfig, SectionIsReadWithEveryKey) {
  const Scenario s = scenarioWith(
      "twin:\n"
      "  links_base: 127.5.6.1\n"
      "  ground: 127.5.6.200\n"
      "  command_port: 5000\n"
      "  telemetry_port: 26000\n"
      "  control_port: 4999\n"
      "  vicon: {port: 52000, rate_hz: 50, address: 127.5.6.201}\n"
      "  speed: 2.5\n"
      "  lockstep: true\n"
      "  plan: false\n"
      "  duration: 3\n"
      "  faults:\n"
      "    seed: 9\n"
      "    commands: {loss: 0.1, duplicate: 0.2, reorder: 0.3, delay: 0.05, jitter: 0.01}\n"
      "    telemetry: {swap: 0.01, swap_kind: exchange}\n"
      "    silent: [{link: C, from: 1, to: 2}, {link: A}]\n");
  const TwinConfig* c = twinConfigOf(s);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->links_base, Ipv4::of(127, 5, 6, 1));
  EXPECT_EQ(c->linkAddress(3), Ipv4::of(127, 5, 6, 4));
  EXPECT_EQ(c->linkPort(3), 5000);
  EXPECT_EQ(c->telemetryPort(2), 26020);
  EXPECT_EQ(c->viconAddress(), Ipv4::of(127, 5, 6, 201));
  EXPECT_EQ(c->vicon.port, 52000);
  EXPECT_EQ(c->vicon.rate_hz, 50.0);
  EXPECT_EQ(c->speed, 2.5);
  EXPECT_TRUE(c->lockstep);
  EXPECT_FALSE(c->plan);
  EXPECT_EQ(c->duration, 3.0);
  EXPECT_EQ(c->faults.seed, 9u);
  EXPECT_EQ(c->faults.commands.reorder, 0.3);
  EXPECT_EQ(c->faults.commands.jitter, 0.01);
  EXPECT_EQ(c->faults.telemetry.swap_kind, SwapKind::Exchange);
  ASSERT_EQ(c->faults.silent.size(), 2u);
  EXPECT_EQ(c->faults.silent[0].link, 2);
  EXPECT_EQ(c->faults.silent[1].to, std::numeric_limits<double>::infinity());
  EXPECT_EQ(twinConfigOf(scenarioWith("")), nullptr);
}

TEST(TwinConfig, BindPutsEveryLinkOnOneAddressWithConsecutivePorts) {
  TwinConfig c;
  c.bind = Ipv4::of(192, 168, 1, 50);
  EXPECT_EQ(c.linkAddress(2), Ipv4::of(192, 168, 1, 50));
  EXPECT_EQ(c.linkPort(2), 4099);
  EXPECT_EQ(c.hostAddress(), Ipv4::of(192, 168, 1, 50));
}

TEST(TwinConfig, BadSettingsNameFileLineAndKey) {
  EXPECT_THAT(
      errorOf("twin:\n  ground: 127.0.0.300\n"),
      HasSubstr("twin_section_test.yaml:4: key 'twin.ground': '127.0.0.300' is not an IPv4"));
  EXPECT_THAT(errorOf("twin:\n  speeed: 2\n"), HasSubstr("unknown key (did you mean 'speed'?)"));
  EXPECT_THAT(errorOf("twin:\n  faults: {telemetry: {loss: 1.5}}\n"),
              HasSubstr("key 'twin.faults.telemetry.loss': a probability must be within [0, 1]"));
  EXPECT_THAT(errorOf("twin:\n  faults: {commands: {swap: 0.1}}\n"),
              HasSubstr("the byte-swap fault is a telemetry fault"));
  EXPECT_THAT(errorOf("twin:\n  faults: {silent: [{link: E}]}\n"),
              HasSubstr("key 'twin.faults.silent[0].link': no link 'E'"));
  EXPECT_THAT(errorOf("twin:\n  telemetry_port: 65530\n"),
              HasSubstr("key 'twin.telemetry_port': link 4 would send to port 65560"));
  EXPECT_THAT(
      errorOf("twin:\n  control_port: 4097\n"),
      HasSubstr("key 'twin.control_port': port 4097 on 127.0.1.1 is link 1's command port"));
  EXPECT_THAT(errorOf("twin:\n  links_base: 127.0.1.254\n"),
              HasSubstr("run past the end of its /24 network"));
}

TEST(TwinConfig, FaultFlagsSetTheSameSettings) {
  const Testbed tb = scenarioWith("").testbed;
  TwinFaults f;
  applyFaultFlag("telemetry.loss=0.25", tb, f);
  applyFaultFlag("commands.delay=0.5", tb, f);
  applyFaultFlag("telemetry.swap_kind=exchange", tb, f);
  applyFaultFlag("silent=B:3:4.5", tb, f);
  applyFaultFlag("silent=D:7", tb, f);
  applyFaultFlag("seed=12", tb, f);
  EXPECT_EQ(f.telemetry.loss, 0.25);
  EXPECT_EQ(f.commands.delay, 0.5);
  EXPECT_EQ(f.telemetry.swap_kind, SwapKind::Exchange);
  ASSERT_EQ(f.silent.size(), 2u);
  EXPECT_EQ(f.silent[0].link, 1);
  EXPECT_EQ(f.silent[0].to, 4.5);
  EXPECT_EQ(f.silent[1].from, 7.0);
  EXPECT_EQ(f.seed, 12u);
  const auto error = [&](const std::string& kv) {
    try {
      applyFaultFlag(kv, tb, f);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(error("telemetry.loss"),
              HasSubstr("key '--fault': 'telemetry.loss': expected KEY=VALUE"));
  EXPECT_THAT(error("telemetry.los=0.1"), HasSubstr("KEY is commands.FAULT or telemetry.FAULT"));
  EXPECT_THAT(error("commands.loss=nan"), HasSubstr("is not a finite number"));
  EXPECT_THAT(error("commands.reorder=-0.1"), HasSubstr("within [0, 1]"));
  EXPECT_THAT(error("silent=Q:1"), HasSubstr("no link 'Q'"));
  EXPECT_THAT(error("silent=A:5:4"), HasSubstr("TO must be after FROM"));
}

TEST(TwinConfig, Ipv4ParsesDottedQuadsOnly) {
  EXPECT_EQ(Ipv4::parse("127.0.1.1"), Ipv4::of(127, 0, 1, 1));
  EXPECT_EQ(Ipv4::parse("255.255.255.255")->str(), "255.255.255.255");
  for (const char* bad : {"", "127.0.1", "127.0.1.1.1", "127.0.1.256", "a.b.c.d", "127.0.1.1 ",
                          "-1.0.0.0", "1..2.3", "0127.0.0.1"})
    EXPECT_FALSE(Ipv4::parse(bad)) << bad;
}

TEST(ControlProtocol, MessagesRoundTripAndBadOnesAreRecognized) {
  EXPECT_EQ(parseControlRequest("hello").kind, ControlKind::Hello);
  EXPECT_EQ(parseControlRequest("stop\n").kind, ControlKind::Stop);
  const ControlRequest t = parseControlRequest("tick 17 68");
  EXPECT_EQ(t.kind, ControlKind::Tick);
  EXPECT_EQ(t.seq, 17u);
  EXPECT_EQ(t.commands, 68u);
  for (const char* bad : {"", "tick", "tick 1", "tick 1 2 3", "tick -1 2", "tick 1 x", "hello 2",
                          "tock 1 2", "\xff\xfe"})
    EXPECT_EQ(parseControlRequest(bad).kind, ControlKind::Bad) << bad;

  std::array<char, 256> buf{};
  TickReply r{true, 200, 20000, 20.000000000000004, 804, 2001, 0};
  const int n = formatTickReply(r, buf);
  const auto back = parseTickReply({buf.data(), static_cast<std::size_t>(n)});
  ASSERT_TRUE(back);
  EXPECT_TRUE(back->end);
  EXPECT_EQ(back->t, r.t);  // shortest round-trip: exact
  EXPECT_EQ(back->telemetry, 804u);
  HelloReply h{4, 0.001, 100, 0, 20000, true};
  const int m = formatHello(h, buf);
  const auto hb = parseHello({buf.data(), static_cast<std::size_t>(m)});
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->dt, 0.001);
  EXPECT_EQ(hb->remaining, 20000);
  EXPECT_TRUE(hb->lockstep);
  EXPECT_FALSE(parseHello("twin 2 4 0.001 100 0 1 1"));
}

}  // namespace
}  // namespace fssim::twin
