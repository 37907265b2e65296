#pragma once
// A compiled model for tests that also hand the raw mjModel to MuJoCo: m.get() and m-> give the
// mjModel, *m the CompiledModel (devices, sampler, mocap, renderer take that).

#include "fssim/model/compiled_model.hpp"

namespace fssim::test {

struct TestModel {
  CompiledModelPtr cm;
  const mjModel* get() const { return cm->mj(); }
  const mjModel* operator->() const { return cm->mj(); }
  const CompiledModel& operator*() const { return *cm; }
};

/// `tb` compiled with the given options (mjcf.hpp's defaults otherwise).
inline TestModel compile(const Testbed& tb, const ModelOptions& opt = {}) {
  return {CompiledModel::build(tb, opt)};
}

}  // namespace fssim::test
