// fssim.Testbed (a loaded testbed file: its links, its MJCF and URDF, edited copies) and
// fssim.AnalyticState (the analytic model at one state, fssim/dynamics/state_report.hpp).

#include <fmt/format.h>
#include <pybind11/eigen.h>

#include "fssim/dynamics/state_report.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/urdf.hpp"
#include "fssim/util/atomic_file.hpp"
#include "py_common.hpp"
#include "py_types.hpp"

namespace fssim::py {

namespace {

using dyn::StateReport;

ModelOptions mjcfOptions(const Testbed& tb, const std::optional<std::string>& bearing,
                        const std::string& integrator, double timestep, int offwidth,
                        int offheight) {
  ModelOptions o;
  o.bearing = bearing ? parseBearingModel(*bearing) : tb.bearing;
  o.integrator = parseIntegrator(integrator);
  o.timestep = timestep;
  o.offwidth = offwidth;
  o.offheight = offheight;
  return o;
}

// MJCF text, compiled before it is returned (as `fssim model` does before writing).
std::string checkedMjcf(const Testbed& tb, const ModelOptions& o) {
  std::string xml = generateMjcf(tb, o);
  compileMjcf(xml);
  return xml;
}

std::string checkedUrdf(const Testbed& tb, const std::string& base) {
  UrdfOptions o;
  o.base = parseUrdfBase(base);
  std::string urdf = generateUrdf(tb, o);
  compileUrdf(urdf);
  return urdf;
}

// A copy of `tb` with link `i`'s mass properties replaced (None keeps a value).
Testbed withLink(const Testbed& tb, const pyb::object& link, std::optional<double> mass,
                 const pyb::object& com, const pyb::object& inertia) {
  Testbed out = tb;
  Link& L = out.links[static_cast<std::size_t>(linkArg(tb, link, "link"))];
  if (mass) L.mass = *mass;
  if (!com.is_none()) {
    const Eigen::VectorXd c = vectorArg(com, "com");
    if (c.size() != 3) throw pyb::value_error("com: expected 3 values [m]");
    L.com = c;
  }
  if (!inertia.is_none()) L.inertia = castArg<Eigen::Matrix3d>(inertia, "inertia", "a 3x3 matrix");
  validateTestbed(out);
  return out;
}

const char* kStateDoc =
    "The analytic model at one state (Testbed.dynamics), as `fssim dynamics` reports it.\n\n"
    "Conventions (docs/NOTATION.md): everything in the inertial frame I; generalized velocity\n"
    "u = [t0; qdot] with t0 = [omega_0; rdot_0] the base twist at the base CoM, angular first;\n"
    "H = [[H0, H0m], [H0m^T, Hm]]; C the convective matrix at u = [base_twist_used; qdot].\n"
    "Arrays are read-only views of the immutable result.";

void bindState(pyb::module_& m) {
  using R = StateReport;
  pyb::class_<R> c(m, "AnalyticState", kStateDoc);
  c.def_readonly("testbed", &R::testbed, "testbed name")
      .def_property_readonly("bearing", [](const R& r) { return toString(r.bearing); })
      .def_readonly("joints", &R::joints, "link names, link order")
      .def_readonly("planar_input", &R::planar_input, "base given as x, y, yaw")
      .def_readonly("total_mass", &R::total_mass, "[kg]");
  viewProperty(
      c, "q", [](const R& r) -> auto& { return r.q; }, "joint positions (n,)");
  viewProperty(
      c, "qdot", [](const R& r) -> auto& { return r.qdot; }, "joint rates (n,)");
  viewProperty(
      c, "p_I_B", [](const R& r) -> auto& { return r.pose.p_I_B; },
      "base CoM position in I [m] (3,)");
  viewProperty(
      c, "R_IB", [](const R& r) -> auto& { return r.pose.R_IB; },
      "base attitude, x_I = R_IB x_B (3, 3)");
  viewProperty(
      c, "gravity_I", [](const R& r) -> auto& { return r.gravity_I; }, "gravity in I [m/s^2] (3,)");
  viewProperty(
      c, "com", [](const R& r) -> auto& { return r.com_I; }, "system CoM in I [m] (3,)");
  viewProperty(
      c, "H0", [](const R& r) -> auto& { return r.H0; }, "base inertia (6, 6) for t0");
  viewProperty(
      c, "H0m", [](const R& r) -> auto& { return r.H0m; }, "base-joint coupling (6, n)");
  viewProperty(
      c, "Hm", [](const R& r) -> auto& { return r.Hm; },
      "joint-space inertia (n, n), armature on the diagonal");
  viewProperty(
      c, "C", [](const R& r) -> auto& { return r.C; },
      "convective matrix (6+n, 6+n) at u = [base_twist_used; qdot]");
  viewProperty(
      c, "base_twist_from_momentum", [](const R& r) -> auto& { return r.t0; },
      "t0 = -H0^-1 H0m qdot: zero total momentum, 6-DOF base (6,)");
  viewProperty(
      c, "planar_base_rate_from_momentum", [](const R& r) -> auto& { return r.planar_rate; },
      "[xdot, ydot, yawdot] from zero planar momentum (P_x, P_y, L_z) (3,)");
  viewProperty(
      c, "base_twist_used", [](const R& r) -> auto& { return r.t0_used; },
      "the base twist C and the momentum are evaluated at (6,)");
  viewProperty(
      c, "momentum", [](const R& r) -> auto& { return r.momentum_com; },
      "[L about the system CoM; P] at u = [base_twist_used; qdot], in I (6,)");
  c.def_property_readonly(
       "H",
       [](const R& r) {
         const Eigen::Index n = r.Hm.rows();
         Eigen::MatrixXd H(6 + n, 6 + n);
         H << r.H0, r.H0m, r.H0m.transpose(), r.Hm;
         return copyMatrix(H);
       },
       "the whole generalized inertia [[H0, H0m], [H0m^T, Hm]] (6+n, 6+n), a new array")
      .def(
          "to_json", [](const R& r) { return dyn::stateReportJson(r).dump(2) + "\n"; },
          "The JSON text `fssim dynamics` prints for this state.")
      .def("__repr__", [](const R& r) {
        return fmt::format("<fssim.AnalyticState {} ({} bearings), {} joints>", r.testbed,
                           toString(r.bearing), r.joints.size());
      });
}

void bindLink(pyb::module_& m) {
  pyb::class_<Link>(m, "Link", "One link of a testbed (read-only; SI units, radians).")
      .def_readonly("name", &Link::name)
      .def_readonly("type", &Link::type, "catalogue entry")
      .def_readonly("arm", &Link::arm)
      .def_readonly("parent", &Link::parent, "parent link index, -1 for the base")
      .def_readonly("children", &Link::children)
      .def_property_readonly(
          "joint",
          [](const Link& L) { return L.joint == JointType::Revolute ? "revolute" : "prismatic"; })
      .def_property_readonly("axis", [](const Link& L) { return copyVector(L.axis); })
      .def_readonly("offset", &Link::offset, "joint offset: motion = q + offset")
      .def_readonly("lower", &Link::lower, "mechanical travel, in q")
      .def_readonly("upper", &Link::upper)
      .def_readonly("mass", &Link::mass, "[kg]")
      .def_property_readonly(
          "com", [](const Link& L) { return copyVector(L.com); }, "in L [m]")
      .def_property_readonly(
          "inertia", [](const Link& L) { return copyMatrix(L.inertia); },
          "about the CoM, in L [kg m^2]")
      .def_readonly("length", &Link::length, "joint-to-joint length a [m]")
      .def_readonly("armature", &Link::armature, "N^2 J_rotor [kg m^2]")
      .def_readonly("torque_limit", &Link::torque_limit, "[N m]")
      .def("__repr__", [](const Link& L) {
        return fmt::format("<fssim.Link {} ({}, {} kg)>", L.name, L.type, L.mass);
      });
}

// Testbed.dynamics: the state from Python arguments, blamed on their keywords.
StateReport testbedDynamics(const Testbed& t, const pyb::object& q, const pyb::object& qdot,
                            const pyb::object& base, std::optional<std::string> bearing,
                            const pyb::object& base_twist) {
  dyn::StateQuery query;
  query.source = "<python>";
  query.q_key = "q";
  query.qdot_key = "qdot";
  query.base_key = "base";
  query.q = vectorArg(q, "q");
  query.qdot = vectorArg(qdot, "qdot");
  query.base = vectorArg(base, "base");
  if (bearing) query.bearing = parseBearingModel(*bearing);
  if (!base_twist.is_none()) {
    const Eigen::VectorXd t0 = vectorArg(base_twist, "base_twist");
    if (t0.size() != 6)
      throw InputError("<python>", 0, "base_twist", "expected 6 values [omega; rdot]");
    query.base_twist = dyn::Vec6(t0);
  }
  pyb::gil_scoped_release release;
  return dyn::evaluateState(t, query);
}

// Testbed.mjcf/urdf and their writers, and Testbed.dynamics.
void addModelMethods(pyb::class_<Testbed>& c) {
  c.def(
       "mjcf",
       [](const Testbed& t, std::optional<std::string> bearing, const std::string& integ, double dt,
          int w, int h) { return checkedMjcf(t, mjcfOptions(t, bearing, integ, dt, w, h)); },
       pyb::kw_only(), pyb::arg("bearing") = pyb::none(), pyb::arg("integrator") = "RK4",
       pyb::arg("timestep") = 0.0, pyb::arg("offwidth") = 1280, pyb::arg("offheight") = 720,
       "The MJCF text `fssim model` writes: bearing 'ideal' | 'contact' | 'free' (default:\n"
       "the file's), integrator 'Euler' | 'RK4' | 'implicit', timestep [s] (0: the file's).\n"
       "Compiled by MuJoCo before it is returned (RuntimeError with MuJoCo's message).")
      .def(
          "write_mjcf",
          [](const Testbed& t, const std::filesystem::path& path,
             std::optional<std::string> bearing, const std::string& integ, double dt, int w,
             int h) {
            writeFileAtomic(path, checkedMjcf(t, mjcfOptions(t, bearing, integ, dt, w, h)));
          },
          pyb::arg("path"), pyb::kw_only(), pyb::arg("bearing") = pyb::none(),
          pyb::arg("integrator") = "RK4", pyb::arg("timestep") = 0.0, pyb::arg("offwidth") = 1280,
          pyb::arg("offheight") = 720,
          "Writes mjcf(...) to `path` atomically (the bytes of `fssim model -o`).")
      .def("urdf", &checkedUrdf, pyb::kw_only(), pyb::arg("base") = "root",
           "The URDF text of `fssim model --format urdf`: base 'root' | 'fixed' | 'floating' |\n"
           "'planar' (docs/URDF.md). Compiled by MuJoCo's URDF loader before it is returned.")
      .def(
          "write_urdf",
          [](const Testbed& t, const std::filesystem::path& path, const std::string& base) {
            writeFileAtomic(path, checkedUrdf(t, base));
          },
          pyb::arg("path"), pyb::kw_only(), pyb::arg("base") = "root",
          "Writes urdf(base=...) to `path` atomically.")
      .def("dynamics", &testbedDynamics, pyb::kw_only(), pyb::arg("q") = pyb::none(),
           pyb::arg("qdot") = pyb::none(), pyb::arg("base") = pyb::none(),
           pyb::arg("bearing") = pyb::none(), pyb::arg("base_twist") = pyb::none(),
           "The analytic model at a state (fssim.AnalyticState), as `fssim dynamics`:\n"
           "q, qdot: joint positions and rates (n,) (default zeros); base: x, y, yaw or\n"
           "x, y, z, qw, qx, qy, qz (default 0, 0, 0); bearing: for gravity and the planar rule\n"
           "(default: the file's); base_twist: t0 = [omega_0; rdot_0] in I for C and the\n"
           "momentum (default: the twist of zero momentum, planar for ideal bearings).");
}

}  // namespace

void bindModel(pyb::module_& m) {
  bindState(m);
  bindLink(m);
  pyb::class_<Testbed> c(
      m, "Testbed",
      "A testbed file (models/*.yaml) loaded and validated: base, links, arms.\n\n"
      "Immutable; with_link() returns an edited copy (e.g. for a Monte Carlo over\n"
      "link masses). Conventions: docs/NOTATION.md.");
  c.def(
       pyb::init([](const std::filesystem::path& p) { return loadTestbed(inputPath(p).string()); }),
       pyb::arg("path"),
       "Loads and validates a testbed file (a relative path not found from the current\n"
       "folder is looked up in the data folders); fssim.InputError names file, line, key.")
      .def_readonly("name", &Testbed::name)
      .def_readonly("source", &Testbed::source, "file it was read from")
      .def_property_readonly(
          "bearing", [](const Testbed& t) { return toString(t.bearing); },
          "default bearing model of the file")
      .def_readonly("gravity", &Testbed::gravity, "[m/s^2]")
      .def_readonly("timestep", &Testbed::timestep, "default physics step [s]")
      .def_property_readonly("num_links", &Testbed::numJoints)
      .def_property_readonly("link_names",
                             [](const Testbed& t) {
                               std::vector<std::string> n;
                               for (const auto& L : t.links) n.push_back(L.name);
                               return n;
                             })
      .def_readonly("links", &Testbed::links, "list of fssim.Link (copies)")
      .def_property_readonly("total_mass", &Testbed::totalMass, "base and links [kg]")
      .def_property_readonly(
          "base_mass", [](const Testbed& t) { return t.base.mass; }, "[kg]")
      .def_property_readonly(
          "base_inertia", [](const Testbed& t) { return copyMatrix(t.base.inertia); },
          "about the base CoM, in B [kg m^2]")
      .def_property_readonly(
          "com_height", [](const Testbed& t) { return t.base.com_height; },
          "base CoM above the table [m]")
      .def(
          "link_index", [](const Testbed& t, const pyb::object& l) { return linkArg(t, l, "link"); },
          pyb::arg("link"), "Index of a link given by name (or index, checked).")
      .def("with_link", &withLink, pyb::arg("link"), pyb::kw_only(), pyb::arg("mass") = pyb::none(),
           pyb::arg("com") = pyb::none(), pyb::arg("inertia") = pyb::none(),
           "A copy with link `link` (name or index) given a new mass [kg], CoM in L [m] (3,)\n"
           "and/or inertia about the CoM in L [kg m^2] (3, 3); checked like a loaded file\n"
           "(ValueError naming the link otherwise).")
      .def("__repr__", [](const Testbed& t) {
        return fmt::format("<fssim.Testbed {} ({} links, {:.6g} kg) from {}>", t.name,
                           t.numJoints(), t.totalMass(), t.source);
      });
  addModelMethods(c);
}

}  // namespace fssim::py
