#pragma once
/// @file scene.hpp
/// @brief The testbed as the browser draws it, taken from the compiled mjModel (never from a
/// second description): the body tree, every geom (type, size, pose in its body, colour), the
/// named cameras, the lights, the sites whose paths are drawn as trails; and, per animation frame,
/// the world poses MuJoCo computes for the moving bodies, the trail sites and the cameras.
///
/// Frames: I (the world frame of the model, z up). Poses are position [m] and unit quaternion
/// (w, x, y, z) of the body (geom, camera) frame in I, as MuJoCo's xpos/xquat. MuJoCo cameras
/// look along their -z axis with y up, as three.js cameras do. Geom sizes are MuJoCo's
/// (half-extents, radius, half-length).

#include <mujoco/mujoco.h>

#include <nlohmann/json.hpp>
#include <vector>

#include "fssim/model/compiled_model.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/render/state_csv.hpp"

namespace fssim::view {

/// Static description: `bodies` (name, parent, moving, and for static bodies the pose),
/// `geoms` (body, name, type, size, pos, quat, rgba, specular, shininess, group), `cameras`
/// (name, fovy [deg]), `lights`, `headlight`, `trail_sites` (site names: the end effectors),
/// `base` (index of the base body), `palette` (the renders' colour table by name,
/// fssim/render/palette.hpp), `extent` and `center` (MuJoCo's model statistics); the events
/// the offscreen renders draw (render/scene_decor.hpp), drawn alike by the page: `thrusters`
/// (name, body, nozzle `pos` in that body, unit `exhaust` direction in it), `plume` (length per
/// newton [m/N], min_thrust [N], radius0 [m], spread, core_width, core_length), `rule_mark`
/// (radius, lift [m], seconds [s] shown after a rule event) and `links` (name, body).
/// Static poses are MuJoCo's at qpos0 (mj_kinematics, mj_comPos, mj_camlight). Geoms of a type
/// the page cannot draw (meshes, height fields) are listed in `skipped`.
nlohmann::ordered_json sceneJson(const CompiledModel& cm);

/// Per-frame poses (float32: what the page animates).
struct FrameSet {
  std::vector<double> t;           ///< [s], one per frame
  std::vector<int> bodies;         ///< moving bodies (not welded to the world), ids
  std::vector<int> sites;          ///< trail sites (the end effectors), ids
  int ncam = 0;                    ///< cameras of the model
  std::vector<float> body_pose;    ///< frames x bodies x 7: x y z qw qx qy qz
  std::vector<float> site_pos;     ///< frames x sites x 3
  std::vector<float> camera_pose;  ///< frames x ncam x 7
  std::vector<float> ghost_pose;   ///< frames x 7 (base pose of the ghost); empty: no ghost
  int nthrust = 0;                 ///< thrusters of the testbed's base
  std::vector<float> thrust;       ///< frames x nthrust [N], the state row's thrust_<name>
  int stride = 1;                  ///< state rows per frame

  std::size_t count() const { return t.size(); }
};

/// Moving bodies of `m`: every body whose weld id is not the world's.
std::vector<int> movingBodies(const mjModel* m);

/// Poses the model from state rows and appends the frames: for each row, StatePoser::setRow,
/// then mj_kinematics, mj_comPos, mj_camlight, and MuJoCo's xpos/xquat, site_xpos and camera
/// poses are copied. Owns one mjData (made once): the static page and the live feed both pose
/// through it, frame after frame, without allocating per frame beyond the FrameSet's growth.
class FramePoser {
 public:
  explicit FramePoser(const CompiledModel& cm);
  /// A FrameSet with no frames yet, for this model (bodies, sites, ncam set).
  FrameSet emptyFrames(int stride = 1) const;
  /// Appends one frame per index of `rows` (rows of `s`) to `f`, with the row's thrust of every
  /// thruster (0 when `s` has no column for it). `ghost` (may be null): a table
  /// whose base pose at each frame time (interpolateBasePose) is the ghost's. Throws
  /// fssim::InputError (StatePoser's) when `s` does not name the model's joints.
  void append(const StateTable& s, const std::vector<int>& rows, const StateTable* ghost,
              FrameSet* f);

 private:
  const CompiledModel& cm_;
  MjDataPtr d_;
  std::vector<int> thrust_col_;  ///< per testbed thruster, its column in the table (-1: none)
};

/// Frames at every `stride`-th row of `s` and at its last row (FramePoser).
FrameSet computeFrames(const CompiledModel& cm, const StateTable& s, int stride,
                       const StateTable* ghost);

/// Rows per frame so that at most `max_frames` frames are made from `rows` rows.
int frameStride(int rows, int max_frames);

}  // namespace fssim::view
