#include "fssim/render/state_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "fssim/model/yaml_util.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/csv.hpp"

namespace fssim {

namespace {

// A non-unit quaternion in the file is an error beyond this deviation of its norm from 1.
constexpr double kQuatNormTol = 1e-3;

const char* kBaseColumns[7] = {"base_x",  "base_y",  "base_z", "base_qw",
                               "base_qx", "base_qy", "base_qz"};

// Columns by prefix: q_<link>, thrust_<thruster>; wheel_speed. Names go into `s`.
struct OptionalColumns {
  std::vector<int> q, thrust;
  int wheel = -1;
  std::vector<std::array<int, 3>> vehicle;  ///< x, y, yaw columns per vehicle
};

// Vehicles: a `<name>_yaw` column (not the base's) with `<name>_x` and `<name>_y` beside it.
void findVehicleColumns(const std::vector<std::string>& header, StateTable& s,
                        OptionalColumns& out) {
  const std::string yaw = "_yaw";
  const auto col = [&](const std::string& c) {
    return static_cast<int>(std::find(header.begin(), header.end(), c) - header.begin());
  };
  const int n = static_cast<int>(header.size());
  for (const std::string& h : header) {
    if (h.size() <= yaw.size() || h.compare(h.size() - yaw.size(), yaw.size(), yaw) != 0)
      continue;
    const std::string name = h.substr(0, h.size() - yaw.size());
    if (name == "base") continue;
    const int cx = col(name + "_x"), cy = col(name + "_y");
    if (cx == n || cy == n) continue;
    s.vehicles.push_back(name);
    out.vehicle.push_back({cx, cy, col(h)});
  }
}

OptionalColumns findOptionalColumns(const std::vector<std::string>& header, StateTable& s) {
  OptionalColumns out;
  const std::string thrust_prefix = "thrust_";
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c].size() > 2 && header[c].compare(0, 2, "q_") == 0) {
      s.links.push_back(header[c].substr(2));
      out.q.push_back(static_cast<int>(c));
    } else if (header[c].size() > thrust_prefix.size() &&
               header[c].compare(0, thrust_prefix.size(), thrust_prefix) == 0) {
      s.thrusters.push_back(header[c].substr(thrust_prefix.size()));
      out.thrust.push_back(static_cast<int>(c));
    } else if (header[c] == "wheel_speed") {
      out.wheel = static_cast<int>(c);
    }
  }
  findVehicleColumns(header, s, out);
  return out;
}

}  // namespace

StateTable parseStateCsv(const std::string& text, const std::string& file) {
  const CsvTable csv = parseCsv(text, file);
  StateTable s;
  s.source = file;
  const std::string missing =
      "missing column (a states CSV needs t, base_x, base_y, base_z, base_qw, base_qx, base_qy, "
      "base_qz and q_<link> for each link)";
  const int col_t = csv.require("t", missing);
  std::array<int, 7> col_base{};
  for (int k = 0; k < 7; ++k) col_base[k] = csv.require(kBaseColumns[k], missing);
  const OptionalColumns opt = findOptionalColumns(csv.header, s);
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const int lineno = csv.lines[r];
    const double t = csv.number(r, col_t);
    if (!s.t.empty() && t < s.t.back())
      throw InputError(file, lineno, "t",
                       fmt::format("time goes backwards ({} after {})", t, s.t.back()));
    std::array<double, 7> b{};
    for (int k = 0; k < 7; ++k) b[k] = csv.number(r, col_base[k]);
    const double qn = std::sqrt(b[3] * b[3] + b[4] * b[4] + b[5] * b[5] + b[6] * b[6]);
    if (std::abs(qn - 1.0) > kQuatNormTol)
      throw InputError(file, lineno, "base_qw",
                       fmt::format("base quaternion has norm {} (must be a unit quaternion)", qn));
    for (int k = 3; k < 7; ++k) b[k] /= qn;
    s.t.push_back(t);
    s.base.push_back(b);
    for (int c : opt.q) s.q.push_back(csv.number(r, c));
    for (int c : opt.thrust) s.thrust.push_back(csv.number(r, c));
    if (opt.wheel >= 0) s.wheel_speed.push_back(csv.number(r, opt.wheel));
    for (const auto& cv : opt.vehicle)
      for (int c : cv) s.vehicle_pose.push_back(csv.number(r, c));
  }
  if (s.t.empty())
    throw InputError(file, csv.header_line, "", "no samples after the header row");
  return s;
}

StateTable loadStateCsv(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path.string(), 0, "", "cannot open file", ErrorKind::Io);
  std::ostringstream ss;
  ss << f.rdbuf();
  return parseStateCsv(ss.str(), path.string());
}

namespace {

// Row index i and weight w so that time t lies between rows i and i+1: value = (1-w) a + w b.
void bracket(const StateTable& s, double t, int* i, double* w) {
  const int n = s.rows();
  if (n == 1 || t <= s.t.front()) {
    *i = 0;
    *w = 0.0;
    return;
  }
  if (t >= s.t.back()) {
    *i = n - 1;
    *w = 0.0;
    return;
  }
  // First row with time > t, minus one: t[i] <= t < t[i+1].
  const auto it = std::upper_bound(s.t.begin(), s.t.end(), t);
  *i = static_cast<int>(it - s.t.begin()) - 1;
  const double dt = s.t[*i + 1] - s.t[*i];
  *w = dt > 0 ? (t - s.t[*i]) / dt : 0.0;
}

// Interpolated base pose: lerp of the position, nlerp of the quaternion (sign-aligned).
std::array<double, 7> basePoseRow(const StateTable& s, int i, double w) {
  std::array<double, 7> b = s.base[i];
  if (w == 0.0) return b;
  const auto& c = s.base[i + 1];
  for (int k = 0; k < 3; ++k) b[k] += w * (c[k] - b[k]);
  const double dot = b[3] * c[3] + b[4] * c[4] + b[5] * c[5] + b[6] * c[6];
  const double sgn = dot < 0 ? -1.0 : 1.0;
  double n2 = 0.0;
  for (int k = 3; k < 7; ++k) {
    b[k] = (1 - w) * b[k] + w * sgn * c[k];
    n2 += b[k] * b[k];
  }
  const double n = std::sqrt(n2);
  for (int k = 3; k < 7; ++k) b[k] /= n;
  return b;
}

}  // namespace

BasePose interpolateBasePose(const StateTable& s, double t) {
  int i = 0;
  double w = 0.0;
  bracket(s, t, &i, &w);
  const auto b = basePoseRow(s, i, w);
  BasePose p;
  p.p_I_B = Eigen::Vector3d(b[0], b[1], b[2]);
  p.q_IB = Eigen::Quaterniond(b[3], b[4], b[5], b[6]);
  return p;
}

StatePoser::StatePoser(const CompiledModel& cm, const StateTable& s) : m_(cm.mj()), s_(s) {
  const ModelIndex& ix = cm.index();
  const Testbed& tb = cm.testbed();
  if (ix.free_base) {
    free_base_ = true;
    adr_free_ = ix.base_qpos;
  } else {
    adr_x_ = m_->jnt_qposadr[ix.base_planar_joint[0]];
    adr_y_ = m_->jnt_qposadr[ix.base_planar_joint[1]];
    adr_yaw_ = m_->jnt_qposadr[ix.base_planar_joint[2]];
    for (int k = 0; k < 3; ++k) p0_[k] = ix.base_pos0[k];
  }
  // Link columns <-> testbed links, both ways.
  for (const std::string& link : s_.links) {
    const int i = tb.linkIndex(link);
    if (i < 0) throw InputError(s_.source, 1, "q_" + link, "names no link joint of the model");
    link_adr_.push_back(ix.link_qpos[static_cast<std::size_t>(i)]);
  }
  for (const Link& L : tb.links) {
    if (std::find(s_.links.begin(), s_.links.end(), L.name) == s_.links.end())
      throw InputError(s_.source, 1, "q_" + L.name,
                       "missing column: the model's joint '" + L.name + "' has no recorded state");
  }
  // Recorded vehicles the model has (a table's other `_yaw` columns are not vehicles).
  for (std::size_t k = 0; k < s_.vehicles.size(); ++k) {
    for (std::size_t v = 0; v < ix.vehicle_body.size(); ++v) {
      if (tb.vehicles[v].name != s_.vehicles[k]) continue;
      const Eigen::Vector3d& p0 = tb.vehicles[v].pose0;
      vehicles_.push_back({k, ix.vehicle_qpos[v], ix.free_base, {p0.x(), p0.y(), p0.z()}});
    }
  }
}

void StatePoser::setVehicles(int i, double w, mjData* d) const {
  for (const VehicleAdr& v : vehicles_) {
    std::array<double, 3> p = s_.vehicleAt(i, v.column);
    if (w != 0.0) {
      const std::array<double, 3> c = s_.vehicleAt(i + 1, v.column);
      for (int k = 0; k < 3; ++k) p[k] += w * (c[k] - p[k]);
    }
    mjtNum* q = d->qpos + v.qpos;
    if (v.free) {  // x, y; the t = 0 height; yaw about z
      q[0] = p[0];
      q[1] = p[1];
      q[2] = m_->qpos0[v.qpos + 2];
      q[3] = std::cos(0.5 * p[2]);
      q[4] = q[5] = 0.0;
      q[6] = std::sin(0.5 * p[2]);
    } else {  // slides along I x, I y and the hinge from the t = 0 pose
      q[0] = p[0] - v.pose0[0];
      q[1] = p[1] - v.pose0[1];
      q[2] = p[2] - v.pose0[2];
    }
  }
}

void StatePoser::setBase(const std::array<double, 7>& b, mjData* d) const {
  if (free_base_) {
    for (int k = 0; k < 7; ++k) d->qpos[adr_free_ + k] = b[k];
    return;
  }
  // Ideal bearings: slides measure the displacement from the body's rest position; the hinge
  // about z takes yaw = 2 atan2(qz, qw) (base_qx = base_qy = 0 in a planar run).
  d->qpos[adr_x_] = b[0] - p0_[0];
  d->qpos[adr_y_] = b[1] - p0_[1];
  d->qpos[adr_yaw_] = 2.0 * std::atan2(b[6], b[3]);
}

void StatePoser::setRow(int row, mjData* d) const {
  setBase(s_.base.at(row), d);
  for (std::size_t j = 0; j < link_adr_.size(); ++j) d->qpos[link_adr_[j]] = s_.qAt(row, j);
  setVehicles(row, 0.0, d);
}

void StatePoser::setTime(double t, mjData* d) const {
  int i = 0;
  double w = 0.0;
  bracket(s_, t, &i, &w);
  setBase(basePoseRow(s_, i, w), d);
  for (std::size_t j = 0; j < link_adr_.size(); ++j) {
    const double a = s_.qAt(i, j);
    d->qpos[link_adr_[j]] = w == 0.0 ? a : a + w * (s_.qAt(i + 1, j) - a);
  }
  setVehicles(i, w, d);
}

void StatePoser::poseAt(double t, mjData* d) const {
  setTime(t, d);
  mj_forward(m_, d);
}

int StatePoser::rowAtOrBefore(double t) const {
  const auto it = std::upper_bound(s_.t.begin(), s_.t.end(), t);
  return std::max(0, static_cast<int>(it - s_.t.begin()) - 1);
}

}  // namespace fssim
