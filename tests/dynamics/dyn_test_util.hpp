#pragma once
// Helpers for the dynamics tests: random testbeds (trees with 3-D axes, mid-arm branches,
// prismatic joints) built directly as fssim::Testbed, random states, comparisons.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "fssim/dynamics/model.hpp"
#include "fssim/model/testbed.hpp"
#include "fssim/model/testbed_loader.hpp"

namespace fssim::test {

inline double uniform(std::mt19937& g, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(g);
}

inline Eigen::Vector3d randomUnit(std::mt19937& g) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(g), n(g), n(g));
  return v.normalized();
}

inline Eigen::Matrix3d randomRotation(std::mt19937& g) {
  Eigen::Quaterniond q(uniform(g, -1, 1), uniform(g, -1, 1), uniform(g, -1, 1), uniform(g, -1, 1));
  return q.normalized().toRotationMatrix();
}

// Physical inertia: principal moments within a factor 2 (triangle inequality holds), random axes.
inline Eigen::Matrix3d randomInertia(std::mt19937& g, double lo, double hi) {
  const Eigen::Matrix3d R = randomRotation(g);
  const Eigen::Vector3d d(uniform(g, lo, hi), uniform(g, lo, hi), uniform(g, lo, hi));
  Eigen::Matrix3d I = R * d.asDiagonal() * R.transpose();
  return 0.5 * (I + I.transpose());
}

// prefix + number (appending: GCC 12 warns falsely on literal + std::string under -O3).
inline std::string join(const char* prefix, unsigned k) {
  std::string s(prefix);
  s.append(std::to_string(k));
  return s;
}

/// A random testbed: `n` links on one or two arms, parents drawn among any earlier link of the
/// arm (so branches start mid-arm), 3-D axes and joint placements, about a quarter prismatic,
/// offsets and armature. Stored depth-first as docs/NOTATION.md requires.
inline Testbed randomTestbed(unsigned seed, int n, int arms = 2) {
  std::mt19937 g(seed);
  Testbed tb;
  tb.name = join("random_tree_", seed);
  tb.source = tb.name;
  tb.source.append(".yaml");
  tb.base.mass = uniform(g, 8, 14);
  tb.base.inertia = randomInertia(g, 0.15, 0.28);
  tb.base.footprint = Eigen::Vector3d(0.32, 0.32, 0.4);
  tb.base.com_height = 0.25;
  // Draw links in creation order with parents among earlier links of the same arm.
  struct Raw {
    Link L;
    int arm, parent;  // parent in creation order, -1 = base
  };
  std::vector<Raw> raw;
  std::vector<int> arm_of_root(static_cast<std::size_t>(arms), -1);
  for (int i = 0; i < n; ++i) {
    Raw r;
    r.arm = i < arms ? i : static_cast<int>(g() % static_cast<unsigned>(arms));
    std::vector<int> candidates;
    for (int j = 0; j < i; ++j)
      if (raw[static_cast<std::size_t>(j)].arm == r.arm) candidates.push_back(j);
    r.parent = candidates.empty() ? -1 : candidates[g() % candidates.size()];
    Link& L = r.L;
    L.name = join("L", static_cast<unsigned>(i));
    L.type = "random";
    L.joint = uniform(g, 0, 1) < 0.25 ? JointType::Prismatic : JointType::Revolute;
    L.axis = randomUnit(g);
    L.offset = L.joint == JointType::Revolute ? uniform(g, -0.5, 0.5) : uniform(g, -0.05, 0.05);
    L.lower = L.joint == JointType::Revolute ? -M_PI / 2 : -0.1;
    L.upper = -L.lower;
    L.mass = uniform(g, 1.0, 3.0);
    L.length = uniform(g, 0.2, 0.4);
    L.com = Eigen::Vector3d(L.length * uniform(g, 0.3, 0.7), uniform(g, -0.03, 0.03),
                            uniform(g, -0.03, 0.03));
    L.inertia = randomInertia(g, 0.02, 0.038);
    L.armature = uniform(g, 0.0, 0.01);
    L.T_parent_joint.R = randomRotation(g);
    L.T_parent_joint.p =
        Eigen::Vector3d(uniform(g, 0.1, 0.4), uniform(g, -0.1, 0.1), uniform(g, -0.1, 0.1));
    L.pad.position = L.com;
    raw.push_back(r);
  }
  // Arms and depth-first storage.
  tb.arms.resize(static_cast<std::size_t>(arms));
  std::vector<std::vector<int>> kids(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i)
    if (raw[i].parent >= 0)
      kids[static_cast<std::size_t>(raw[i].parent)].push_back(static_cast<int>(i));
  std::function<void(int, int)> visit = [&](int i, int parent_global) {
    const int gi = static_cast<int>(tb.links.size());
    Link L = raw[static_cast<std::size_t>(i)].L;
    L.arm = raw[static_cast<std::size_t>(i)].arm;
    L.parent = parent_global;
    tb.links.push_back(L);
    if (parent_global >= 0)
      tb.links[static_cast<std::size_t>(parent_global)].children.push_back(gi);
    tb.arms[static_cast<std::size_t>(L.arm)].links.push_back(gi);
    for (int k : kids[static_cast<std::size_t>(i)]) visit(k, gi);
  };
  for (int a = 0; a < arms; ++a) {
    Arm& arm = tb.arms[static_cast<std::size_t>(a)];
    arm.name = join("arm", static_cast<unsigned>(a));
    arm.face = a;
    for (std::size_t i = 0; i < raw.size(); ++i)
      if (raw[i].arm == a && raw[i].parent < 0) {
        arm.T_base_joint1 = raw[i].L.T_parent_joint;
        visit(static_cast<int>(i), -1);
      }
  }
  validateTestbed(tb);
  return tb;
}

/// A random state: base pose (full 3-D unless planar), joints inside their travel, rates.
struct RandomState {
  dyn::BasePose pose;
  Eigen::VectorXd qm, qmdot, qmddot;
  dyn::Vec6 t0, t0dot;
};

inline RandomState randomState(std::mt19937& g, const dyn::Model& m, bool planar) {
  RandomState s;
  if (planar) {
    s.pose =
        dyn::planarPose(uniform(g, -1, 1), uniform(g, -1, 1), uniform(g, -3, 3), m.base_com_height);
    s.t0 << 0, 0, uniform(g, -1, 1), uniform(g, -0.5, 0.5), uniform(g, -0.5, 0.5), 0;
    s.t0dot << 0, 0, uniform(g, -1, 1), uniform(g, -1, 1), uniform(g, -1, 1), 0;
  } else {
    s.pose.R_IB = randomRotation(g);
    s.pose.p_I_B = Eigen::Vector3d(uniform(g, -1, 1), uniform(g, -1, 1), uniform(g, 0, 1));
    for (int k = 0; k < 6; ++k) {
      s.t0[k] = uniform(g, -1, 1);
      s.t0dot[k] = uniform(g, -1, 1);
    }
  }
  s.qm.resize(m.n);
  s.qmdot.resize(m.n);
  s.qmddot.resize(m.n);
  for (int i = 0; i < m.n; ++i) {
    const bool rev = m.links[static_cast<std::size_t>(i)].revolute;
    s.qm[i] = rev ? uniform(g, -1.4, 1.4) : uniform(g, -0.09, 0.09);
    s.qmdot[i] = rev ? uniform(g, -1.5, 1.5) : uniform(g, -0.2, 0.2);
    s.qmddot[i] = uniform(g, -2, 2);
  }
  return s;
}

/// max |a - b| / max(1, max |b|).
inline double relDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

/// models/NAME.yaml of the source tree. (Not `modelPath`: tests/support/paths.hpp has that name
/// for a file name with its extension, and two inline functions of one signature in one program
/// are one function.)
inline std::string testbedPath(const std::string& name) {
  return std::string(FSSIM_SOURCE_DIR) + "/models/" + name + ".yaml";
}

/// The shipped testbeds (every models/*.yaml), sorted by name.
inline std::vector<std::string> shippedTestbeds() {
  std::vector<std::string> out;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(FSSIM_SOURCE_DIR) + "/models"))
    if (e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace fssim::test
