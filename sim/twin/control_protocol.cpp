#include "fssim/twin/control_protocol.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>

namespace fssim::twin {

namespace {

constexpr int kMaxFields = 10;

// Splits `text` at single spaces (a trailing newline or spaces tolerated); returns the count,
// or -1 when there are too many fields.
int split(std::string_view text, std::array<std::string_view, kMaxFields>& f) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' '))
    text.remove_suffix(1);
  int n = 0;
  while (!text.empty()) {
    const auto sp = text.find(' ');
    if (n == kMaxFields) return -1;
    f[static_cast<std::size_t>(n++)] = text.substr(0, sp);
    if (sp == std::string_view::npos) break;
    text.remove_prefix(sp + 1);
  }
  return n;
}

template <class T>
bool number(std::string_view s, T& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && !s.empty();
}

int put(std::span<char> out, fmt::format_to_n_result<char*> r) {
  return static_cast<int>(std::min<std::size_t>(r.size, out.size()));
}

// Compares without an early exit (the time taken does not tell how much of a guess matched).
bool sameToken(std::string_view a, std::string_view b) {
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(i < b.size() ? b[i] : 0);
  return diff == 0;
}

}  // namespace

ControlRequest parseControlRequest(std::string_view text, std::string_view token) {
  if (!token.empty()) {
    constexpr std::string_view kKey = "key ";
    const auto sp = text.find(' ', kKey.size());
    if (text.substr(0, kKey.size()) != kKey || sp == std::string_view::npos ||
        !sameToken(text.substr(kKey.size(), sp - kKey.size()), token))
      return {ControlKind::Refused, 0, 0};
    text.remove_prefix(sp + 1);
  }
  std::array<std::string_view, kMaxFields> f;
  const int n = split(text, f);
  ControlRequest r;
  if (n == 1 && f[0] == "hello") r.kind = ControlKind::Hello;
  if (n == 1 && f[0] == "stop") r.kind = ControlKind::Stop;
  if (n == 3 && f[0] == "tick" && number(f[1], r.seq) && number(f[2], r.commands))
    r.kind = ControlKind::Tick;
  return r;
}

std::string withControlToken(std::string_view token, std::string_view request) {
  if (token.empty()) return std::string(request);
  return fmt::format("key {} {}", token, request);
}

int formatHello(const HelloReply& r, std::span<char> out) {
  return put(out,
             fmt::format_to_n(out.data(), out.size(), "twin 1 {} {} {} {} {} {}", r.links, r.dt,
                              r.steps_per_tick, r.step, r.remaining, r.lockstep ? 1 : 0));
}

int formatTickReply(const TickReply& r, std::span<char> out) {
  return put(
      out, fmt::format_to_n(out.data(), out.size(), "{} {} {} {} {} {} {}", r.end ? "end" : "done",
                            r.seq, r.step, r.t, r.telemetry, r.vicon, r.remaining));
}

int formatStopped(long step, double t, std::span<char> out) {
  return put(out, fmt::format_to_n(out.data(), out.size(), "stopped {} {}", step, t));
}

int formatError(std::string_view reason, std::span<char> out) {
  return put(out, fmt::format_to_n(out.data(), out.size(), "error {}", reason));
}

int formatTick(uint64_t seq, uint64_t commands, std::span<char> out) {
  return put(out, fmt::format_to_n(out.data(), out.size(), "tick {} {}", seq, commands));
}

std::optional<HelloReply> parseHello(std::string_view text) {
  std::array<std::string_view, kMaxFields> f;
  if (split(text, f) != 8 || f[0] != "twin" || f[1] != "1") return std::nullopt;
  HelloReply r;
  int lock = 0;
  if (!number(f[2], r.links) || !number(f[3], r.dt) || !number(f[4], r.steps_per_tick) ||
      !number(f[5], r.step) || !number(f[6], r.remaining) || !number(f[7], lock))
    return std::nullopt;
  r.lockstep = lock != 0;
  return r;
}

std::optional<TickReply> parseTickReply(std::string_view text) {
  std::array<std::string_view, kMaxFields> f;
  if (split(text, f) != 7 || (f[0] != "done" && f[0] != "end")) return std::nullopt;
  TickReply r;
  r.end = f[0] == "end";
  if (!number(f[1], r.seq) || !number(f[2], r.step) || !number(f[3], r.t) ||
      !number(f[4], r.telemetry) || !number(f[5], r.vicon) || !number(f[6], r.remaining))
    return std::nullopt;
  return r;
}

}  // namespace fssim::twin
