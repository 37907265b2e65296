#pragma once
/// @file disturbance_wrenches.hpp
/// @brief The bearing and table disturbances (devices::DisturbanceModel) as a source of
/// external wrenches for the analytic drift propagator (dyn::ExternalWrenches): the same pure
/// function of the bodies' poses and velocities that the simulation applies in every RK4 stage,
/// evaluated on the analytic state. Bodies in the same order (0 = base, i + 1 = link i);
/// wrenches [n about the CoM; f], in I.

#include <span>
#include <vector>

#include "fssim/devices/disturbances.hpp"
#include "fssim/dynamics/drift_terms.hpp"
#include "fssim/dynamics/model.hpp"

namespace fssim::compare {

class DisturbanceWrenches final : public dyn::ExternalWrenches {
 public:
  /// `dist` must outlive this object. Throws std::invalid_argument when `dist` has another
  /// number of bodies than `model` (n + 1).
  DisturbanceWrenches(const devices::DisturbanceModel& dist, const dyn::Model& model);

  /// Each body's frame, CoM and velocities from `ws` (kinematics and twists) handed to
  /// DisturbanceModel::wrenches. No allocation.
  void wrenches(double t, const dyn::Workspace& ws, std::span<dyn::Vec6> w_out) override;

 private:
  const devices::DisturbanceModel& dist_;
  std::vector<devices::BodyKinematics> kin_;
};

}  // namespace fssim::compare
