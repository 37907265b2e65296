#include "fssim/devices/mocap.hpp"

#include <cmath>
#include <stdexcept>

namespace fssim::devices {

Mocap::Mocap(const CompiledModel& cm, const MocapConfig& cfg, uint64_t seed)
    : cfg_(cfg), rng_(seed, 0x6d6f636170ull) {
  const ModelIndex& ix = cm.index();
  base_site_ = ix.base_marker_site;
  ee_sites_ = ix.ee_site;
  for (int i : ix.leaf_link) ee_names_.push_back(cm.testbed().links[i].name);
}

Pose2 Mocap::pose(const mjData* d, int site) {
  const mjtNum* p = d->site_xpos + 3 * site;
  const mjtNum* R = d->site_xmat + 9 * site;  // row-major
  Pose2 s;
  s.x = p[0];
  s.y = p[1];
  s.theta = std::atan2(R[3], R[0]);
  if (cfg_.position_sigma > 0.0) {
    s.x += cfg_.position_sigma * rng_.normal();
    s.y += cfg_.position_sigma * rng_.normal();
  }
  if (cfg_.angle_sigma > 0.0) s.theta += cfg_.angle_sigma * rng_.normal();
  return s;
}

void Mocap::capture(const mjModel*, const mjData* d, MocapSample& out) {
  out.t = d->time;
  out.base = pose(d, base_site_);
  out.ee.resize(ee_sites_.size());
  out.ee_names = ee_names_;
  for (std::size_t k = 0; k < ee_sites_.size(); ++k) out.ee[k] = pose(d, ee_sites_[k]);
}

MocapSample Mocap::capture(const mjModel* m, const mjData* d) {
  MocapSample s;
  capture(m, d, s);
  return s;
}

bool Mocap::atRest(const mjModel* m, const mjData* d, double qvel_tol) {
  for (int i = 0; i < m->nv; ++i)
    if (std::fabs(d->qvel[i]) > qvel_tol) return false;
  return true;
}

}  // namespace fssim::devices
