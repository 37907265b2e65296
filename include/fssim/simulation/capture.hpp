#pragma once
/// @file capture.hpp
/// @brief A run's capture (the scenario's `capture:`, fssim/scenario/capture_spec.hpp): the
/// envelope watched at the capture frames, the latch, and what the summary reports.
///
/// Geometry, after each physics step (forward pass current): tool frame T at the tool's site
/// (`<link>_tool`), capture frame C at the fixture's (`<vehicle>_capture`), both in I:
///   distance = |p_T - p_C| [m];  angle = |atan2((x_T x -x_C) . z_I, x_T . -x_C)| [rad];
///   speed = |v_T - v_C| [m/s], the velocities of the material points at p_T (tool link) and
///   p_C (vehicle).
/// The latch is tried once: commanded, at the first step at or after `at`; automatic, at the
/// first step the tool is within the envelope's `position` of the capture point. It succeeds
/// when the whole envelope holds then. A probe latches at once; a gripper when its jaws have closed (closing_time
/// later; the envelope must still hold then). Latching switches on the weld
/// `capture_<link>_<vehicle>` in the run's own model (run_model.hpp) with relpose = the relative
/// pose at the latch (MuJoCo 2.2 weld data: anchor in body2, relpose position
/// R1^T (x2 + R2 anchor - x1) and quaternion q1^-1 q2), so the attachment is rigid from then on
/// and the constraint starts with zero error. A failure names its reason: outside the envelope
/// (which limit, by how much: e.g. a too-fast approach), moved out while the jaws closed, a bounce
/// (automatic: the servicer touched the target and separated before the tool came within
/// `position`), or no latch by the end.
///
/// Figures over the settle window [t_latch, t_latch + settle]: the impulse on the target (its
/// momentum change, m dv of its CoM [N s]), the base's change of CoM velocity and yaw rate;
/// peak |joint torque| per link from the latch to the end of the run.

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "fssim/model/compiled_model.hpp"
#include "fssim/scenario/capture_spec.hpp"

namespace fssim {

/// The relative state at the capture frames (above).
struct CaptureGeometry {
  double distance = 0.0, angle = 0.0, speed = 0.0;
};

/// What became of a capture.
struct CaptureResult {
  enum class State { Approach, Closing, Latched, Failed };
  State state = State::Approach;
  std::string vehicle, tool;
  std::string reason;  ///< why it failed ("" otherwise)
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double t_command = kNaN;  ///< latch commanded or triggered [s]
  double t_latch = kNaN;    ///< weld switched on [s]
  CaptureGeometry at_latch;  ///< at the latch (a failure: at the failing check; none judged: NaN)
  double t_first_contact = kNaN;   ///< first tool-target contact [s]
  Eigen::Vector3d impulse = Eigen::Vector3d::Zero();  ///< on the target over the window [N s]
  Eigen::Vector3d base_dtwist = Eigen::Vector3d::Zero();  ///< dvx, dvy [m/s], dwz [rad/s]
  bool window_complete = false;  ///< the run reached t_latch + settle
  std::vector<double> peak_torque;  ///< per link, |tau| max from the latch on [N m]
  bool latched() const { return state == State::Latched; }
};

const char* toString(CaptureResult::State s);

/// The latch's momentum prediction on ideal bearings (base and vehicles on slides along I x,
/// I y and a hinge about z). The combined system after the latch is one tree: base, links, and
/// the target a rigid leaf of the tool's link. Given its joint positions and rates (those of
/// `d`), the planar momentum h = (P_x, P_y, L_z about the origin of I) is affine in the base's
/// planar twist v = (vx, vy of the base CoM [m/s], wz [rad/s]): h(v) = h(0) + H v, H from three
/// unit twists (h: planarMomentum, L_z about the origin of I). Conservation through the latch (only internal forces act) gives
/// v = H^-1 (h_before - h(0)), and the target's twist is the tool link's rigid motion at the
/// target's CoM. `scratch` is an mjData of `m` (overwritten).
struct LatchPrediction {
  Eigen::Vector3d base = Eigen::Vector3d::Zero();    ///< vx, vy [m/s], wz [rad/s]
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< the target CoM's, same units
};
LatchPrediction predictLatchedTwists(const CompiledModel& cm, const mjModel* m, const mjData* d,
                                     mjData* scratch, int tool_link, int vehicle,
                                     const Eigen::Vector3d& h_before);

/// The latch as an impulsive constraint: the velocity jump that makes the weld's relative
/// velocity (6 rows: translation at its anchor, rotation) zero with the least kinetic-energy
/// change, dv = -M^-1 J^T lambda, (J M^-1 J^T) lambda = J v (a minimum-norm solve: on ideal
/// bearings three rows have no freedom), written into d->qvel (then mj_forward). The impulse is
/// internal and the weld's error zero at the latch, so the momentum of the whole system is
/// unchanged (to rounding) and the weld starts with nothing to correct: no latch transient.
/// Allocates (once per latch).
void applyLatchImpulse(const mjModel* m, mjData* d, int weld);

/// Planar momentum of every body (arm, base, vehicles) from MuJoCo's own subtree momenta of
/// the world body (mj_subtreeVel, its forward pass current): P = M v_c (P_x, P_y [kg m/s]) and
/// the angular momentum about z through the fixed point `o` of I [kg m^2/s],
/// L_z = (L_c + (c - o) x P)_z (L_c about the system CoM c). Overwrites `d`'s subtree_linvel
/// and subtree_angmom (outputs of the forward pass, nothing else).
Eigen::Vector3d planarMomentum(const mjModel* m, mjData* d,
                               const Eigen::Vector2d& o = Eigen::Vector2d::Zero());

class CaptureMonitor {
 public:
  CaptureMonitor(const CaptureSpec& spec, const CompiledModel& cm);
  /// After the physics step to time t (forward pass of `d` current; `tau` the torques that
  /// acted): the envelope, the latch (written into `m`, the run's own model), the figures.
  /// No allocation but a failure's reason text (once).
  /// Returns true at the step it latched: the caller then applies the latch's impulse
  /// (applyLatchImpulse) before the next step.
  bool afterStep(mjModel* m, const mjData* d, double t, const std::vector<double>& tau);
  int weld() const { return weld_; }
  /// The result as the run ends at t: a capture still waiting has failed ("no latch by the
  /// end").
  CaptureResult resultAtEnd(double t) const;
  /// Back to the start (the run's model is restored by its owner).
  void reset();
  const CaptureResult& result() const { return r_; }
  CaptureGeometry geometry(const mjModel* m, const mjData* d) const;
  /// State-row columns: capture_distance [m], capture_angle [rad], capture_speed [m/s],
  /// capture_latched (0, 1).
  static std::vector<std::string> columns();
  void sample(const mjModel* m, const mjData* d, double* out) const;

 private:
  bool inEnvelope(const CaptureGeometry& g, std::string* why) const;
  void latch(mjModel* m, const mjData* d, double t, const CaptureGeometry& g);
  void fail(double t, const CaptureGeometry& g, const std::string& why);
  bool touching(const mjModel* m, const mjData* d) const;
  void trackWindow(const mjModel* m, const mjData* d, double t, const std::vector<double>& tau);

  CaptureSpec spec_;
  int tool_body_ = -1, target_body_ = -1, base_body_ = -1;
  int tool_site_ = -1, capture_site_ = -1, weld_ = -1;
  int first_link_body_ = 0, last_link_body_ = 0;  ///< the servicer's links' body ids
  double closing_time_ = 0.0;
  CaptureResult r_;
  bool touched_ = false;
  Eigen::Vector3d target_p0_ = Eigen::Vector3d::Zero(), base_twist0_ = Eigen::Vector3d::Zero();
};

}  // namespace fssim
