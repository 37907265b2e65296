#pragma once
/// @file drift_trajectory.hpp
/// @brief Prescribed joint trajectories q(t), qdot(t) that drive the base-drift propagator
/// (fssim/dynamics/drift.hpp): a function of time, a straight joint-space segment, or cubic
/// Hermite interpolation of recorded samples. Joint order and units: docs/NOTATION.md.

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace fssim::dyn {

/// A joint trajectory q(t), qdot(t) (n joints) [rad or m; per s].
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

/// The straight joint-space segment q(t) = q_a + t (q_b - q_a), qdot = q_b - q_a, for t in
/// [0, 1] (extended beyond). The base drift of momentum-conserving motion from rest depends on
/// the joint path and not on its timing (the balance is homogeneous in qdot), so a segment's
/// drift over t in [0, 1] is that of any timing of the same straight path.
class SegmentTrajectory : public JointTrajectory {
 public:
  explicit SegmentTrajectory(int n) : q_a_(Eigen::VectorXd::Zero(n)), dq_(q_a_) {}
  /// Sets the end points (n each). No allocation.
  void set(const Eigen::Ref<const Eigen::VectorXd>& q_a,
           const Eigen::Ref<const Eigen::VectorXd>& q_b) {
    q_a_ = q_a;
    dq_ = q_b - q_a;
  }
  int size() const override { return static_cast<int>(q_a_.size()); }
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q,
                Eigen::Ref<Eigen::VectorXd> qdot) const override {
    q = q_a_ + t * dq_;
    qdot = dq_;
  }

 private:
  Eigen::VectorXd q_a_, dq_;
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

}  // namespace fssim::dyn
