#pragma once
/// @file firmware.hpp
/// @brief One link's microcontroller program (thesis Ch. IV, Appendix C), re-expressed: a 10 Hz
/// main loop that takes the next velocity command from the UDP port, applies the joint-limit
/// rule, reads torque, position and velocity, and emits one telemetry datagram.
///
/// Per tick, in the firmware's order:
/// 1. if a command datagram is waiting (one per tick, oldest first), run the joint-limit rule on
///    it with the position read on the previous tick: forward it to the driver when
///    |q| < limit, or when q is beyond the limit and the command points back toward zero;
///    otherwise refuse it (the driver keeps its previous command);
/// 2. if q (previous tick) is beyond +limit with positive velocity, or beyond -limit with
///    negative velocity, command zero velocity (stop);
/// 3. read torque (HX711), position (r0x32, counts / POS_Conversion) and velocity (r0x18, in
///    0.1 counts/s, / 10 / VEL_Conversion), and send position, velocity, torque, checksum.
/// The rule refuses every command that does not point back toward zero, a zero velocity
/// included (thesis Appendix C: beyond the limit only a command of the sign toward zero is
/// executed): a ground station holding a link beyond the limit with zero commands has each of
/// them refused. Its events (CommandEvent) mark all but the first refusal and the first stop
/// of an episode beyond the limit as repeats.
/// A command sent to the driver is quantized to its 0.1 counts/s unit.
///
/// The UDP buffer is the Arduino Wi-Fi shield's (its firmware, arduino/wifishield wifiHD
/// ard_utils.c: `MAX_PBUF_STORED` 30 datagrams per socket, a ring whose insert, when full, frees
/// the newest stored datagram and puts the newcomer in its place): kPortCapacity datagrams,
/// oldest first; a datagram arriving at a full buffer replaces the newest one waiting (counted in
/// commands_dropped). The loop reads one per tick (`Udp.parsePacket()` once per 100 ms), so a
/// full buffer holds its oldest kPortCapacity - 1 commands for up to 2.9 s on the hardware too.

#include <array>
#include <cstdint>

#include "fssim/devices/telemetry.hpp"

namespace fssim::devices {

/// Outcome of the joint-limit rule for one tick.
struct LimitDecision {
  bool forward = false;  ///< the received command goes to the driver
  bool stop = false;     ///< the driver is then told zero velocity
};

/// The rule table: `has_command` says a command arrived this tick; q and qdot are the
/// firmware's latest readings [rad, rad/s]; `limit` [rad]. Pure function.
LimitDecision jointLimitRule(bool has_command, double command, double q, double qdot,
                             double limit);

/// Everything the firmware knows after a tick.
struct FirmwareState {
  double t_tick = -1.0;          ///< time of the last tick [s]; -1 before the first
  int64_t ticks = 0;
  double position = 0.0;         ///< last position reading [rad]
  double velocity = 0.0;         ///< last velocity reading [rad/s]
  double torque = 0.0;           ///< last torque reading [N m]
  double driver_command = 0.0;   ///< last velocity sent to the driver [rad/s], quantized
  double last_received = 0.0;    ///< last command taken from the port [rad/s]
  int64_t commands_taken = 0;
  int64_t commands_refused = 0;  ///< refused by the joint-limit rule
  int64_t limit_stops = 0;       ///< stops issued by the joint-limit rule
  int64_t commands_dropped = 0;  ///< put out of the full port buffer by a newer datagram
  Datagram last_packet{};        ///< the datagram emitted at the last tick
};

/// What became of one velocity command datagram at a link's firmware (an event; `tag` is the
/// sender's, -1 for the ground station's plan and loops).
struct CommandEvent {
  enum class Kind : uint8_t {
    Queued,     ///< entered the UDP receive buffer
    Dropped,    ///< put out of the full buffer by a newer datagram (t: the newcomer's arrival)
    Taken,      ///< taken at a tick and forwarded to the driver (the joint-limit rule let it)
    Refused,    ///< taken at a tick, refused by the joint-limit rule (|q| beyond the limit)
    LimitStop,  ///< the tick stopped the link at its limit (zero velocity; tag of the taken one)
  };
  int link = 0;
  Kind kind = Kind::Queued;
  int64_t tag = -1;
  double t = 0.0;       ///< arrival (Queued, Dropped) or tick (the others) [s]
  float value = 0.0f;   ///< the command [rad/s] (0 for LimitStop)
  /// Refused, LimitStop: not the first of its kind in its episode (the ticks on which the
  /// reading of the previous tick is beyond the limit). The rule's log keeps the first only
  /// (isRuleEvent); the command's fate is the same.
  bool repeat = false;
};
const char* toString(CommandEvent::Kind k);

/// What a datagram's arrival did to the firmware's UDP buffer (LinkFirmware::receive).
struct Arrival {
  bool displaced = false;       ///< the buffer was full: the newest waiting datagram was lost
  int64_t displaced_tag = -1;   ///< its tag (-1: the plan's or a loop's)
  float displaced_value = 0.0f; ///< its command [rad/s]
};

/// Readings the firmware takes from the driver and the torque sensor at a tick.
struct FirmwareInputs {
  int64_t position_counts = 0;      ///< r0x32
  double velocity_counts_s = 0.0;   ///< encoder velocity [counts/s] (sent as 0.1 counts/s)
  double torque_reading = 0.0;      ///< HX711 path already converted by the firmware [N m]
};

class LinkFirmware {
 public:
  static constexpr int kPortCapacity = 30;  ///< datagrams the Wi-Fi shield holds per socket

  LinkFirmware() = default;
  /// `phase` is the time of the first tick [s].
  LinkFirmware(double rate_hz, double counts_per_rad, double joint_limit, double phase);

  /// A command datagram arriving at time t (the ground station's UDP send to port 4097), with
  /// the sender's tag. It always enters the buffer; at a full buffer it takes the place of the
  /// newest one waiting, which is lost: then the result says so, with that one's tag and value.
  Arrival receive(float rad_per_s, double t, int64_t tag = -1);
  /// Moves the schedule so that the next tick is at `t_first` [s].
  void schedule(double t_first) { t_next_ = t_first; }
  /// True when a tick is due at time t.
  bool due(double t) const { return t + 1e-12 >= t_next_; }
  /// Runs one tick at time t with the readings; returns the velocity the driver must now hold
  /// [rad/s] (unchanged when nothing was forwarded).
  double tick(double t, const FirmwareInputs& in);
  /// What the last tick did with a command: Taken or Refused (with its tag and value), and a
  /// LimitStop when it stopped the link; `n` events (0 to 2) in `ev`.
  struct TickEvents {
    int n = 0;
    std::array<CommandEvent, 2> ev{};
  };
  const TickEvents& lastTickEvents() const { return tick_events_; }

  const FirmwareState& state() const { return state_; }
  double period() const { return period_; }

 private:
  double period_ = 0.1;
  double counts_per_rad_ = 624339.0;
  double limit_ = 1.4835;
  double t_next_ = 0.0;
  std::array<float, kPortCapacity> port_{};
  std::array<double, kPortCapacity> port_t_{};
  std::array<int64_t, kPortCapacity> port_tag_{};
  TickEvents tick_events_;
  int head_ = 0, count_ = 0;
  bool refused_in_episode_ = false, stopped_in_episode_ = false;  // beyond the limit
  FirmwareState state_;
};

}  // namespace fssim::devices
