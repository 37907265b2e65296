#include "fssim/model/compiled_model.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "model/capture_mjcf.hpp"

namespace fssim {

namespace {

int requireId(const mjModel* m, mjtObj type, const std::string& name, const char* what) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error(fmt::format("model has no {} '{}'", what, name));
  return id;
}

int optionalId(const mjModel* m, mjtObj type, const char* name) {
  return mj_name2id(m, type, name);
}

// The base body and joints.
void indexBaseJoints(const mjModel* m, ModelIndex& ix) {
  ix.base_body = requireId(m, mjOBJ_BODY, "base", "body");
  for (int k = 0; k < 3; ++k) ix.base_pos0[k] = m->body_pos[3 * ix.base_body + k];
  ix.base_free_joint = optionalId(m, mjOBJ_JOINT, "base_free");
  if (ix.base_free_joint >= 0) {
    ix.free_base = true;
    ix.base_qpos = m->jnt_qposadr[ix.base_free_joint];
    ix.base_dof = m->jnt_dofadr[ix.base_free_joint];
  } else {
    const char* names[3] = {"base_x", "base_y", "base_yaw"};
    for (int k = 0; k < 3; ++k)
      ix.base_planar_joint[k] = requireId(m, mjOBJ_JOINT, names[k], "joint");
    const int* j = ix.base_planar_joint.data();
    if (m->jnt_dofadr[j[1]] != m->jnt_dofadr[j[0]] + 1 ||
        m->jnt_dofadr[j[2]] != m->jnt_dofadr[j[0]] + 2)
      throw std::runtime_error("model's base joints are not consecutive x, y, yaw");
    ix.base_qpos = m->jnt_qposadr[j[0]];
    ix.base_dof = m->jnt_dofadr[j[0]];
  }
}

// Every link's joint and body, the reaction wheel's hinge when the model has one; the dof count
// checked against them.
void indexLinkJoints(const Testbed& tb, const mjModel* m, ModelIndex& ix) {
  for (int i = 0; i < tb.numJoints(); ++i) {
    const std::string& name = tb.links[i].name;
    const int j = requireId(m, mjOBJ_JOINT, name, "joint");
    ix.link_body.push_back(requireId(m, mjOBJ_BODY, name, "body"));
    ix.link_joint.push_back(j);
    ix.link_qpos.push_back(m->jnt_qposadr[j]);
    ix.link_dof.push_back(m->jnt_dofadr[j]);
  }
  ix.wheel_joint = optionalId(m, mjOBJ_JOINT, "base_wheel");
  if (ix.wheel_joint >= 0) {
    ix.wheel_body = requireId(m, mjOBJ_BODY, "base_wheel", "body");
    ix.wheel_qpos = m->jnt_qposadr[ix.wheel_joint];
    ix.wheel_dof = m->jnt_dofadr[ix.wheel_joint];
  }
  ix.nv = m->nv;
  const int expected_nv = (ix.free_base ? 6 : 3) * (1 + static_cast<int>(ix.vehicle_body.size())) +
                          tb.numJoints() + (ix.wheel_joint >= 0 ? 1 : 0);
  if (m->nv != expected_nv)
    throw std::runtime_error(fmt::format("model has {} dofs, the testbed {}", m->nv, expected_nv));
}

// Every vehicle's body and joints, when the model has them (all or none); each on the base's
// joint structure.
void indexVehicles(const Testbed& tb, const mjModel* m, ModelIndex& ix) {
  for (const Vehicle& v : tb.vehicles) {
    const int b = mj_name2id(m, mjOBJ_BODY, v.name.c_str());
    if (b < 0 && ix.vehicle_body.empty()) return;  // a model without the vehicles
    ix.vehicle_body.push_back(requireId(m, mjOBJ_BODY, v.name, "body"));
    const int j = ix.free_base ? requireId(m, mjOBJ_JOINT, v.name + "_free", "joint")
                               : requireId(m, mjOBJ_JOINT, v.name + "_x", "joint");
    if (m->jnt_bodyid[j] != b)
      throw std::runtime_error(fmt::format("joint of vehicle '{}' is not on its body", v.name));
    ix.vehicle_qpos.push_back(m->jnt_qposadr[j]);
    ix.vehicle_dof.push_back(m->jnt_dofadr[j]);
  }
}

// The sites, sensors and actuators of fssim's own MJCF (mjcf.hpp's names).
void indexDevices(const Testbed& tb, const mjModel* m, ModelIndex& ix) {
  ix.base_marker_site = requireId(m, mjOBJ_SITE, "base_marker", "site");
  if (ix.vehicle_body.size() != tb.vehicles.size())
    throw std::runtime_error("model has none of the testbed's vehicles");
  for (const Vehicle& v : tb.vehicles)
    ix.vehicle_marker_site.push_back(requireId(m, mjOBJ_SITE, v.name + "_marker", "site"));
  for (std::size_t k = 0; k < tb.base.pads.size(); ++k)
    ix.base_pad_site.push_back(requireId(m, mjOBJ_SITE, fmt::format("base_pad{}", k), "site"));
  for (int i = 0; i < tb.numJoints(); ++i) {
    const std::string& name = tb.links[i].name;
    const int a = requireId(m, mjOBJ_ACTUATOR, name, "actuator");
    if (m->actuator_trnid[2 * a] != ix.link_joint[static_cast<std::size_t>(i)])
      throw std::runtime_error(fmt::format("actuator '{}' does not drive joint '{}'", name, name));
    ix.link_actuator.push_back(a);
    ix.link_pad_site.push_back(requireId(m, mjOBJ_SITE, name + "_pad", "site"));
    ix.link_sensor_q.push_back(requireId(m, mjOBJ_SENSOR, name + "_q", "sensor"));
    ix.link_sensor_qdot.push_back(requireId(m, mjOBJ_SENSOR, name + "_qdot", "sensor"));
    ix.link_sensor_tau.push_back(requireId(m, mjOBJ_SENSOR, name + "_tau", "sensor"));
    if (tb.links[i].isLeaf()) {
      ix.leaf_link.push_back(i);
      ix.ee_site.push_back(requireId(m, mjOBJ_SITE, name + "_ee", "site"));
    }
  }
}

void indexCapture(const Testbed& tb, const mjModel* m, ModelIndex& ix) {
  ix.tool_link = tb.toolLinks();
  for (int i : ix.tool_link)
    ix.tool_site.push_back(
        requireId(m, mjOBJ_SITE, tb.links[static_cast<std::size_t>(i)].name + "_tool", "site"));
  for (const Vehicle& v : tb.vehicles)
    ix.fixture_site.push_back(
        v.fixture.fitted() ? requireId(m, mjOBJ_SITE, v.name + "_capture", "site") : -1);
  for (int i : ix.tool_link)
    for (const Vehicle& v : tb.vehicles)
      ix.capture_weld.push_back(
          v.fixture.fitted()
              ? requireId(m, mjOBJ_EQUALITY,
                          detail::weldName(tb.links[static_cast<std::size_t>(i)], v), "weld")
              : -1);
}

void indexBaseActuators(const Testbed& tb, const mjModel* m, ModelIndex& ix) {
  for (const Thruster& t : tb.base.actuators.thrusters.units) {
    const std::string name = "base_thruster_" + t.name;
    ix.thruster_site.push_back(requireId(m, mjOBJ_SITE, name, "site"));
    ix.thruster_actuator.push_back(requireId(m, mjOBJ_ACTUATOR, name, "actuator"));
  }
  if (!tb.base.actuators.wheel.fitted) return;
  requireId(m, mjOBJ_JOINT, "base_wheel", "joint");  // fitted: fssim's model has the hinge
  ix.wheel_actuator = requireId(m, mjOBJ_ACTUATOR, "base_wheel", "actuator");
}

}  // namespace

ModelIndex jointIndex(const Testbed& tb, const mjModel* m) {
  ModelIndex ix;
  indexBaseJoints(m, ix);
  indexVehicles(tb, m, ix);
  indexLinkJoints(tb, m, ix);
  return ix;
}

ModelIndex buildModelIndex(const Testbed& tb, const mjModel* m) {
  ModelIndex ix = jointIndex(tb, m);
  indexDevices(tb, m, ix);
  indexBaseActuators(tb, m, ix);
  indexCapture(tb, m, ix);
  ix.camera_top = optionalId(m, mjOBJ_CAMERA, "top");
  ix.camera_oblique = optionalId(m, mjOBJ_CAMERA, "oblique");
  ix.camera_track = optionalId(m, mjOBJ_CAMERA, "track");
  return ix;
}

CompiledModel::CompiledModel(const Testbed& tb, const ModelOptions& opt, MjModelPtr m)
    : tb_(tb), opt_(opt), m_(std::move(m)), ix_(buildModelIndex(tb_, m_.get())) {}

std::shared_ptr<const CompiledModel> CompiledModel::build(const Testbed& tb,
                                                          const ModelOptions& opt) {
  ModelOptions resolved = opt;
  resolved.timestep = effectiveTimestep(tb, opt.timestep);
  if (!(resolved.timestep > 0.0))
    throw std::invalid_argument(fmt::format("timestep {} s must be positive", resolved.timestep));
  MjModelPtr m = buildMujocoModel(tb, resolved);
  return std::shared_ptr<const CompiledModel>(new CompiledModel(tb, resolved, std::move(m)));
}

int CompiledModel::cameraId(const std::string& name) const {
  return mj_name2id(m_.get(), mjOBJ_CAMERA, name.c_str());
}

long CompiledModel::compileCount() { return mjcfCompileCount(); }

}  // namespace fssim
