#pragma once
/// @file drift.hpp
/// @brief Base-drift propagator: the base pose that momentum conservation gives for a
/// prescribed joint trajectory (thesis Eq. 29, with the attitude propagated and any initial
/// momentum), and the thesis-style "frozen attitude" variant for comparison.
///
/// One general 6-DOF propagator; the planar (ideal bearings) case is its restriction by the
/// planar selection S (base x, y, yaw; planarSelection()). Base twist t0 = [omega_0; rdot_0] at
/// the base CoM, in I. Conserved: h_O = [angular momentum about the I origin; linear momentum]
/// (planar: only S^T of it, i.e. P_x, P_y and L_z, is conserved and used).
/// At each instant: h_0 = [L_O - r_0 x P; P], t0 = H0^-1 (h_0 - H0m qmdot) (planar:
/// (S^T H0 S)^-1 S^T (...)), integrated with Dormand-Prince 5(4).

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "fssim/dynamics/dopri5.hpp"
#include "fssim/dynamics/model.hpp"

namespace fssim::dyn {

/// A joint trajectory q(t), qdot(t) (n joints).
class JointTrajectory {
 public:
  virtual ~JointTrajectory() = default;
  virtual int size() const = 0;
  virtual void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q,
                        Eigen::Ref<Eigen::VectorXd> qdot) const = 0;
  /// Times where the trajectory is not smooth (sample knots): the integrator never steps
  /// across one. Ascending; may be empty.
  virtual const std::vector<double>& breakpoints() const { return none_; }

 private:
  std::vector<double> none_;
};

/// A trajectory given as a function of time.
class FunctionTrajectory : public JointTrajectory {
 public:
  using Fn = std::function<void(double, Eigen::Ref<Eigen::VectorXd>, Eigen::Ref<Eigen::VectorXd>)>;
  FunctionTrajectory(int n, Fn fn) : n_(n), fn_(std::move(fn)) {}
  int size() const override { return n_; }
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q,
                Eigen::Ref<Eigen::VectorXd> qdot) const override {
    fn_(t, q, qdot);
  }

 private:
  int n_;
  Fn fn_;
};

/// Piecewise cubic Hermite interpolation of samples (t_k, q_k, qdot_k) from a run: C1, exact
/// at the samples, qdot is the derivative of the interpolated q. Outside [t_0, t_K] the end
/// segments are extended.
class HermiteTrajectory : public JointTrajectory {
 public:
  /// `q` and `qdot` are n x K, one column per sample time; `t` ascending, K >= 2.
  HermiteTrajectory(std::vector<double> t, Eigen::MatrixXd q, Eigen::MatrixXd qdot);
  int size() const override { return static_cast<int>(q_.rows()); }
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q,
                Eigen::Ref<Eigen::VectorXd> qdot) const override;
  const std::vector<double>& breakpoints() const override { return t_; }

 private:
  std::vector<double> t_;
  Eigen::MatrixXd q_, qd_;
  mutable std::size_t last_ = 0;  // segment of the previous call (calls are mostly ordered)
};

/// Which base degrees of freedom move.
enum class BaseDof {
  Full,    ///< 6-DOF base (free and contact bearing models)
  Planar,  ///< x, y, yaw (ideal bearings): t0 = S [xdot, ydot, yawdot]
};

/// How H0, H0m are evaluated along the way.
enum class AttitudeMode {
  Propagated,  ///< at the current base attitude (correct)
  Frozen,      ///< at the initial base attitude, as the thesis listings do (for comparison)
};

struct DriftOptions {
  BaseDof dof = BaseDof::Full;
  AttitudeMode attitude = AttitudeMode::Propagated;
  Dopri5Options ode;
};

/// Base state at one output time.
struct DriftSample {
  double t = 0.0;
  BasePose pose;
  double yaw = 0.0;  ///< planar: integrated (continuous) yaw; full: atan2 of R_IB about z
  Vec6 t0 = Vec6::Zero();  ///< base twist at that time
};

class DriftPropagator {
 public:
  /// `model` and `traj` must outlive the propagator.
  DriftPropagator(const Model& model, const JointTrajectory& traj, const DriftOptions& opt);

  /// Conserved momentum h_O of the state (pose, base twist t0, joints at time t).
  Vec6 momentum(double t, const BasePose& pose, const Vec6& t0);

  /// Integrates from time `t_begin` at `pose0` (planar: yaw0 is its yaw, kept continuous)
  /// with conserved momentum `h_O` to each of `times` (ascending, >= t_begin).
  std::vector<DriftSample> run(double t_begin, const BasePose& pose0, double yaw0,
                               const Vec6& h_O, const std::vector<double>& times);

  const Dopri5Stats& stats() const { return stats_; }

 private:
  using State = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 7, 1>;
  void rhs(double t, const State& y, State& ydot);
  BasePose poseOf(const State& y) const;
  Vec6 twistAt(double t, const State& y);

  const Model& m_;
  const JointTrajectory& traj_;
  DriftOptions opt_;
  Workspace ws_;
  Eigen::VectorXd q_, qd_;
  Vec6 h_O_ = Vec6::Zero();
  Eigen::Matrix3d R_frozen_ = Eigen::Matrix3d::Identity();
  double z_ = 0.0;  // planar: base CoM height
  Dopri5Stats stats_;
};

}  // namespace fssim::dyn
