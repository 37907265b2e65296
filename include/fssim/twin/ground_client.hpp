#pragma once
/// @file ground_client.hpp
/// @brief The reference ground station (`fssim groundstation`, docs/TWIN.md): replays a
/// scenario's command plan over UDP to a running twin, as the lab's ground station would, with
/// fssim::GroundStation (ground_station.hpp) deciding each tick's commands from the plan and the
/// telemetry positions it has heard, exactly as fssim run's ground station does. It checks every
/// telemetry datagram's checksum, decodes the motion capture, records what it receives and
/// reports loss and timing.
///
/// Lockstep: per ground-station tick n (t_n = n steps_per_tick dt, both from the twin's hello):
/// the commands of t_n to every link (none at the final tick), `tick n <commands sent>`, the
/// reply, then every telemetry and motion-capture datagram the reply counts. Real time: ticks at
/// the wall clock (K times the ground-station rate), commands from the plan at the client's own
/// time since its start. A tick woken so late that the next one is already due is skipped (and
/// counted): a burst of two ticks' commands would queue one in each firmware's buffer and delay
/// every later command by a firmware period.
///
/// A real ground station cannot see when a datagram was sent: the newest arrival is the heard
/// position (fssim run's ground station also ignores a reordered older datagram; with reordering
/// on the two differ, as they would in the lab).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fssim/devices/telemetry.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/ground_station.hpp"
#include "fssim/twin/control_protocol.hpp"
#include "fssim/twin/pacer.hpp"
#include "fssim/twin/twin_config.hpp"
#include "fssim/twin/udp_socket.hpp"
#include "fssim/twin/vicon_stream.hpp"

namespace fssim::twin {

struct GroundClientOptions {
  Ipv4 twin = Ipv4::of(127, 0, 1, 1);  ///< the twin's links base (its host address)
  bool same_host = false;  ///< every link on `twin`, link k on command_port + k (twin --bind)
  Ipv4 listen = Ipv4::of(127, 0, 0, 1);  ///< where telemetry and motion capture arrive
  int command_port = 4097, telemetry_port = 25010, control_port = 4096, vicon_port = 51001;
  bool vicon = true;
  bool lockstep = false;
  double speed = 1.0;          ///< real time: ticks at K times the ground-station rate
  double duration = 0.0;       ///< [s] of plan time; 0: the scenario's duration
  bool repeat = false;         ///< replay the plan from its start every scenario duration
  bool stop_twin = false;      ///< real time: send `stop` at the end (lockstep always stops a twin
                               ///< that has not reached its own end)
  double reply_timeout = 5.0;  ///< [s] for the twin's replies (and for it to come up)
  /// The twin's control token (TwinConfig::control_token), sent first in every control request
  /// (`key <token> ...`); the twin also hears only `listen`, its configured ground address.
  std::string control_token;

  /// The options a scenario's `twin:` section implies (its addresses and ports).
  static GroundClientOptions from(const TwinConfig& c);
};

/// One received telemetry datagram.
struct TelemetryRow {
  double t = 0.0;  ///< lockstep: the tick's time t_n; real time: arrival [s] since the start
  int link = 0;
  int size = 0;
  devices::Telemetry fields;  ///< as received (zeros when the size is wrong)
  bool ok = false;            ///< 16 bytes and the checksum closes
};

struct SentCommand {
  double t = 0.0;  ///< the tick's plan time [s]
  int link = 0;
  float value = 0.0f;  ///< [rad/s]
};

/// Per-link reception figures.
struct LinkReception {
  std::string name;
  long received = 0, bad_size = 0, bad_checksum = 0;
  long gaps = 0;         ///< real time: inter-arrival > 1.5 periods (lost datagrams)
  TimingSummary period;  ///< real time: inter-arrival times [s]
  TimingSummary jitter;  ///< real time: |inter-arrival - period| [s]
};

struct GroundFigures {
  bool lockstep = false;
  long ticks = 0;
  long ticks_skipped = 0;  ///< real time: ticks woken after the next one was due
  long commands_sent = 0;
  uint64_t twin_telemetry_sent = 0;  ///< lockstep: the twin's count
  long telemetry_received = 0;
  long vicon_datagrams = 0, vicon_bad = 0, vicon_frame_gaps = 0;
  TimingSummary vicon_jitter;  ///< real time: |frame period - its median| [s]
  std::vector<LinkReception> links;
  double wall_seconds = 0.0;
};

class GroundClient {
 public:
  /// Binds the telemetry and motion-capture ports (SocketError when taken).
  GroundClient(const Scenario& s, const GroundClientOptions& o);
  ~GroundClient();

  /// Runs to the end (the twin's, or the duration); throws std::runtime_error when the twin does
  /// not answer, says something unexpected, or has a different number of links.
  void run();
  void requestStop() const { stop_.notify(); }
  const WakeEvent& stopEvent() const { return stop_; }

  const std::vector<TelemetryRow>& telemetry() const { return rx_; }
  const std::vector<SentCommand>& commands() const { return sent_; }
  const std::vector<ViconDatagram>& vicon() const { return vicon_rx_; }
  GroundFigures figures() const;
  /// received_telemetry.csv, sent_commands.csv, vicon.csv and groundstation.json into `dir`.
  std::vector<std::filesystem::path> write(const std::filesystem::path& dir) const;
  std::string summary() const;

 private:
  HelloReply hello(double wait_s);
  std::string request(const char* text, std::size_t len, double timeout_s, double t_row);
  void runLockstep(const HelloReply& h);
  void runRealtime(const HelloReply& h);
  void sendCommands(double t_plan, double t_row);
  bool poll(Clock::time_point deadline);
  void drain(double t_row);
  void collect(uint64_t telemetry, uint64_t vicon, double t_row);
  Endpoint linkEndpoint(int k) const;

  const Scenario& s_;
  GroundClientOptions o_;
  GroundStation gs_;
  std::vector<UdpSocket> tlm_;
  UdpSocket vicon_sock_, control_;
  WakeEvent stop_;
  std::unique_ptr<PollSet> poll_;  ///< stop, every telemetry port, motion capture, control
  bool stopped_ = false;
  Clock::time_point wall0_{};
  uint64_t commands_total_ = 0, tlm_total_ = 0, vicon_total_ = 0, twin_tlm_ = 0;
  long ticks_ = 0, ticks_skipped_ = 0, vicon_bad_ = 0;
  std::vector<TelemetryRow> rx_;
  std::vector<Clock::time_point> rx_at_;
  std::vector<SentCommand> sent_;
  std::vector<ViconDatagram> vicon_rx_;
  std::vector<Clock::time_point> vicon_at_;
  std::vector<double> vicon_t_;
  std::array<uint8_t, 2048> buf_{};
  double wall_seconds_ = 0.0;
  double period_ = 0.1;  ///< the firmware period of link telemetry [s] (real time: / speed)
};

}  // namespace fssim::twin
