#include "fssim/devices/disturbances.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <cmath>

namespace fssim::devices {

namespace {
void unknownName(const YamlCtx& ctx, int line, const std::string& key, const std::string& name,
                 const std::vector<std::string>& known, const char* what) {
  const std::string guess = closestMatch(name, known);
  throw InputError(ctx.file, line, key,
                   fmt::format("no {} called '{}'{}", what, name,
                               guess.empty() ? "" : fmt::format(" (did you mean '{}'?)", guess)));
}

// The names a disturbance section may use: bodies (the base, then the links) and pads.
struct BodyNames {
  std::vector<std::string> pads, bodies;
  std::vector<std::pair<int, int>> pad_index;  // (body, pad)
};

// Bodies: the base, then the links; pads with their site names.
BodyNames buildBodies(const Testbed& tb, const DeviceConfig& cfg,
                      std::vector<DisturbanceModel::Body>& bodies) {
  BodyNames names;
  DisturbanceModel::Body base;
  base.name = "base";
  base.mass = tb.base.mass;
  base.com_B.setZero();  // B's origin is the base CoM
  for (std::size_t k = 0; k < tb.base.pads.size(); ++k) {
    base.pads.push_back({tb.base.pads[k].position, 0.0, Eigen::Vector2d::Zero()});
    names.pads.push_back(fmt::format("base_pad{}", k));
    names.pad_index.emplace_back(0, static_cast<int>(k));
  }
  bodies.push_back(base);
  names.bodies.push_back("base");
  for (std::size_t i = 0; i < tb.links.size(); ++i) {
    const Link& L = tb.links[i];
    DisturbanceModel::Body b;
    b.name = L.name;
    b.mass = L.mass;
    b.parent = L.parent + 1;  // link index -> body index; the base (-1) becomes 0
    b.axis_B = L.axis;
    b.tubing = cfg.tubing_damping;
    b.com_B = L.com;
    b.pads.push_back({L.pad.position, 0.0, Eigen::Vector2d::Zero()});
    names.pads.push_back(L.name + "_pad");
    names.pad_index.emplace_back(static_cast<int>(i) + 1, 0);
    bodies.push_back(b);
    names.bodies.push_back(L.name);
  }
  return names;
}

// Named imperfections: a body name applies to all of its pads, a pad name to that pad; then the
// per-link tubing damping.
void applyNamed(const Testbed& tb, const DeviceConfig& cfg, const YamlCtx& ctx,
                const BodyNames& names, std::vector<DisturbanceModel::Body>& bodies) {
  std::vector<std::string> all = names.bodies;
  all.insert(all.end(), names.pads.begin(), names.pads.end());
  for (const PadImperfection& imp : cfg.pads) {
    bool found = false;
    for (std::size_t b = 0; b < names.bodies.size() && !found; ++b) {
      if (names.bodies[b] != imp.target) continue;
      found = true;
      for (DisturbanceModel::Pad& p : bodies[b].pads) {
        p.drag += imp.drag;
        p.f_B += imp.misalignment / static_cast<double>(bodies[b].pads.size());
      }
    }
    for (std::size_t k = 0; k < names.pads.size() && !found; ++k) {
      if (names.pads[k] != imp.target) continue;
      found = true;
      DisturbanceModel::Pad& p =
          bodies[names.pad_index[k].first].pads[names.pad_index[k].second];
      p.drag += imp.drag;
      p.f_B += imp.misalignment;
    }
    if (!found)
      unknownName(ctx, imp.line, ctx.path + ".bearings.pads." + imp.target, imp.target, all,
                  "body or pad");
  }
  for (const auto& [name, c] : cfg.tubing_per_link) {
    const int i = tb.linkIndex(name);
    if (i < 0) {
      std::vector<std::string> links(names.bodies.begin() + 1, names.bodies.end());
      unknownName(ctx, 0, ctx.path + ".bearings.tubing_damping." + name, name, links, "link");
    }
    bodies[i + 1].tubing = c;
  }
}
// The static loads of a body resting on its pads (DisturbanceModel::Pad::load): the shares
// closest to equal that balance the weight's force and moment, w = w0 + A^T (A A^T)^+ (b - A w0)
// with A = [1; x_k; y_k], b = m [1; x_com; y_com], w0 = m / n.
void padLoads(DisturbanceModel::Body& body) {
  const int n = static_cast<int>(body.pads.size());
  if (n == 0) return;
  Eigen::VectorXd w = Eigen::VectorXd::Constant(n, body.mass / n);
  if (n > 1) {
    Eigen::MatrixXd A(3, n);
    for (int k = 0; k < n; ++k) A.col(k) << 1.0, body.pads[k].p_B.x(), body.pads[k].p_B.y();
    const Eigen::Vector3d b = body.mass * Eigen::Vector3d(1.0, body.com_B.x(), body.com_B.y());
    const Eigen::MatrixXd AAt = A * A.transpose();
    const Eigen::VectorXd rhs = b - A * w;
    w += A.transpose() * AAt.completeOrthogonalDecomposition().solve(rhs);
  }
  for (int k = 0; k < n; ++k) body.pads[k].load = w[k];
}

}  // namespace

DisturbanceModel::DisturbanceModel(const Testbed& tb, const DeviceConfig& cfg,
                                   const YamlCtx& ctx) {
  const BodyNames names = buildBodies(tb, cfg, bodies_);
  // Drag from a time constant: c_body = m / tau, shared evenly by the body's pads, so that a
  // uniformly translating system slows as exp(-t / tau).
  if (cfg.drag_time_constant > 0.0) {
    for (Body& b : bodies_) {
      if (b.pads.empty()) continue;
      const double c = b.mass / cfg.drag_time_constant / static_cast<double>(b.pads.size());
      for (Pad& p : b.pads) p.drag += c;
    }
  }
  applyNamed(tb, cfg, ctx, names, bodies_);
  for (Body& b : bodies_) padLoads(b);
  g_ = tb.gravity;
  table_ = cfg.table;
  tube_ = cfg.tube;
  field_on_ = table_.any();

  // Tilt: the horizontal component of gravity on a table tilted by `angle` toward `direction`.
  const double a = tb.gravity * std::sin(cfg.tilt.angle);
  a_tilt_ = Eigen::Vector3d(a * std::cos(cfg.tilt.direction), a * std::sin(cfg.tilt.direction), 0);

  for (const Body& b : bodies_) {
    if (b.tubing > 0.0) state_dependent_ = true;
    for (const Pad& p : b.pads)
      if (p.drag > 0.0 || p.f_B.squaredNorm() > 0.0) state_dependent_ = true;
  }
  if (table_.degree() >= 2 || tube_.on()) state_dependent_ = true;
  active_ = state_dependent_ || a_tilt_.squaredNorm() > 0.0 || field_on_;
}

void DisturbanceModel::wrenches(std::span<const BodyKinematics> state,
                                std::span<Wrench> out) const {
  const int nb = numBodies();
  for (int b = 0; b < nb; ++b) {
    const Body& body = bodies_[b];
    const BodyKinematics& k = state[b];
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    // Tilt: at the CoM, no moment.
    Eigen::Vector3d f = body.mass * a_tilt_;
    // Pads: drag on the pad point's horizontal velocity, misalignment fixed in the body frame.
    for (const Pad& p : body.pads) {
      const Eigen::Vector3d p_I = k.p_I + k.R_IB * p.p_B;
      const Eigen::Vector3d r = p_I - k.p_I_com;
      const Eigen::Vector3d v = k.v_I_com + k.omega_I.cross(r);
      Eigen::Vector3d fp(-p.drag * v.x(), -p.drag * v.y(), 0.0);
      if (p.f_B.squaredNorm() > 0.0) {
        Eigen::Vector3d fm = k.R_IB * Eigen::Vector3d(p.f_B.x(), p.f_B.y(), 0.0);
        fm.z() = 0.0;  // the film pushes along the table
        fp += fm;
      }
      f += fp;
      n += r.cross(fp);
      if (field_on_) {  // the pad rides on the surface: its load's weight along -grad z
        const Eigen::Vector2d gz = table_.gradient(p_I.x(), p_I.y());
        const Eigen::Vector3d ff(-p.load * g_ * gz.x(), -p.load * g_ * gz.y(), 0.0);
        // At the pad's horizontal position, at the CoM's height: the pitch and roll moment of a
        // force at the film is the pads' load shift, as for the tilt (which acts at the CoM).
        f += ff;
        n += Eigen::Vector3d(r.x(), r.y(), 0.0).cross(ff);
      }
    }
    out[b].head<3>() = n;
    out[b].tail<3>() = f;
  }
  if (tube_.on()) addTube(state[0], out[0]);
  // Tubing: viscous torque along each joint axis, action on the link, reaction on the parent.
  for (int b = 1; b < nb; ++b) {
    const Body& body = bodies_[b];
    if (body.tubing <= 0.0) continue;
    const Eigen::Vector3d a = state[b].R_IB * body.axis_B;
    const double w_rel = a.dot(state[b].omega_I - state[body.parent].omega_I);
    const Eigen::Vector3d tau = -body.tubing * w_rel * a;
    out[b].head<3>() += tau;
    out[body.parent].head<3>() -= tau;
  }
}

// The air tube on the base: spring to its anchor and damper, at the attach point.
void DisturbanceModel::addTube(const BodyKinematics& k, Wrench& w) const {
  const Eigen::Vector3d r = k.R_IB * Eigen::Vector3d(tube_.attach.x(), tube_.attach.y(), 0.0);
  const Eigen::Vector3d p = k.p_I_com + r;
  const Eigen::Vector3d v = k.v_I_com + k.omega_I.cross(r);
  const Eigen::Vector3d f(-tube_.stiffness * (p.x() - tube_.anchor.x()) - tube_.damping * v.x(),
                          -tube_.stiffness * (p.y() - tube_.anchor.y()) - tube_.damping * v.y(),
                          0.0);
  w.head<3>() += r.cross(f);
  w.tail<3>() += f;
}

}  // namespace fssim::devices
