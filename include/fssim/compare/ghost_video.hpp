#pragma once
/// @file ghost_video.hpp
/// @brief Optional video of a compared run (`fssim compare --video`): MuJoCo's recorded motion
/// with the analytic model's base drawn as a translucent ghost (fssim/render), so a viewer sees
/// where and when the two part.

#include <filesystem>

#include "fssim/compare/comparison.hpp"
#include "fssim/render/render_job.hpp"

namespace fssim::compare {

struct GhostVideoOptions {
  std::string prediction = "analytic";  ///< which track is the ghost
  std::string name = "compare_ghost";   ///< output stem (`<name>.mp4`)
  int width = 640;                      ///< [px], even
  int height = 480;
  double fps = 30.0;
  bool progress = false;
};

/// The recorded run as a render state table (base pose and joints per row).
StateTable simulatedStates(const Scenario& s, const RunResult& r);

/// The ghost's base poses: the prediction's x, y and yaw at the simulated base height, as a
/// rotation about I z (planar predictions; for 6-DOF runs the tilt is not drawn).
StateTable predictedStates(const Comparison& c, const StateTable& sim, const std::string& track);

/// Renders the video into `dir`. Throws std::invalid_argument for an unknown prediction.
RenderResult renderGhostVideo(const CompiledModel& cm, const Scenario& s, const RunResult& r,
                              const Comparison& c, const std::filesystem::path& dir,
                              const GhostVideoOptions& opt);

}  // namespace fssim::compare
