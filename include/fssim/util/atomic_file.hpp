#pragma once
/// @file atomic_file.hpp
/// @brief Writing result files so that a reader never sees a half-written file and a failed
/// run loses nothing that was there before: write to a temporary file beside the target, then
/// rename it over the target.

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace fssim {

/// Writes `contents` to `path` atomically (temporary file + rename). Creates parent folders.
void writeFileAtomic(const std::filesystem::path& path, const std::string& contents);

/// Streams into a temporary file through `fill`, then renames it to `path`. If `fill` throws,
/// the temporary file is removed and `path` is left as it was.
void writeFileAtomic(const std::filesystem::path& path,
                     const std::function<void(std::ostream&)>& fill);

/// Reads a whole file; throws std::runtime_error naming it when it cannot be read.
std::string readFile(const std::filesystem::path& path);

}  // namespace fssim
