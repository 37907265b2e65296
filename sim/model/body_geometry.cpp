#include "model/body_geometry.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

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

namespace {

Shape box(const Eigen::Vector3d& pos, const Eigen::Vector3d& half) {
  Shape s;
  s.pos = pos;
  s.half = half;
  return s;
}

// A cylinder along B z from height z0 to z1 [m].
Shape column(double x, double y, double r, double z0, double z1) {
  Shape s;
  s.type = Shape::Type::Cylinder;
  s.pos = Eigen::Vector3d(x, y, (z0 + z1) / 2);
  s.half = Eigen::Vector3d(r, (z1 - z0) / 2, 0);
  return s;
}

// The mount plate of one arm: on its face (outer side at the face, kDeckThickness thick), or
// reaching out to joint 1 when that lies farther out; in the face frame, then turned into B
// (faces are multiples of 90 deg, so the box stays axis aligned in B).
Shape mountPlate(const Base& B, const ArmMount& a) {
  const bool y_face = std::abs(std::sin(a.yaw)) > 0.5;
  const double c = std::round(std::cos(a.yaw)), s = std::round(std::sin(a.yaw));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(std::atan2(s, c), Eigen::Vector3d::UnitZ())
                                .toRotationMatrix();
  const Eigen::Vector3d pF = R.transpose() * a.joint1;
  const double face = (y_face ? B.footprint.y() : B.footprint.x()) / 2;
  const double x0 = face, x1 = std::max(face + kDeckThickness, pF.x());
  const Eigen::Vector3d centreF((x0 + x1) / 2, pF.y(), pF.z());
  Eigen::Vector3d half((x1 - x0) / 2, kMountPlateHalfWidth, kMountPlateHalfHeight);
  if (y_face) std::swap(half.x(), half.y());
  return box(R * centreF, half);
}

}  // namespace

std::vector<BasePart> basePartShapes(const Base& B, const std::vector<ArmMount>& arms) {
  using M = BasePart::Material;
  const Eigen::Vector3d h = B.footprint / 2;
  // Decks of at most a quarter of the base's height each, so that the posts and the tank between
  // them keep a positive length on a thin footprint (review finding: 24 mm and below).
  const double t = std::min(kDeckThickness, h.z() / 2);
  std::vector<BasePart> out;
  const Eigen::Vector3d deck(h.x(), h.y(), t / 2);
  out.push_back({"deck_bottom", M::Deck, box(Eigen::Vector3d(0, 0, -h.z() + t / 2), deck)});
  out.push_back({"deck_top", M::Deck, box(Eigen::Vector3d(0, 0, h.z() - t / 2), deck)});
  const double inset = std::min(kPostRadius, std::min(h.x(), h.y()) / 4);
  int k = 0;
  for (const double sx : {1.0, -1.0})
    for (const double sy : {1.0, -1.0})
      out.push_back({"post" + std::to_string(k++), M::Post,
                     column(sx * (h.x() - inset), sy * (h.y() - inset), inset, -h.z() + t,
                            h.z() - t)});
  const double tank_r = kTankRadiusFraction * std::min(B.footprint.x(), B.footprint.y());
  out.push_back({"tank", M::Tank, column(0, 0, tank_r, -h.z() + t, h.z() - t)});
  for (std::size_t i = 0; i < B.pads.size(); ++i) {
    const AirPad& p = B.pads[i];
    const double top = p.position.z() + kPadThickness;
    if (top < -h.z())
      out.push_back({"pad" + std::to_string(i) + "_stud", M::Stud,
                     column(p.position.x(), p.position.y(), kStudRadiusFraction * p.radius, top,
                            -h.z())});
  }
  for (std::size_t i = 0; i < arms.size(); ++i)
    out.push_back({"mount" + std::to_string(i), M::Mount, mountPlate(B, arms[i])});
  return out;
}

std::vector<ArmMount> armMounts(const Testbed& tb) {
  std::vector<ArmMount> out;
  for (const Arm& a : tb.arms)
    out.push_back({tb.base.faces[static_cast<std::size_t>(a.face)].yaw, a.T_base_joint1.p});
  return out;
}

Shape linkBar(const Link& L) {
  Shape s;
  s.pos = Eigen::Vector3d(L.length / 2, 0, 0);
  s.half = Eigen::Vector3d(L.length / 2, kLinkWidth / 2, kLinkThickness / 2);
  return s;
}

std::vector<Shape> toolShapes(const Link& L) {
  const Tool& t = L.tool;
  std::vector<Shape> out;
  if (!t.fitted()) return out;
  Shape s;
  s.pos = Eigen::Vector3d(L.length + t.length / 2, 0, 0);
  if (t.kind == Tool::Kind::Probe) {
    s.half = Eigen::Vector3d(t.length / 2, t.radius, t.radius);
    out.push_back(s);
    return out;
  }
  s.half = Eigen::Vector3d(t.length / 2, t.radius, kLinkThickness / 2);
  for (int side : {-1, 1}) {
    s.pos.y() = side * (t.finger_gap / 2 + t.radius);
    out.push_back(s);
  }
  return out;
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
