#pragma once
/// @file planar_fk.hpp
/// @brief The parametric forward kinematics of the kinematic calibration: one planar serial
/// chain of revolute z joints (the MARSMAN arm), from the captured base pose to the end
/// effector, written once as a template so that it runs on doubles (reporting, tests) and on
/// Ceres Jets (automatic derivatives). Nothing else in fssim uses it: simulation and control go
/// through the analytic model (fssim/dynamics) and MuJoCo.
///
/// The model (docs/CALIBRATION.md, "Kinematic model"; frames as in docs/NOTATION.md):
///   base CoM      p_B   = p_marker - R(th0) m_xy          (m_xy: base marker in B)
///   joint 1       p_1   = p_B + R(th0 + psi_F) [x_BJ1, y_BJ1]
///                 phi_1 = th0 + psi_F + theta_BJ1 + q_1 + o_1
///   link k        p_k+1 = p_k + a_k [cos phi_k, sin phi_k]
///                 phi_k+1 = phi_k + q_k+1 + o_k+1
///   end effector  (x, y) = p_n+1, theta = phi_n
/// with psi_F the yaw of the arm's mounting face, a_k the DH lengths, o_k the joint offsets and
/// q_k the joint readings. Joint 1's offset o_1 is not estimated: it cannot be told apart from
/// theta_BJ1 (thesis Ch. V.F), so theta_BJ1 carries both.

#include <cmath>
#include <vector>

namespace fssim::calib {

/// Where each quantity of the chain comes from: an entry of the estimated parameter vector
/// (index >= 0) or a fixed value (index -1).
struct PlanarChain {
  double face_yaw = 0.0;             ///< psi_F [rad]
  double marker_x = 0.0;             ///< base marker in B, x [m]
  double marker_y = 0.0;             ///< base marker in B, y [m]
  std::vector<int> links;            ///< testbed link indices, root to end effector
  std::vector<int> length_param;     ///< per chain link: parameter index of a_k, or -1
  std::vector<double> length_fixed;  ///< a_k when not estimated [m]
  std::vector<int> offset_param;     ///< per chain link: parameter index of o_k, or -1
  std::vector<double> offset_fixed;  ///< o_k when not estimated [rad]
  int base_x_param = -1, base_y_param = -1, base_theta_param = -1;
  double base_x_fixed = 0.0, base_y_fixed = 0.0, base_theta_fixed = 0.0;  ///< [m, m, rad]

  int size() const { return static_cast<int>(links.size()); }
};

/// End-effector pose [x, y, theta] in I predicted from the base (marker) pose
/// `base` = [x, y, theta], the joint readings `q` of the chain's links (chain order) and the
/// parameters `p`. theta is not wrapped. The base pose is of its own scalar type B: doubles
/// when it is taken as measured, Jets when it is estimated with the parameters (the
/// errors-in-variables calibration, docs/CALIBRATION.md).
template <typename T, typename B>
void planarEndEffector(const PlanarChain& c, const T* p, const B* base, const double* q, T* ee) {
  using std::cos;
  using std::sin;
  auto value = [p](int idx, double fixed) { return idx >= 0 ? p[idx] : T(fixed); };
  const B th0 = base[2];
  const B c0 = cos(th0), s0 = sin(th0);
  // Base CoM from the marker.
  const B xB = base[0] - (c0 * c.marker_x - s0 * c.marker_y);
  const B yB = base[1] - (s0 * c.marker_x + c0 * c.marker_y);
  // Joint 1 on the face.
  const B psi = th0 + c.face_yaw;
  const B cp = cos(psi), sp = sin(psi);
  const T bx = value(c.base_x_param, c.base_x_fixed);
  const T by = value(c.base_y_param, c.base_y_fixed);
  T x = xB + cp * bx - sp * by;
  T y = yB + sp * bx + cp * by;
  T phi = psi + value(c.base_theta_param, c.base_theta_fixed);
  // Links: rotate by the joint, then walk the link's length.
  for (int k = 0; k < c.size(); ++k) {
    phi += q[k] + value(c.offset_param[k], c.offset_fixed[k]);
    const T a = value(c.length_param[k], c.length_fixed[k]);
    x += a * cos(phi);
    y += a * sin(phi);
  }
  ee[0] = x;
  ee[1] = y;
  ee[2] = phi;
}

}  // namespace fssim::calib
