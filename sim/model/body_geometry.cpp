#include "model/body_geometry.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace fssim::detail {

Transform linkZeroFrame(const Link& L) {
  Transform T = L.T_parent_joint;
  if (L.joint == JointType::Revolute) {
    T.R = T.R * Eigen::AngleAxisd(L.offset, L.axis).toRotationMatrix();
  } else {
    T.p = T.p + T.R * (L.axis * L.offset);
  }
  return T;
}

PrincipalInertia principalInertia(const Eigen::Matrix3d& I) {
  PrincipalInertia P;
  if (I(0, 1) == 0.0 && I(0, 2) == 0.0 && I(1, 2) == 0.0) {
    P.d = I.diagonal();
    return P;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  P.R = es.eigenvectors();
  if (P.R.determinant() < 0) P.R.col(2) *= -1.0;
  P.d = es.eigenvalues();
  P.diagonal = false;
  return P;
}

Shape baseBox(const Base& B) {
  Shape s;
  s.half = B.footprint / 2;
  return s;
}

Shape linkBar(const Link& L) {
  Shape s;
  s.pos = Eigen::Vector3d(L.length / 2, 0, 0);
  s.half = Eigen::Vector3d(L.length / 2, kLinkWidth / 2, kLinkThickness / 2);
  return s;
}

Shape linkHousing() {
  Shape s;
  s.type = Shape::Type::Cylinder;
  s.half = Eigen::Vector3d(kHousingRadius, kLinkThickness * 0.7, 0);
  return s;
}

Shape padDisc(const AirPad& pad) {
  Shape s;
  s.type = Shape::Type::Cylinder;
  s.pos = pad.position + Eigen::Vector3d(0, 0, kPadThickness / 2);
  s.half = Eigen::Vector3d(pad.radius, kPadThickness / 2, 0);
  return s;
}

Shape padContactSphere(const AirPad& pad) {
  Shape s;
  s.type = Shape::Type::Sphere;
  s.pos = pad.position + Eigen::Vector3d(0, 0, pad.radius);
  s.half = Eigen::Vector3d(pad.radius, 0, 0);
  return s;
}

}  // namespace fssim::detail
