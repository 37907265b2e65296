#pragma once
/// @file mjcf.hpp
/// @brief MJCF generation from a testbed, and compiling it into a MuJoCo model.
///
/// Names in the generated model (stable; other parts look things up by them):
/// - bodies: `base`, then one per link named after the link;
/// - base joints: `base_x`, `base_y`, `base_yaw` (ideal) or `base_free` (contact, free);
/// - link joints and their actuators (motor, torque at the output): the link's name;
/// - sensors: `<link>_q` (jointpos), `<link>_qdot` (jointvel), `<link>_tau` (actuatorfrc);
///   `base_pos`/`base_quat` and `<leaf>_ee_pos`/`<leaf>_ee_quat` (framepos/framequat);
/// - sites: `base_marker` (VICON), `<leaf>_ee` at the distal end (a, 0, 0) of every leaf link,
///   `<link>_pad` and `base_pad<k>` at the air pads' contact points;
/// - vehicles (Testbed::vehicles), bodies after the base's subtree: body `<vehicle>`, joints
///   `<vehicle>_x`, `<vehicle>_y`, `<vehicle>_yaw` (ideal) or `<vehicle>_free`, visual geoms
///   `<vehicle>_<part>` (the FSS's decks, posts, tank), with capture geometry a collision box
///   `<vehicle>_box` (group 3), sites `<vehicle>_marker` (VICON) and `<vehicle>_pad<k>`; the body stands at
///   the vehicle's t = 0 pose, so its qpos0 is that pose (the slides' qpos is the displacement
///   from it);
/// - cameras: `top` (table from above), `oblique`, `track` (follows the base);
/// - base actuators when fitted (sim/model/base_actuators_mjcf.hpp): site and motor
///   `base_thruster_<name>` per thruster; body, hinge and motor `base_wheel` (after the links).

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "fssim/model/model_options.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim {

/// The MJCF text for `tb`. Deterministic: the same testbed and options give the same bytes.
/// Every name and string is XML-escaped (fssim/model/names.hpp). Throws fssim::InputError
/// (naming Testbed::source and the pad's key) if the contact bearing model is asked for with a
/// pad off the table, std::invalid_argument for an unknown integrator.
std::string generateMjcf(const Testbed& tb, const ModelOptions& opt);

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// Compiles MJCF text in memory. Throws std::runtime_error with MuJoCo's message on failure or
/// on any compiler warning. Counted by mjcfCompileCount().
MjModelPtr compileMjcf(const std::string& xml);

/// Number of compileMjcf calls in this process so far (thread-safe).
long mjcfCompileCount();

/// generateMjcf + compileMjcf.
MjModelPtr buildMujocoModel(const Testbed& tb, const ModelOptions& opt);

}  // namespace fssim
