#pragma once
/// @file provenance.hpp
/// @brief What produced an output: fssim's version, the git revision it was built from, and the
/// MuJoCo library it runs on. `fssim --version` prints it; JSON writers embed provenanceJson().
///
/// The git revision is captured at build time (`git describe --always --dirty --abbrev=12`,
/// "unknown" outside a git checkout) into a generated source of the small library
/// fssim_version, rewritten only when the revision changes.

#include <nlohmann/json.hpp>
#include <string>

namespace fssim {

struct Provenance {
  std::string fssim_version;   ///< project version, e.g. "0.1.0"
  std::string git_revision;    ///< e.g. "a554a90c1d2e" or "a554a90c1d2e-dirty"
  std::string mujoco_version;  ///< of the library linked at run time, e.g. "2.2.2"
  std::string mujoco_header;   ///< of the headers built against (mjVERSION_HEADER)
};

/// The provenance of this build and run.
Provenance provenance();

/// {"fssim_version": ..., "git_revision": ..., "mujoco_version": ..., "mujoco_header": ...}
nlohmann::json provenanceJson();

/// One line for `fssim --version`: "fssim 0.1.0 (git a554a90c1d2e), MuJoCo 2.2.2".
std::string versionText();

}  // namespace fssim
