#include "fssim/util/provenance.hpp"

#include <fmt/format.h>
#include <mujoco/mujoco.h>

namespace fssim {

namespace detail {
// Generated (cmake/version_info.cpp.in).
const char* projectVersion();
const char* gitRevision();
}  // namespace detail

namespace {
// MuJoCo encodes its version as 100 major + 10 minor + patch (222 = 2.2.2).
std::string mujocoVersionText(int v) {
  return fmt::format("{}.{}.{}", v / 100, (v / 10) % 10, v % 10);
}
}  // namespace

Provenance provenance() {
  return {detail::projectVersion(), detail::gitRevision(), mujocoVersionText(mj_version()),
          mujocoVersionText(mjVERSION_HEADER)};
}

nlohmann::json provenanceJson() {
  const Provenance p = provenance();
  return {{"fssim_version", p.fssim_version},
          {"git_revision", p.git_revision},
          {"mujoco_version", p.mujoco_version},
          {"mujoco_header", p.mujoco_header}};
}

std::string versionText() {
  const Provenance p = provenance();
  return fmt::format("fssim {} (git {}), MuJoCo {}", p.fssim_version, p.git_revision,
                     p.mujoco_version);
}

}  // namespace fssim
