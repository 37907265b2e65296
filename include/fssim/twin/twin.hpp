#pragma once
/// @file twin.hpp
/// @brief The live digital twin (docs/TWIN.md): a Simulation (the step API) whose links are UDP
/// hosts. Each link listens for 4-byte float32 velocity commands on its own address and sends
/// its 16-byte telemetry to the ground station from there; the motion capture streams Vicon
/// Tracker UDP Object Stream frames; the emulated network can lose, duplicate, reorder, delay
/// and swap datagrams, or silence a link. The recording is fssim run's (recorder.hpp).
///
/// One physics step k (t_k = k dt), step():
/// 1. commands leaving the emulated network by t_k reach the firmwares' UDP buffers (malformed
///    ones are dropped and counted: wrong length, NaN/inf, beyond the driver's 32-bit velocity
///    register, |v| counts_per_rad / velocity_unit > 2^31 - 1);
/// 2. Simulation::updateDevices (the scenario's plan, if it runs; firmware ticks take the oldest
///    waiting command through the joint-limit rule and the driver's limits); what became of
///    each command comes back as the simulation's command events (tagged with its record);
/// 3. the record (recorder.hpp), then the telemetry that passed the scenario's emulated UDP path
///    enters the twin's fault injector and what leaves it is sent; a motion-capture frame when
///    one is due;
/// 4. Simulation::integrate, except at the final step (the end, or a stop request), which only
///    samples.
///
/// Real time: step k starts at the wall time W(t_k) (pacer.hpp); datagrams arriving meanwhile
/// enter the emulated network at t_k, so a command is taken at the first firmware tick at or
/// after its arrival. Lockstep: one ground-station tick (steps_per_tick steps) per `tick`
/// datagram on the control port (control_protocol.hpp); nothing depends on the wall clock.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fssim/simulation/simulation.hpp"
#include "fssim/twin/fault_injector.hpp"
#include "fssim/twin/pacer.hpp"
#include "fssim/twin/recorder.hpp"
#include "fssim/twin/twin_config.hpp"
#include "fssim/twin/udp_socket.hpp"
#include "fssim/twin/vicon_stream.hpp"

namespace fssim::twin {

class TwinSockets;

/// The roles of the twin's own sockets besides the links' (SocketError::role() when one cannot
/// be bound): its control port and the motion-capture sender.
inline constexpr const char* kControlSocketRole = "twin control";
inline constexpr const char* kViconSocketRole = "motion-capture sender";

struct TwinOptions {
  TwinConfig config;
  int state_every = 0;       ///< one state row every N steps; 0: the scenario's outputs.state_every
  bool status_line = false;  ///< a status line on stderr (sim time, lag, datagram counts)
  /// Recording storage reserved for this many steps; 0: the run's end, else ten minutes.
  long reserve_steps = 0;
  /// > 0: run() runs under SCHED_FIFO at this priority (realtimeScheduling, udp_socket.hpp).
  int rt_priority = 0;
  /// The recording streamed into this folder as the run goes (recorder.hpp, record_stream.hpp:
  /// opened when run() starts; a killed twin leaves whole rows and an INCOMPLETE marker);
  /// empty: kept in memory until write().
  std::filesystem::path record_dir;
};

/// Datagram counts.
struct TwinCounters {
  int64_t commands_in = 0;        ///< received on the link ports
  int64_t commands_bad = 0;       ///< malformed, dropped
  int64_t commands_dropped = 0;   ///< lost or silenced by the emulated network, buffers full
  int64_t telemetry_out = 0;      ///< sent to the ground station (duplicates included)
  int64_t telemetry_dropped = 0;  ///< lost/silenced by the emulated network, or not sendable
  int64_t vicon_out = 0;
  int64_t control_in = 0, control_bad = 0;
  int64_t control_refused = 0;  ///< not from the ground station, or without its token: ignored

  int64_t in() const { return commands_in + control_in; }
  int64_t out() const { return telemetry_out + vicon_out; }
  int64_t dropped() const { return commands_dropped + telemetry_dropped; }
  int64_t bad() const { return commands_bad + control_bad; }
};

/// How the run went, for twin.json and the summary.
struct TwinFigures {
  bool lockstep = false;
  double speed = 1.0;
  long steps = 0;
  double t_end = 0.0;                ///< [s] simulated
  double wall_seconds = 0.0;         ///< from the start of run() to its end
  double cpu_seconds = 0.0;          ///< of the twin's thread
  TimingSummary telemetry_lateness;  ///< real time: wall send time - W(t_tick) [s]
  /// Real time: |interval between a link's consecutive telemetry sends - firmware period / K| [s]
  TimingSummary telemetry_send_jitter;
  TimingSummary command_latency;  ///< arrival at the socket -> taken at a firmware tick [s]
  std::vector<LagWindow> lag;     ///< per 10 s of wall time (real time)
  double lag_max = 0.0;           ///< [s]
  std::string scheduling;         ///< "normal", "SCHED_FIFO <priority>" or why not
  TwinCounters counters;
  FaultCounters command_faults, telemetry_faults;  ///< summed over the links
};

class Twin {
 public:
  /// Binds the sockets (SocketError when a port is taken) and prepares the recording. `sim`
  /// (just opened) must outlive the twin; the config's `plan` is the caller's business (it
  /// decides how `sim` was opened); its `duration` shortens the run (Simulation::endAfter).
  Twin(Simulation& sim, const TwinOptions& opt);
  ~Twin();
  Twin(const Twin&) = delete;
  Twin& operator=(const Twin&) = delete;

  /// Runs, paced or in lockstep as configured, until the end, a stop request or a divergence
  /// (or, streaming, a write error: error() names the file and the reason).
  void run();
  /// Streaming (TwinOptions::record_dir): prepares the folder and creates the files; run()
  /// does it first, a caller stepping the twin itself calls it before the first step.
  void startRecording() { rec_.open(); }
  /// Asks run() to stop after a final sample (any thread; async-signal-safe).
  void requestStop() const;
  const WakeEvent& stopEvent() const;

  // ---- The step, for the run loops and tests ----------------------------------------------
  /// Reads every waiting command datagram into the emulated network (no waiting).
  void serviceNetwork();
  /// One physics step as above; after the final step ended() is true.
  void step();
  bool ended() const { return ended_; }
  /// Why the run stopped early ("" when complete or stopped on request).
  const std::string& error() const { return error_; }
  /// The streamed recording's write error, one at the final write (write()) included; "" if
  /// none (then the recording is complete on disk).
  const std::string& recordingError() const;

  // ---- Reading -----------------------------------------------------------------------------
  Endpoint linkEndpoint(int k) const;
  Endpoint controlEndpoint() const;
  const TwinCounters& counters() const { return counters_; }
  const TwinRecorder& recorder() const { return rec_; }
  const Simulation& simulation() const { return sim_; }
  /// Publishes each state row as it is recorded (for a live viewer).
  void setRowHook(TwinRecorder::RowHook hook) { rec_.setRowHook(std::move(hook)); }
  /// Called on the twin's thread at the end of every step (after the telemetry and motion
  /// capture went out and the physics integrated; after the final sample too), with the
  /// simulation at its new time: the hook for a live feed (the viewer's `--view PORT`). It must
  /// not block nor allocate per call (the step allocates nothing; no_malloc_test.cpp).
  using StepObserver = std::function<void(const Simulation& sim)>;
  void setStepObserver(StepObserver f) { observer_ = std::move(f); }
  TwinFigures figures() const;

  /// After run(): the recording (recorder.hpp) and twin.json into `dir`, each atomically
  /// (streaming: the streamed files finished, then summary.json and twin.json, then the
  /// INCOMPLETE marker removed; after a write error while streaming nothing more is written).
  std::vector<std::filesystem::path> write(const std::filesystem::path& dir) const;
  /// The short stdout summary.
  std::string summary() const;

 private:
  void runRealtime();
  void runLockstep();
  bool waitAndService(Clock::time_point deadline, bool lockstep);
  void handleControl(bool lockstep);
  void replyTick(uint64_t seq, uint64_t commands, const Endpoint& to);
  void drainCommands(int link);
  void deliverCommands(double t);
  void noteTaken();
  void notePortFull(int64_t tag);
  long remaining() const;
  double nextFirmwareTick() const;
  void sendTelemetry(double t);
  void afterStep();
  void sendVicon(double t);
  void recordSendTiming(int link, double t);
  void drawStatus(Clock::time_point now);
  double wallNow() const;

  Simulation& sim_;
  TwinOptions opt_;
  std::unique_ptr<TwinSockets> net_;
  TwinRecorder rec_;
  std::vector<FaultChannel> cmd_faults_, tlm_faults_;
  ViconObjects vicon_;
  Pacer pacer_;
  LagMonitor lag_;
  TwinCounters counters_;
  std::vector<double> max_command_;  ///< per link [rad/s]: the driver register's range
  uint64_t vicon_frame_ = 0;
  std::vector<double> lateness_;              ///< telemetry send lateness samples [s]
  std::vector<double> send_jitter_;           ///< telemetry send period jitter samples [s]
  std::vector<double> latency_;               ///< command arrival -> taken samples [s]
  std::vector<Clock::time_point> last_send_;  ///< per link, wall time of its last telemetry
  std::vector<double> send_period_;           ///< per link, firmware period / speed [s]
  std::vector<double> fw_period_;             ///< per link, firmware period [s]
  Clock::duration tick_margin_{};             ///< woken this much before a firmware tick
  std::array<uint8_t, 2048> buf_{};
  std::array<char, 256> text_{};
  bool stopping_ = false, ended_ = false, realtime_ = false;
  std::string error_;
  bool have_last_tick_ = false;
  uint64_t last_tick_seq_ = 0;
  int last_reply_len_ = 0;
  std::array<char, 256> last_reply_{};
  Clock::time_point wall0_{}, next_status_{};
  double wall_seconds_ = 0.0, cpu_seconds_ = 0.0;
  std::string scheduling_ = "normal";
  StepObserver observer_;
};

}  // namespace fssim::twin
