// The kinematic calibration's chain and parameter layout: the arm chain the planar model
// describes (calibrationChain), its parameters and starting point (kinematicChain), and the
// truth column (kinematicTruth).
#include "fssim/calibrate/kinematic.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "fssim/model/yaml_util.hpp"

namespace fssim::calib {

namespace {

constexpr double kDeg = M_PI / 180.0;
// Typical magnitudes of the angle and the base-to-joint-1 position parameters, for the
// "determined" test (sigma < 0.1 scale) [rad, m].
constexpr double kAngleScale = 10.0 * kDeg;
constexpr double kPlacementScale = 0.1;
// Straightness of a joint frame accepted as "unrotated" / "about z".
constexpr double kFrameTol = 1e-9;

// The thesis's kinematic calibration of its 4-link arm (Figure 64), by chain position.
constexpr double kThesisLength[4] = {0.382532, 0.382532, 0.382532, 0.335136};
constexpr double kThesisOffsetDeg[4] = {0.0, 5.801469, -3.402930, -1.391795};
constexpr double kThesisBase[3] = {0.205857, 0.015531, 18.211043 * kDeg};

std::string linkList(const Testbed& tb, const std::vector<int>& links) {
  std::string s;
  for (int i : links)
    s += fmt::format("{}{}", s.empty() ? "" : ",", tb.links[static_cast<std::size_t>(i)].name);
  return s;
}

const Arm& findArm(const Testbed& tb, const std::string& arm) {
  if (arm.empty()) {
    if (tb.arms.size() == 1) return tb.arms[0];
    std::string names;
    for (const Arm& a : tb.arms) names += fmt::format("{}{}", names.empty() ? "" : ", ", a.name);
    throw InputError(
        tb.source, 0, "arms",
        fmt::format("the testbed has {} arms ({}): name one with --arm", tb.arms.size(), names));
  }
  for (const Arm& a : tb.arms)
    if (a.name == arm) return a;
  throw InputError(tb.source, 0, "arms", fmt::format("no arm named '{}'", arm));
}

// Estimate of a group of links: the mean of their values; `uniform` when they agree.
double groupValue(const std::vector<double>& v, bool* uniform) {
  double s = 0;
  for (double x : v) s += x;
  const double mean = s / static_cast<double>(v.size());
  if (uniform) {
    *uniform = true;
    for (double x : v)
      if (std::abs(x - v[0]) > 1e-12) *uniform = false;
  }
  return mean;
}

}  // namespace

std::vector<int> calibrationChain(const Testbed& tb, const std::string& arm_name,
                                  const std::string& ee) {
  const Arm& arm = findArm(tb, arm_name);
  std::vector<int> leaves;
  for (int i : arm.links)
    if (tb.links[static_cast<std::size_t>(i)].isLeaf()) leaves.push_back(i);
  int leaf = -1;
  if (ee.empty()) {
    if (leaves.size() != 1)
      throw InputError(tb.source, 0, "arms",
                       fmt::format("arm '{}' has {} end effectors ({}): name one with --ee",
                                   arm.name, leaves.size(), linkList(tb, leaves)));
    leaf = leaves[0];
  } else {
    for (int i : leaves)
      if (tb.links[static_cast<std::size_t>(i)].name == ee) leaf = i;
    if (leaf < 0)
      throw InputError(tb.source, 0, "arms",
                       fmt::format("'{}' is not an end effector of arm '{}' (leaves: {})", ee,
                                   arm.name, linkList(tb, leaves)));
  }
  std::vector<int> chain;
  for (int i = leaf; i >= 0; i = tb.links[static_cast<std::size_t>(i)].parent) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  // The planar model: revolute joints about z, each joint at its parent's distal point.
  for (int i : chain) {
    const Link& L = tb.links[static_cast<std::size_t>(i)];
    if (L.joint != JointType::Revolute || (L.axis - Eigen::Vector3d::UnitZ()).norm() > kFrameTol)
      throw InputError(tb.source, 0, L.name,
                       "the kinematic calibration needs revolute joints about the link's z axis");
    const Transform& T = L.T_parent_joint;
    const bool planar_R = std::abs(T.R(2, 2) - 1.0) < kFrameTol;
    bool placed = planar_R;
    if (L.parent >= 0) {
      const double a_parent = tb.links[static_cast<std::size_t>(L.parent)].length;
      placed = (T.R - Eigen::Matrix3d::Identity()).norm() < kFrameTol &&
               std::abs(T.p.x() - a_parent) < kFrameTol && std::abs(T.p.y()) < kFrameTol;
    }
    if (!placed)
      throw InputError(tb.source, 0, L.name,
                       "the kinematic calibration needs each joint at its parent's distal point "
                       "(a, 0, 0), unrotated (no 'attach'), and joint 1 rotated about z only");
  }
  return chain;
}

namespace {

// The parameter vector as it is built: each parameter with its starting value.
struct ParamList {
  std::vector<Parameter>& params;
  std::vector<double> x0;

  int add(Parameter p) {
    x0.push_back(p.initial);
    params.push_back(std::move(p));
    return static_cast<int>(params.size()) - 1;
  }
};

// Lengths: per link, or grouped like the thesis (all but the last share one). GCC 12 at -O3
// reports a false -Wrestrict in the inlined string assignment below (GCC bug 105329).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wrestrict"
#endif
void addLengths(const Testbed& tb, const KinematicOptions& opt, PlanarChain& c, ParamList& list) {
  const int n = c.size();
  const bool thesis4 = n == 4;
  std::vector<std::vector<int>> groups;
  if (opt.group == Group::Thesis && n > 1) {
    std::vector<int> first;
    for (int k = 0; k + 1 < n; ++k) first.push_back(k);
    groups = {first, {n - 1}};
  } else {
    for (int k = 0; k < n; ++k) groups.push_back({k});
  }
  for (const auto& g : groups) {
    Parameter p;
    std::vector<int> links;
    std::vector<double> vals, thesis;
    for (int k : g) {
      links.push_back(c.links[static_cast<std::size_t>(k)]);
      vals.push_back(c.length_fixed[static_cast<std::size_t>(k)]);
      if (thesis4) thesis.push_back(kThesisLength[k]);
    }
    p.name = fmt::format("length[{}]", linkList(tb, links));
    p.unit = "m";
    p.links = links;
    p.initial = groupValue(vals, nullptr);
    p.scale = std::abs(p.initial);
    bool uniform = false;
    if (thesis4) {
      const double tv = groupValue(thesis, &uniform);
      if (uniform) p.thesis = tv;
    }
    const int idx = list.add(p);
    for (int k : g) c.length_param[static_cast<std::size_t>(k)] = idx;
  }
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

// Offsets of joints 2..n (joint 1's is carried by base_to_joint1.theta).
void addOffsets(const Testbed& tb, PlanarChain& c, ParamList& list) {
  const int n = c.size();
  for (int k = 1; k < n; ++k) {
    Parameter p;
    const int li = c.links[static_cast<std::size_t>(k)];
    p.name = fmt::format("offset[{}]", tb.links[static_cast<std::size_t>(li)].name);
    p.unit = "deg";
    p.display = 1.0 / kDeg;
    p.links = {li};
    p.initial = c.offset_fixed[static_cast<std::size_t>(k)];
    p.scale = kAngleScale;
    if (n == 4) p.thesis = kThesisOffsetDeg[k] * kDeg;
    c.offset_param[static_cast<std::size_t>(k)] = list.add(p);
  }
}

// Base to joint 1, in the face frame F.
void addBasePlacement(const Arm& arm, const Face& F, PlanarChain& c, ParamList& list) {
  const Eigen::Matrix3d R_BF =
      Eigen::AngleAxisd(F.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p_F = R_BF.transpose() * arm.T_base_joint1.p;
  const Eigen::Matrix3d R_FJ = R_BF.transpose() * arm.T_base_joint1.R;
  const double th_F = std::atan2(R_FJ(1, 0), R_FJ(0, 0));
  const char* names[3] = {"base_to_joint1.x", "base_to_joint1.y", "base_to_joint1.theta"};
  const double init[3] = {p_F.x(), p_F.y(), th_F};
  int* idx[3] = {&c.base_x_param, &c.base_y_param, &c.base_theta_param};
  for (int k = 0; k < 3; ++k) {
    Parameter p;
    p.name = names[k];
    p.unit = k < 2 ? "m" : "deg";
    p.display = k < 2 ? 1.0 : 1.0 / kDeg;
    p.initial = init[k];
    p.scale = k < 2 ? std::max(std::abs(init[k]), kPlacementScale) : kAngleScale;
    if (c.size() == 4) p.thesis = kThesisBase[k];
    *idx[k] = list.add(p);
  }
  c.base_x_fixed = p_F.x();
  c.base_y_fixed = p_F.y();
  c.base_theta_fixed = th_F;
}

}  // namespace

PlanarChain kinematicChain(const Testbed& tb, const KinematicOptions& opt, Eigen::VectorXd& x,
                           std::vector<Parameter>& params) {
  PlanarChain c;
  c.links = calibrationChain(tb, opt.arm, opt.ee);
  const Arm& arm =
      tb.arms[static_cast<std::size_t>(tb.links[static_cast<std::size_t>(c.links[0])].arm)];
  const Face& F = tb.base.faces[static_cast<std::size_t>(arm.face)];
  c.face_yaw = F.yaw;
  c.marker_x = tb.base.marker.x();
  c.marker_y = tb.base.marker.y();
  const int n = c.size();
  c.length_param.assign(static_cast<std::size_t>(n), -1);
  c.offset_param.assign(static_cast<std::size_t>(n), -1);
  for (int k = 0; k < n; ++k) {
    const Link& L = tb.links[static_cast<std::size_t>(c.links[static_cast<std::size_t>(k)])];
    c.length_fixed.push_back(L.length);
    c.offset_fixed.push_back(L.offset);
  }
  params.clear();
  ParamList list{params, {}};
  addLengths(tb, opt, c, list);
  addOffsets(tb, c, list);
  addBasePlacement(arm, F, c, list);
  x = Eigen::Map<const Eigen::VectorXd>(list.x0.data(),
                                        static_cast<Eigen::Index>(list.x0.size()));
  return c;
}

void kinematicTruth(const Testbed& truth, const KinematicOptions& opt,
                    std::vector<Parameter>& params) {
  Eigen::VectorXd xt;
  std::vector<Parameter> pt;
  kinematicChain(truth, opt, xt, pt);
  for (Parameter& q : params) {
    for (std::size_t j = 0; j < pt.size(); ++j) {
      if (pt[j].name != q.name) continue;
      bool uniform = true;
      if (q.name.rfind("length[", 0) == 0) {
        std::vector<double> v;
        for (int li : pt[j].links) v.push_back(truth.links[static_cast<std::size_t>(li)].length);
        groupValue(v, &uniform);
      }
      if (uniform) q.truth = xt[static_cast<Eigen::Index>(j)];
    }
  }
}

}  // namespace fssim::calib
