#include "fssim/simulation/vehicles.hpp"

#include <algorithm>

#include <cmath>

namespace fssim {

void setVehicleInitialTwist(const CompiledModel& cm, mjData* d) {
  const ModelIndex& ix = cm.index();
  for (std::size_t k = 0; k < ix.vehicle_dof.size(); ++k) {
    const Eigen::Vector3d& w = cm.testbed().vehicles[k].twist0;
    mjtNum* qv = d->qvel + ix.vehicle_dof[k];
    qv[0] = w.x();
    qv[1] = w.y();
    if (ix.free_base) {
      qv[2] = qv[3] = qv[4] = 0.0;
      qv[5] = w.z();
    } else {
      qv[2] = w.z();
    }
  }
}

std::vector<std::string> vehicleColumns(const CompiledModel& cm) {
  std::vector<std::string> cols;
  if (cm.index().vehicle_body.empty()) return cols;
  for (const Vehicle& v : cm.testbed().vehicles)
    for (const char* k : {"_x", "_y", "_yaw", "_vx", "_vy", "_wz"}) cols.push_back(v.name + k);
  return cols;
}

VehicleSampler::VehicleSampler(const CompiledModel& cm)
    : body_(cm.index().vehicle_body), prev_yaw_(body_.size(), 0.0) {}

void VehicleSampler::sample(const mjModel* m, const mjData* d, double* out) {
  mjtNum vel[6];
  for (std::size_t k = 0; k < body_.size(); ++k) {
    const int b = body_[k];
    const double* R = d->xmat + 9 * b;
    double yaw = std::atan2(R[3], R[0]);
    if (have_prev_) yaw = prev_yaw_[k] + std::remainder(yaw - prev_yaw_[k], 2.0 * M_PI);
    prev_yaw_[k] = yaw;
    mj_objectVelocity(m, d, mjOBJ_BODY, b, vel, 0);  // [omega; v] at the body origin, in I
    *out++ = d->xpos[3 * b];
    *out++ = d->xpos[3 * b + 1];
    *out++ = yaw;
    *out++ = vel[3];
    *out++ = vel[4];
    *out++ = vel[2];
  }
  have_prev_ = true;
}

std::vector<VehicleSummary> vehicleSummaries(const Testbed& tb, const std::vector<double>& first,
                                             const std::vector<double>& last, int first_col) {
  std::vector<VehicleSummary> out;
  if (first.empty() || last.empty()) return out;
  // A model without the vehicles' bodies (an import) records no vehicle columns.
  const std::size_t cols = std::min(first.size(), last.size());
  const std::size_t n = cols > static_cast<std::size_t>(first_col)
                            ? std::min(tb.vehicles.size(), (cols - static_cast<std::size_t>(first_col)) / 6)
                            : 0;
  for (std::size_t k = 0; k < n; ++k) {
    VehicleSummary s;
    s.name = tb.vehicles[k].name;
    s.vicon = tb.vehicles[k].vicon;
    const auto c = static_cast<std::size_t>(first_col + 6 * static_cast<int>(k));
    for (std::size_t i = 0; i < 3; ++i) {
      s.start[static_cast<Eigen::Index>(i)] = first[c + i];
      s.end[static_cast<Eigen::Index>(i)] = last[c + i];
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace fssim
