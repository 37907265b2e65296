#include "fssim/model/base_actuators.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "fssim/model/names.hpp"

namespace fssim {

namespace {

// A nozzle on the footprint's surface counts as outside: slack of the inside tests [m].
constexpr double kSurfaceTol = 1e-6;
constexpr double kRpm = 2.0 * M_PI / 60.0;
// Slack of the rotor-inertia checks [kg m^2] (as the loader's inertia checks).
constexpr double kInertiaTol = 1e-12;

const std::vector<std::string> kThrusterKeys = {
    "count",       "units",       "force",      "isp",     "open_delay", "close_delay",
    "min_on_time", "valve_logic", "pwm_period", "schmitt", "propellant"};
const std::vector<std::string> kUnitKeys = {"name", "position", "direction"};
const std::vector<std::string> kWheelKeys = {
    "inertia", "mass", "transverse_inertia", "torque_limit", "speed_limit_rpm", "time_constant"};

// True when `p` lies inside the box of half extents `h` (less the surface slack).
bool inside(const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  return (p.cwiseAbs() - (h - Eigen::Vector3d::Constant(kSurfaceTol))).maxCoeff() < 0.0;
}

// True when the ray p + s e, s > 0, passes through the inside of the box (slab method).
bool rayEnters(const Eigen::Vector3d& p, const Eigen::Vector3d& e, const Eigen::Vector3d& h) {
  double s_lo = 0.0, s_hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double hi = h[i] - kSurfaceTol;
    if (std::abs(e[i]) < 1e-15) {
      if (std::abs(p[i]) >= hi) return false;
      continue;
    }
    double a = (-hi - p[i]) / e[i], b = (hi - p[i]) / e[i];
    if (a > b) std::swap(a, b);
    s_lo = std::max(s_lo, a);
    s_hi = std::min(s_hi, b);
  }
  return s_hi > s_lo;
}

// A limit of the wheel: finite and positive, or an error saying why the wheel needs it.
double readLimit(const YAML::Node& n, const YamlCtx& c, const char* what) {
  if (n.IsNull() || !n.IsScalar())
    c.fail(n, fmt::format("a reaction wheel needs a finite, positive {}; without it the wheel "
                          "would absorb any momentum",
                          what));
  const std::string s = n.Scalar();
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    c.fail(n, fmt::format("expected a number, got '{}'", s));
  }
  if (!std::isfinite(v) || !(v > 0.0))
    c.fail(n, fmt::format("a reaction wheel needs a finite, positive {} (is {}); without it the "
                          "wheel would absorb any momentum",
                          what, s));
  return v;
}

void readThrusterUnits(const YAML::Node& n, const YamlCtx& c, const Eigen::Vector3d& half,
                       ThrusterSet& ts) {
  if (!n.IsSequence() || n.size() == 0)
    c.fail(n, "expected a non-empty list of {name, position, direction}");
  std::set<std::string> names;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YamlCtx uc = c[i];
    checkMap(n[i], uc, kUnitKeys, {"position", "direction"});
    Thruster t;
    t.name = n[i]["name"] ? readString(n[i]["name"], uc / "name") : fmt::format("T{}", i);
    if (const std::string why = nameProblem(t.name); n[i]["name"] && !why.empty())
      (uc / "name").fail(n[i]["name"], why);  // becomes MJCF names and CSV columns
    if (t.name.empty() || !names.insert(t.name).second)
      (uc / "name")
          .fail(n[i]["name"] ? n[i]["name"] : n[i],
                fmt::format("thruster names must be unique and non-empty ('{}')", t.name));
    t.position = readVector3(n[i]["position"], uc / "position");
    const Eigen::Vector3d d = readVector3(n[i]["direction"], uc / "direction");
    if (!(d.norm() > 1e-9))
      (uc / "direction").fail(n[i]["direction"], "direction must not be zero");
    t.direction = d.normalized();
    if (inside(t.position, half))
      (uc / "position")
          .fail(n[i]["position"],
                fmt::format("thruster '{}' sits inside the base's footprint box (half extents "
                            "{}, {}, {} m): a nozzle is on or outside the base",
                            t.name, half.x(), half.y(), half.z()));
    if (rayEnters(t.position, -t.direction, half))
      (uc / "direction")
          .fail(n[i]["direction"],
                fmt::format("thruster '{}' points into the base: its exhaust (along -direction) "
                            "would hit the footprint box; direction is the force on the base",
                            t.name));
    ts.units.push_back(t);
  }
}

ThrusterSet readThrusters(const YAML::Node& n, const YamlCtx& c, const Eigen::Vector3d& footprint) {
  ThrusterSet ts;
  if (n.IsNull()) {  // `thrusters:` with nothing: the default set
    ts.units = standardThrusterLayout(footprint, 8);
    return ts;
  }
  checkMap(n, c, kThrusterKeys);
  const Eigen::Vector3d half = footprint / 2;
  if (n["units"] && n["count"]) {
    readThrusterUnits(n["units"], c / "units", half, ts);
    if (readInt(n["count"], c / "count") != ts.count())
      (c / "count")
          .fail(n["count"],
                fmt::format("count {} but {} units are listed", n["count"].Scalar(), ts.count()));
  } else if (n["units"]) {
    readThrusterUnits(n["units"], c / "units", half, ts);
  } else {
    const int count = n["count"] ? readInt(n["count"], c / "count") : 8;
    if (count != 8)
      (c / "count")
          .fail(n["count"],
                "the standard layout has 8 thrusters; list other layouts "
                "under 'units'");
    ts.units = standardThrusterLayout(footprint, count);
  }
  if (n["force"]) ts.force = readPositive(n["force"], c / "force");
  if (n["isp"]) ts.isp = readPositive(n["isp"], c / "isp");
  if (n["open_delay"]) ts.open_delay = readNonNegative(n["open_delay"], c / "open_delay");
  if (n["close_delay"]) ts.close_delay = readNonNegative(n["close_delay"], c / "close_delay");
  if (n["min_on_time"]) ts.min_on_time = readNonNegative(n["min_on_time"], c / "min_on_time");
  if (n["valve_logic"])
    ts.logic = readChoice(n["valve_logic"], c / "valve_logic", {"pwm", "schmitt"}) == "pwm"
                   ? ValveLogic::PulseWidth
                   : ValveLogic::Schmitt;
  if (n["pwm_period"]) ts.pwm_period = readPositive(n["pwm_period"], c / "pwm_period");
  if (ts.min_on_time > ts.pwm_period)
    (c / "min_on_time")
        .fail(n["min_on_time"] ? n["min_on_time"] : n,
              fmt::format("minimum on-time {} s exceeds the pwm period {} s", ts.min_on_time,
                          ts.pwm_period));
  // A valve that opens only after its period has ended would take each period's pulse in the
  // next one (and pile up switches the valve cannot hold).
  if (ts.open_delay > ts.pwm_period)
    (c / "open_delay")
        .fail(n["open_delay"] ? n["open_delay"] : n,
              fmt::format("open delay {} s exceeds the pwm period {} s: the valve would open "
                          "after the period it was commanded for",
                          ts.open_delay, ts.pwm_period));
  if (const YAML::Node s = n["schmitt"]) {
    const YamlCtx sc = c / "schmitt";
    checkMap(s, sc, {"on", "off"});
    if (s["on"]) ts.schmitt_on = readPositive(s["on"], sc / "on");
    if (s["off"]) ts.schmitt_off = readNonNegative(s["off"], sc / "off");
    if (!(ts.schmitt_off < ts.schmitt_on) || ts.schmitt_on > 1.0)
      sc.fail(s, fmt::format("need 0 <= off < on <= 1 (fractions of the force), got on {} off {}",
                             ts.schmitt_on, ts.schmitt_off));
  }
  if (n["propellant"]) ts.propellant = readPositive(n["propellant"], c / "propellant");
  return ts;
}

ReactionWheel readWheel(const YAML::Node& n, const YamlCtx& c, double base_mass,
                        const Eigen::Matrix3d& base_inertia) {
  ReactionWheel w;
  w.fitted = true;
  if (n.IsNull()) return w;  // `reaction_wheel:` with nothing: the default wheel
  checkMap(n, c, kWheelKeys);
  if (n["inertia"]) w.inertia = readPositive(n["inertia"], c / "inertia");
  if (n["mass"]) w.mass = readPositive(n["mass"], c / "mass");
  if (n["transverse_inertia"])
    w.transverse_inertia = readPositive(n["transverse_inertia"], c / "transverse_inertia");
  if (n["torque_limit"])
    w.torque_limit = readLimit(n["torque_limit"], c / "torque_limit", "torque limit");
  if (n["speed_limit_rpm"])
    w.speed_limit =
        readLimit(n["speed_limit_rpm"], c / "speed_limit_rpm", "speed limit (speed_limit_rpm)") *
        kRpm;
  if (n["time_constant"])
    w.time_constant = readNonNegative(n["time_constant"], c / "time_constant");
  // A rotor is physical (2 I_t >= J) and lighter than the base it sits in.
  if (2.0 * w.transverse_inertia < w.inertia - kInertiaTol)
    c.fail(n, fmt::format("rotor inertias violate the triangle inequality: 2 x {} < {}",
                          w.transverse_inertia, w.inertia));
  const BaseBodyInertia rest = baseBodyInertia(base_mass, base_inertia, w);
  const Eigen::Vector3d m =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(rest.inertia).eigenvalues();
  if (!(rest.mass > 0.0) || !(m.minCoeff() > 0.0) || m[0] + m[1] < m[2] - kInertiaTol)
    c.fail(n,
           fmt::format("the rotor (mass {} kg, inertia {}, {}, {} kg m^2) does not fit in the "
                       "base (mass {} kg): the base's mass and inertia include the rotor's, "
                       "and what remains must be a physical body",
                       w.mass, w.transverse_inertia, w.transverse_inertia, w.inertia, base_mass));
  return w;
}

}  // namespace

const char* toString(ValveLogic v) { return v == ValveLogic::PulseWidth ? "pwm" : "schmitt"; }

const std::vector<std::string>& baseActuatorKeys() {
  static const std::vector<std::string> k = {"thrusters", "reaction_wheel"};
  return k;
}

std::vector<Thruster> standardThrusterLayout(const Eigen::Vector3d& footprint, int count) {
  std::vector<Thruster> out;
  if (count != 8) return out;
  const Eigen::Vector3d h = footprint / 2;
  // Corners counter-clockwise from (+x, +y); at each the x-thruster exhausts along +-x (force
  // toward the base's inside in x), then the y-thruster along +-y.
  const int sx[4] = {1, -1, -1, 1}, sy[4] = {1, 1, -1, -1};
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d p(sx[c] * h.x(), sy[c] * h.y(), 0.0);
    out.push_back({fmt::format("T{}", 2 * c), p, Eigen::Vector3d(-sx[c], 0, 0)});
    out.push_back({fmt::format("T{}", 2 * c + 1), p, Eigen::Vector3d(0, -sy[c], 0)});
  }
  return out;
}

BaseBodyInertia baseBodyInertia(double mass, const Eigen::Matrix3d& inertia,
                                const ReactionWheel& wheel) {
  BaseBodyInertia b{mass, inertia};
  if (!wheel.fitted) return b;
  b.mass -= wheel.mass;
  b.inertia(0, 0) -= wheel.transverse_inertia;
  b.inertia(1, 1) -= wheel.transverse_inertia;
  b.inertia(2, 2) -= wheel.inertia;
  return b;
}

BaseActuators readBaseActuators(const YAML::Node& bn, const YamlCtx& bc,
                                const Eigen::Vector3d& footprint, double mass,
                                const Eigen::Matrix3d& inertia) {
  BaseActuators a;
  if (const YAML::Node t = bn["thrusters"])
    a.thrusters = readThrusters(t, bc / "thrusters", footprint);
  if (const YAML::Node w = bn["reaction_wheel"])
    a.wheel = readWheel(w, bc / "reaction_wheel", mass, inertia);
  // The gas is part of the base's mass and leaves it as it is spent (run_model.hpp): the base's
  // body (without the rotor) must keep a positive mass with the tank empty.
  const double rotor = a.wheel.fitted ? a.wheel.mass : 0.0;
  if (a.thrusters.fitted() && !(a.thrusters.propellant < mass - rotor))
    (bc / "thrusters" / "propellant")
        .fail(bn["thrusters"]["propellant"] ? bn["thrusters"]["propellant"] : bn["thrusters"],
              fmt::format("{:.4g} kg of gas would leave the base ({:.4g} kg{}) with {:.4g} kg "
                          "once spent: the propellant is part of the base's mass (kg, not g)",
                          a.thrusters.propellant, mass,
                          rotor > 0 ? fmt::format(", {:.4g} kg of it the wheel's rotor", rotor) : "",
                          mass - rotor - a.thrusters.propellant));
  return a;
}

}  // namespace fssim
