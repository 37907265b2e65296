// `fssim dynamics TESTBED.yaml [--q ...] [--qdot ...] [--base x,y,yaw | x,y,z,qw,qx,qy,qz]`:
// the analytic model's H0, H0m, Hm, C, the base twist from momentum conservation and the
// system CoM at one state, as JSON with its ordering and frames (docs/NOTATION.md).
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/command.hpp"
#include "fssim/dynamics/inverse_dynamics.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::cli {
namespace {

using json = nlohmann::ordered_json;

struct DynamicsArgs {
  std::string testbed;
  std::string q, qdot, base, bearing, output;
};

// "a,b,c" -> numbers; InputError naming the option otherwise.
Eigen::VectorXd parseList(const std::string& text, const std::string& key) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const double x = std::stod(item, &used);
      if (item.find_first_not_of(" \t", used) != std::string::npos)
        throw std::invalid_argument(item);
      v.push_back(x);
    } catch (const std::exception&) {
      throw InputError("command line", 0, key, fmt::format("'{}' is not a number", item));
    }
  }
  return Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

json rows(const Eigen::MatrixXd& M) {
  json a = json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    a.push_back(row);
  }
  return a;
}

json list(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

std::function<int()> setupDynamics(CLI::App& app) {
  auto a = std::make_shared<DynamicsArgs>();
  app.add_option("testbed", a->testbed, "testbed description (models/*.yaml)")->required();
  app.add_option("--q", a->q, "joint positions, comma-separated [rad or m] (default: 0)");
  app.add_option("--qdot", a->qdot, "joint rates, comma-separated [rad/s or m/s] (default: 0)");
  app.add_option("--base", a->base,
                 "base pose: x,y,yaw (planar, CoM at the file's height) or x,y,z,qw,qx,qy,qz "
                 "(default: 0,0,0)");
  app.add_option("--bearing", a->bearing, "bearing model for gravity (default: the file's)")
      ->check(CLI::IsMember({"ideal", "contact", "free"}));
  app.add_option("-o,--output", a->output, "JSON file to write (default: stdout)");
  return [a] {
    const Testbed tb = loadTestbed(a->testbed);
    const BearingModel bearing = a->bearing.empty() ? tb.bearing : parseBearingModel(a->bearing);
    const dyn::Model m(tb, dyn::gravityFor(tb, bearing));
    const int n = m.n;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(n), qdot = Eigen::VectorXd::Zero(n);
    if (!a->q.empty()) q = parseList(a->q, "--q");
    if (!a->qdot.empty()) qdot = parseList(a->qdot, "--qdot");
    if (q.size() != n)
      throw InputError("command line", 0, "--q",
                       fmt::format("expected {} joint values, got {}", n, q.size()));
    if (qdot.size() != n)
      throw InputError("command line", 0, "--qdot",
                       fmt::format("expected {} joint rates, got {}", n, qdot.size()));
    dyn::BasePose pose = dyn::planarPose(0, 0, 0, tb.base.com_height);
    bool planar_pose = true;
    if (!a->base.empty()) {
      const Eigen::VectorXd b = parseList(a->base, "--base");
      if (b.size() == 3) {
        pose = dyn::planarPose(b[0], b[1], b[2], tb.base.com_height);
      } else if (b.size() == 7) {
        const Eigen::Quaterniond qb(b[3], b[4], b[5], b[6]);
        if (!(qb.norm() > 1e-9))
          throw InputError("command line", 0, "--base", "the base quaternion must not be zero");
        pose.R_IB = qb.normalized().toRotationMatrix();
        pose.p_I_B = b.head<3>();
        planar_pose = false;
      } else {
        throw InputError("command line", 0, "--base",
                         "expected x,y,yaw (3 values) or x,y,z,qw,qx,qy,qz (7 values)");
      }
    }
    dyn::Workspace ws(m);
    dyn::forwardKinematics(m, pose, q, ws);
    dyn::massMatrix(m, ws);
    // Base twist from zero momentum (Eq. 29), 6-DOF and planar; C at u = [t0; qdot].
    const dyn::Vec6 t0 = dyn::baseTwistFromMomentum(ws, qdot, dyn::Vec6::Zero());
    const Eigen::Vector3d planar_rate =
        dyn::planarBaseRateFromMomentum(ws, qdot, dyn::Vec6::Zero());
    const bool use_planar = bearing == BearingModel::Ideal;
    const dyn::Vec6 t0_used = use_planar ? dyn::Vec6(dyn::planarSelection() * planar_rate) : t0;
    dyn::twists(m, t0_used, qdot, ws);
    dyn::coriolisMatrix(m, ws);

    json names = json::array();
    for (const auto& L : m.links) names.push_back(L.name);
    json out;
    out["testbed"] = tb.name;
    out["bearing"] = toString(bearing);
    out["conventions"] = {
        {"frames", "all vectors and matrices in the inertial frame I (table centre, z up)"},
        {"u",
         "generalized velocity u = [t0; qdot]; t0 = [omega_0 (3); rdot_0 (3)], the base "
         "twist at the base CoM, angular first, both in I"},
        {"H", "H = [[H0 (6x6), H0m (6xn)], [H0m^T, Hm (nxn)]] for u; armature on diag(Hm) only"},
        {"C",
         "convective matrix at u = [base_twist_used; qdot]: bias = C u + gravity terms, "
         "dH/dt = C + C^T"},
        {"matrices", "lists of rows"},
        {"joints", "q without offsets (MuJoCo qpos), in link order"},
        {"planar", "ideal bearings: base rates [xdot, ydot, yawdot], t0 = S [xdot, ydot, yawdot]"},
        {"units", "SI: m, kg, s, rad"}};
    out["joints"] = names;
    out["q"] = list(q);
    out["qdot"] = list(qdot);
    out["base_pose"] = {
        {"p_I_B", list(pose.p_I_B)}, {"R_IB", rows(pose.R_IB)}, {"planar_input", planar_pose}};
    out["gravity_I"] = list(m.gravity_I);
    out["total_mass"] = m.total_mass;
    out["system_com_I"] = list(dyn::systemCom(m, ws));
    out["H0"] = rows(dyn::H0(ws));
    out["H0m"] = rows(dyn::H0m(ws));
    out["Hm"] = rows(dyn::Hm(ws));
    out["C"] = rows(ws.C);
    out["base_twist_from_momentum"] = {
        {"note", "zero total momentum: t0 = -H0^-1 H0m qdot (6-DOF base)"}, {"t0", list(t0)}};
    out["planar_base_rate_from_momentum"] = {
        {"note",
         "zero planar momentum (P_x, P_y, L_z): [xdot, ydot, yawdot] = "
         "-(S^T H0 S)^-1 S^T H0m qdot"},
        {"rate", list(planar_rate)}};
    out["base_twist_used"] = list(t0_used);
    const std::string text = out.dump(2) + "\n";
    if (a->output.empty())
      std::fwrite(text.data(), 1, text.size(), stdout);
    else
      writeFileAtomic(a->output, text);
    return kOk;
  };
}

const Registrar reg({"dynamics", "analytic floating-base model at one state (JSON)", 30,
                     setupDynamics});

}  // namespace
}  // namespace fssim::cli
