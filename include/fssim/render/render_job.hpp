#pragma once
/// @file render_job.hpp
/// @brief Carries out render requests on a recorded trajectory: poses the model at each frame
/// time, feeds every recorded sample up to that time into the trails, renders, and writes PNG
/// stills or an MP4 video. `fssim render` and the scenario runner are thin layers over this.

#include <mujoco/mujoco.h>

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "fssim/devices/firmware.hpp"
#include "fssim/model/compiled_model.hpp"
#include "fssim/render/gl_context.hpp"
#include "fssim/scenario/render_request.hpp"
#include "fssim/render/state_csv.hpp"
#include "fssim/render/video_writer.hpp"
#include "fssim/scenario/state_samples.hpp"

namespace fssim {

/// Multisamples (anti-aliasing) of stills and contact sheets, and of videos that ask for the
/// stills' look (RenderJobOptions::video_samples). (The generated models say `offsamples="0"`,
/// so a bare Renderer stays cheap for tests.)
inline constexpr int kRenderSamples = 4;
/// How long a joint-limit rule event stays marked on its joint [s]: half a second, five ticks
/// of the 10 Hz firmware (a link held at its limit stays marked).
inline constexpr double kRuleMarkSeconds = 0.5;

struct RenderJobOptions {
  std::filesystem::path out_dir = ".";
  /// Base poses drawn as the ghost (the analytic model's run); required by overlays.ghost.
  const StateTable* ghost = nullptr;
  VideoOptions video;
  /// The run's joint-limit rule events (RunResult::rule_events: Refused, LimitStop; in time
  /// order), each drawn over its joint for kRuleMarkSeconds after it. Empty: none (a states
  /// CSV does not carry them). Not owned.
  std::span<const devices::CommandEvent> rule_events;
  /// Multisamples of video frames: 0 (none, the default: 4 samples about double a frame's
  /// time in software rendering) .. 16; kRenderSamples gives the stills' look, frame for frame.
  int video_samples = 0;
  bool progress = true;             ///< progress bar on stderr when it is a terminal
  std::shared_ptr<OffscreenGl> gl;  ///< default: OffscreenGl::shared()
};

struct RenderResult {
  std::vector<std::filesystem::path> files;  ///< PNGs, the MP4, or the PNG-sequence folder
  int frames = 0;
  std::string notice;  ///< e.g. why a video became a PNG sequence
};

/// Checks `req` against `cm` and `states` before anything is drawn: the request's own rules,
/// its camera, its times within the recorded span, the ghost's table. An InputError attributed
/// to the request otherwise.
void checkRenderRequest(const CompiledModel& cm, const StateTable& states, const RenderRequest& req,
                        const RenderJobOptions& opt);

/// `req` with `times: auto` replaced by the informative times of `states`
/// (render/still_times.hpp, informativeTimes); other requests unchanged.
RenderRequest resolveRenderTimes(const RenderRequest& req, const StateTable& states);

/// Renders `req` from `states` on model `cm` (resolveRenderTimes, checkRenderRequest first):
/// stills `<name>_t<time>.png`, a video `<name>.mp4`, or a contact sheet `<name>.png` (the
/// request's frames evenly spaced over its span, tiled row by row, each with its time). Files
/// appear atomically.
RenderResult runRenderRequest(const CompiledModel& cm, const StateTable& states,
                              const RenderRequest& req, const RenderJobOptions& opt);

/// The still `req` (its size, camera, overlays) shows at time `t`, as runRenderRequest draws it
/// (trails of every recorded sample up to t), returned instead of written; req.kind and
/// req.times are not used. Checked as a still request at t (checkRenderRequest).
Image renderStill(const CompiledModel& cm, const StateTable& states, const RenderRequest& req,
                  double t, const RenderJobOptions& opt);

/// The state table of recorded rows (the state CSV's columns, in memory).
StateTable stateTableOf(const StateSamples& st, const Testbed& tb, const std::string& source);

/// The requests of a run, from its recorded rows: a shortened or stopped run (t_end before the
/// requests' times) renders what it recorded; stills after t_end are left out. Every request
/// is checked before the first is drawn.
std::vector<RenderResult> renderRecorded(const CompiledModel& cm, const StateSamples& st,
                                         double t_end, const std::vector<RenderRequest>& reqs,
                                         const RenderJobOptions& opt);

/// The still file name for time `t`: `<name>_t<seconds, 3 decimals>.png`.
std::string stillFileName(const std::string& name, double t);

}  // namespace fssim
