#include "fssim/simulation/run_model.hpp"

#include <stdexcept>

#include "fssim/scenario/capture_spec.hpp"
#include <utility>

namespace fssim {

RunModel::RunModel(CompiledModelPtr cm, bool own_copy) : cm_(std::move(cm)) {
  if (!cm_) throw std::invalid_argument("RunModel needs a compiled model");
  if (!own_copy) return;
  copy_.reset(mj_copyModel(nullptr, cm_->mj()));
  if (!copy_) throw std::runtime_error("MuJoCo could not allocate the run's copy of the model");
}

void RunModel::restore() {
  // Same source, same buffer size: mj_copyModel copies into the existing buffer.
  if (copy_) mj_copyModel(copy_.get(), cm_->mj());
}

// Thrusters spend gas (the base's mass); the capture's latch switches its weld on and writes
// its relative pose (capture.hpp).
bool runNeedsOwnModel(const Scenario& s) {
  return s.testbed.base.actuators.thrusters.fitted() || captureOf(s) != nullptr;
}

}  // namespace fssim
