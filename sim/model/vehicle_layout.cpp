#include "fssim/model/vehicle_layout.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <vector>

#include "model/body_geometry.hpp"

namespace fssim {

namespace {

using Polygon = std::vector<Eigen::Vector2d>;

// Overlap slack [m]: footprints that touch within it do not intersect.
constexpr double kTouchTol = 1e-12;

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Convex hull (Andrew's monotone chain), counter-clockwise.
Polygon hull(Polygon p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  Polygon h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k > 1 ? k - 1 : k);
  return h;
}

// Separating-axis test of two convex polygons.
bool intersect(const Polygon& a, const Polygon& b) {
  for (const Polygon* P : {&a, &b}) {
    for (std::size_t i = 0; i < P->size(); ++i) {
      const Eigen::Vector2d e = (*P)[(i + 1) % P->size()] - (*P)[i];
      const Eigen::Vector2d nrm(-e.y(), e.x());
      double amin = std::numeric_limits<double>::infinity(), amax = -amin;
      double bmin = amin, bmax = -amin;
      for (const auto& v : a) amin = std::min(amin, nrm.dot(v)), amax = std::max(amax, nrm.dot(v));
      for (const auto& v : b) bmin = std::min(bmin, nrm.dot(v)), bmax = std::max(bmax, nrm.dot(v));
      if (std::max(amin, bmin) >= std::min(amax, bmax) - kTouchTol * nrm.norm()) return false;
    }
  }
  return true;
}

// A shape of a body at world transform T, projected: the hull of its bounding box's corners.
Polygon outline(const detail::Shape& s, const Transform& T) {
  Eigen::Vector3d half = s.half;
  if (s.type == detail::Shape::Type::Cylinder)
    half = Eigen::Vector3d(s.half.x(), s.half.x(), s.half.y());
  Polygon p;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner(c & 1 ? half.x() : -half.x(), c & 2 ? half.y() : -half.y(),
                                 c & 4 ? half.z() : -half.z());
    const Eigen::Vector3d w = T.p + T.R * (s.pos + corner);
    p.emplace_back(w.x(), w.y());
  }
  return hull(p);
}

Transform planar(const Eigen::Vector3d& pose, double z) {
  Transform T;
  T.R = Eigen::AngleAxisd(pose.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.p = Eigen::Vector3d(pose.x(), pose.y(), z);
  return T;
}

// The base's footprint and every link's outline at base_pose, q: (name, polygon).
std::vector<std::pair<std::string, Polygon>> servicerOutlines(const Testbed& tb,
                                                              const Eigen::Vector3d& base_pose,
                                                              const Eigen::VectorXd& q) {
  std::vector<std::pair<std::string, Polygon>> out;
  const Transform T_IB = planar(base_pose, tb.base.com_height);
  out.emplace_back("the base's footprint", outline(detail::baseBox(tb.base), T_IB));
  std::vector<Transform> T_IL(tb.links.size());
  for (std::size_t i = 0; i < tb.links.size(); ++i) {
    const Link& L = tb.links[i];
    const Transform& P = L.parent < 0 ? T_IB : T_IL[static_cast<std::size_t>(L.parent)];
    Transform T0 = detail::linkZeroFrame(L);
    const double qi =
        q.size() > static_cast<Eigen::Index>(i) ? q[static_cast<Eigen::Index>(i)] : 0.0;
    if (L.joint == JointType::Revolute)
      T0.R = T0.R * Eigen::AngleAxisd(qi, L.axis).toRotationMatrix();
    else
      T0.p = T0.p + T0.R * (L.axis * qi);
    T_IL[i].R = P.R * T0.R;
    T_IL[i].p = P.p + P.R * T0.p;
    const std::string who = fmt::format("link '{}'", L.name);
    if (L.length > 0) out.emplace_back(who, outline(detail::linkBar(L), T_IL[i]));
    out.emplace_back(who, outline(detail::linkHousing(), T_IL[i]));
    out.emplace_back(who, outline(detail::padDisc(L.pad), T_IL[i]));
  }
  return out;
}

}  // namespace

VehicleLayoutProblem vehicleLayoutProblem(const Testbed& tb, const Eigen::Vector3d& base_pose,
                                          const Eigen::VectorXd& q) {
  if (tb.vehicles.empty()) return {};
  const auto servicer = servicerOutlines(tb, base_pose, q);
  std::vector<Polygon> feet;
  const Eigen::Vector2d half = tb.table_size / 2;
  for (std::size_t k = 0; k < tb.vehicles.size(); ++k) {
    const Vehicle& v = tb.vehicles[k];
    const int vi = static_cast<int>(k);
    feet.push_back(outline(detail::baseBox(v.body), planar(v.pose0, v.body.com_height)));
    for (const Eigen::Vector2d& c : feet.back())
      if (std::abs(c.x()) > half.x() || std::abs(c.y()) > half.y())
        return {vi, fmt::format("vehicle '{}' stands off the {} m x {} m table at t = 0 (its "
                                "footprint's corner at ({:.6g}, {:.6g}) m)",
                                v.name, tb.table_size.x(), tb.table_size.y(), c.x(), c.y())};
    for (std::size_t j = 0; j < k; ++j)
      if (intersect(feet[j], feet.back()))
        return {vi, fmt::format("vehicle '{}' overlaps vehicle '{}' at t = 0 (their footprints "
                                "intersect)",
                                v.name, tb.vehicles[j].name)};
    for (const auto& [who, poly] : servicer)
      if (intersect(poly, feet.back()))
        return {vi, fmt::format("vehicle '{}' overlaps {} at t = 0 (base at x = {:.6g} m, "
                                "y = {:.6g} m, yaw = {:.6g} rad)",
                                v.name, who, base_pose.x(), base_pose.y(), base_pose.z())};
  }
  return {};
}

}  // namespace fssim
