#pragma once
/// @file control_protocol.hpp
/// @brief The twin's control port (docs/TWIN.md, "Lockstep"): one ASCII message per UDP
/// datagram, fields separated by single spaces, numbers in decimal (times shortest round-trip).
///
/// | request | reply |
/// |---|---|
/// | `hello` | `twin 1 <links> <dt> <steps_per_tick> <step> <remaining> <lockstep 0/1>` |
/// | `tick <seq> <commands>` | `done <seq> <step> <t> <telemetry> <vicon> <remaining>`, or `end
/// ...` (same fields) after the final tick | | `stop` | `stopped <step> <t>` | | anything else |
/// `error <reason>` |
///
/// `tick`: the client has sent `commands` command datagrams to the link ports in all (a running
/// count); the twin waits until it has received that many (at most a second), then advances one
/// ground-station tick (steps_per_tick physics steps, fewer at the end) and replies once that
/// tick's telemetry and motion-capture datagrams are sent: `telemetry` and `vicon` are the running
/// counts of datagrams it has sent, so the client knows when it has everything. `remaining` is
/// the number of physics steps left to the end (-1: no end); at 0 the next tick is the final one
/// (the last sample, no physics step, no command should be sent for it). A tick whose `seq` is
/// the one just done is answered again without advancing (a retransmission).
///
/// Who may ask (docs/TWIN.md, "Threat model"): the twin takes requests only from the ground
/// station's address (TwinConfig::ground) and, when a control token is set, only requests that
/// begin `key <token> ` (then the request as above). Anything else is Refused: counted, never
/// answered, so a spoofed source address gets nothing back.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace fssim::twin {

enum class ControlKind { Hello, Tick, Stop, Bad, Refused };

struct ControlRequest {
  ControlKind kind = ControlKind::Bad;
  uint64_t seq = 0;
  uint64_t commands = 0;
};

/// One request; with a non-empty `token` it must begin `key <token> ` (else Refused). No
/// allocation.
ControlRequest parseControlRequest(std::string_view text, std::string_view token = {});

/// The client's side: `request` as the twin wants it, `key <token> ` first when a token is set.
std::string withControlToken(std::string_view token, std::string_view request);

/// The twin's answer to `hello`.
struct HelloReply {
  int links = 0;
  double dt = 0.0;  ///< [s]
  long steps_per_tick = 0;
  long step = 0;
  long remaining = -1;
  bool lockstep = false;
};

/// The twin's answer to a tick.
struct TickReply {
  bool end = false;  ///< the final tick was done: the twin stops
  uint64_t seq = 0;
  long step = 0;
  double t = 0.0;  ///< [s]
  uint64_t telemetry = 0;
  uint64_t vicon = 0;
  long remaining = -1;
};

/// The message texts, written into `out` (returns their length; no allocation).
int formatHello(const HelloReply& r, std::span<char> out);
int formatTickReply(const TickReply& r, std::span<char> out);
int formatStopped(long step, double t, std::span<char> out);
int formatError(std::string_view reason, std::span<char> out);
int formatTick(uint64_t seq, uint64_t commands, std::span<char> out);

std::optional<HelloReply> parseHello(std::string_view text);
std::optional<TickReply> parseTickReply(std::string_view text);

}  // namespace fssim::twin
