#include "simulation/model_checks.hpp"

#include <fmt/format.h>

#include "fssim/model/mjcf.hpp"

#include <algorithm>
#include <stdexcept>

namespace fssim {

CompiledModelPtr compileScenarioModel(const Scenario& s, int min_w, int min_h) {
  ModelOptions mo = modelOptions(s);
  mo.offwidth = std::max(mo.offwidth, min_w);
  mo.offheight = std::max(mo.offheight, min_h);
  fitRenders(mo, s.render);
  try {
    return CompiledModel::build(s.testbed, mo);
  } catch (const InputError& e) {
    // A check of the compiled model (a pad off the table under the contact bearing model) is
    // about the scenario's choice of model for its testbed (with the scenario's overrides): the
    // scenario's key is blamed, the testbed's entry quoted.
    if (e.file() == s.file) throw;
    throw InputError(s.file, s.where.model.line, s.where.model.key,
                     fmt::format("with this scenario's testbed (overrides applied): {}", e.what()));
  } catch (const std::exception& e) {
    throw InputError(s.file, s.where.model.line, s.where.model.key, e.what());
  }
}

CompiledModelPtr checkSharedModel(const Scenario& s, CompiledModelPtr cm) {
  const ModelOptions want = modelOptions(s);
  const ModelOptions& have = cm->options();
  const Testbed& tb = cm->testbed();
  const char* diff = have.bearing != want.bearing                               ? "bearing model"
                     : have.integrator != want.integrator                       ? "integrator"
                     : have.timestep != effectiveTimestep(s.testbed, want.timestep) ? "timestep"
                     : tb.name != s.testbed.name                                ? "testbed"
                     : tb.numJoints() != s.testbed.numJoints()                  ? "links"
                     : tb.vehicles.size() != s.testbed.vehicles.size()          ? "vehicles"
                                                                                : nullptr;
  // The model is what its MJCF says: two testbeds of one name (a sweep case with another link
  // mass, an edited copy) share a model only when their MJCF, with the shared model's options,
  // is the same text. Not compared: the device figures the MJCF does not hold (servo gains,
  // thruster timing and gas, wheel limits, vehicles' initial twists), which the run's devices
  // take from the shared model's testbed: share a model only between runs of one scenario.
  if (!diff && generateMjcf(tb, have) != generateMjcf(s.testbed, have)) diff = "testbed content";
  if (diff)
    throw std::invalid_argument(
        fmt::format("the shared model is not a model of scenario '{}': its {} differs", s.name, diff));
  return cm;
}

void checkRenderCamera(const RenderRequest& r, const CompiledModel& cm, const std::string& key) {
  if (r.camera.isFree() || cm.cameraId(r.camera.name) >= 0) return;
  const mjModel* m = cm.mj();
  std::vector<std::string> names;
  for (int i = 0; i < m->ncam; ++i) names.emplace_back(mj_id2name(m, mjOBJ_CAMERA, i));
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  const std::string hint = closestMatch(r.camera.name, names);
  throw InputError(r.file, r.line, key,
                   fmt::format("no camera '{}' in the model (cameras: {}){}", r.camera.name, list,
                               hint.empty() ? "" : fmt::format("; did you mean '{}'?", hint)));
}

void checkScenarioAgainstModel(const Scenario& s, const CompiledModel& cm,
                               const devices::DeviceSet& dev) {
  const std::string why = dev.checkTimestep(cm.timestep());
  if (!why.empty())
    throw InputError(s.file, s.where.timestep.line, s.where.timestep.key,
                     s.where.timestep.key == "timestep"
                         ? why
                         : why + fmt::format(" (the testbed's timestep, from {} or the "
                                             "scenario's testbed overrides: give the scenario "
                                             "a `timestep:`)",
                                             s.testbed_file));
  for (std::size_t i = 0; i < s.render.size(); ++i) {
    checkRenderCamera(s.render[i], cm, fmt::format("render[{}].camera", i));
    if (!s.render[i].pip.empty()) {
      RenderRequest pip = s.render[i];
      pip.camera = CameraSpec::named(pip.pip);
      checkRenderCamera(pip, cm, fmt::format("render[{}].pip", i));
    }
  }
}

}  // namespace fssim
