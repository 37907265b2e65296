#include "fssim/devices/wrench_projection.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstddef>

namespace fssim::devices {

namespace {
using CVec6 = Eigen::Map<const Eigen::Matrix<mjtNum, 6, 1>>;
using Vec6Map = Eigen::Map<Eigen::Matrix<mjtNum, 6, 1>>;
using CVec3 = Eigen::Map<const Eigen::Vector3d>;
using RowMat3 = Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>;
}  // namespace

void addBodyWrenches(const mjModel* m, const mjData* d, std::span<const int> body_id,
                     std::span<const Wrench> w, std::span<mjtNum> cfrc, mjtNum* qfrc) {
  std::fill(cfrc.begin(), cfrc.begin() + 6 * m->nbody, 0.0);
  // Each wrench moved from its CoM to c of its tree: [n + (r - c) x f; f].
  for (std::size_t k = 0; k < body_id.size(); ++k) {
    const int b = body_id[k];
    const CVec3 r(d->xipos + 3 * b), c(d->subtree_com + 3 * m->body_rootid[b]);
    const Eigen::Vector3d f = w[k].tail<3>();
    Vec6Map F(cfrc.data() + 6 * b);
    F.head<3>() += w[k].head<3>() + (r - c).cross(f);
    F.tail<3>() += f;
  }
  // Subtree sums, leaves first (MuJoCo orders every parent before its children).
  for (int b = m->nbody - 1; b > 0; --b) {
    const int p = m->body_parentid[b];
    if (p > 0) Vec6Map(cfrc.data() + 6 * p) += CVec6(cfrc.data() + 6 * b);
  }
  // tau_i = cdof_i . F_c(body of dof i).
  for (int i = 0; i < m->nv; ++i)
    qfrc[i] += CVec6(d->cdof + 6 * i).dot(CVec6(cfrc.data() + 6 * m->dof_bodyid[i]));
}

BodyKinematics bodyKinematics(const mjModel* m, const mjData* d, int id) {
  BodyKinematics k;
  k.R_IB = Eigen::Map<const RowMat3>(d->xmat + 9 * id);
  k.p_I = CVec3(d->xpos + 3 * id);
  k.p_I_com = CVec3(d->xipos + 3 * id);
  const CVec3 c(d->subtree_com + 3 * m->body_rootid[id]);
  k.omega_I = CVec3(d->cvel + 6 * id);
  k.v_I_com = CVec3(d->cvel + 6 * id + 3) + k.omega_I.cross(k.p_I_com - c);
  return k;
}

}  // namespace fssim::devices
