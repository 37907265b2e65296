#pragma once
/// @file data_paths.hpp
/// @brief Where fssim finds its shipped files (models/, scenarios/) without any source path
/// compiled in.
///
/// A relative file named inside another file (a scenario's `testbed:`) is looked up, in order:
/// 1. beside the naming file, then in each folder above it (so `scenarios/x.yaml` finds
///    `models/y.yaml` of the same tree, in the source tree and in an install alike);
/// 2. in the data folders: `$FSSIM_DATA_DIR` (a documented override), the install's
///    `<prefix>/share/fssim` (found from the running executable, `<prefix>/bin/fssim`), the
///    folders above the executable (a build tree inside the source tree), and, when fssim's
///    code lives in a shared module rather than in the executable (the Python extension
///    `fssim/_fssim*.so`), the folders above that module holding models/ and scenarios/ (the
///    installed package ships them beside the module; in a build tree, the source tree).
/// A shipped file asked for by name (the default scenario, the viewer's viewer/ files) is looked
/// up in the data folders, then in the current folder.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fssim {

/// The data folders, in lookup order (existing folders only).
std::vector<std::filesystem::path> dataDirs();

/// `rel` named inside `anchor` (rule 1, then 2). Returns the first existing regular file, or
/// nullopt; `tried` (if given) receives every path looked at, for the error message.
std::optional<std::filesystem::path> findDataFile(
    const std::filesystem::path& rel, const std::filesystem::path& anchor,
    std::vector<std::filesystem::path>* tried = nullptr);

/// A shipped file such as "scenarios/default.yaml": the data folders, then the current folder.
/// Returns the first existing one, else the path in the current folder (whose absence the
/// caller reports).
std::filesystem::path shippedFile(const std::filesystem::path& rel);

}  // namespace fssim
