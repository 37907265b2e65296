#include "fssim/util/data_paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <system_error>

namespace fssim {

namespace {

namespace fs = std::filesystem;

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool isDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// Folder of the running executable, or empty when it cannot be read.
fs::path exeDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

void addDir(std::vector<fs::path>& dirs, const fs::path& d) {
  if (d.empty() || !isDir(d)) return;
  const fs::path n = d.lexically_normal();
  for (const auto& e : dirs)
    if (e == n) return;
  dirs.push_back(n);
}

}  // namespace

std::vector<fs::path> dataDirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("FSSIM_DATA_DIR"); env && *env) addDir(dirs, env);
  const fs::path exe = exeDir();
  if (!exe.empty()) {
    addDir(dirs, exe.parent_path() / "share" / "fssim");
    // A build tree inside the source tree: the folders above the executable that hold models/.
    for (fs::path d = exe; !d.empty(); d = d.parent_path()) {
      if (isDir(d / "models") && isDir(d / "scenarios")) addDir(dirs, d);
      if (d == d.root_path()) break;
    }
  }
  return dirs;
}

std::optional<fs::path> findDataFile(const fs::path& rel, const fs::path& anchor,
                                     std::vector<fs::path>* tried) {
  std::vector<fs::path> candidates;
  if (rel.is_absolute()) {
    candidates.push_back(rel);
  } else {
    fs::path dir = fs::absolute(anchor).parent_path();
    for (; !dir.empty(); dir = dir.parent_path()) {
      candidates.push_back(dir / rel);
      if (dir == dir.root_path()) break;
    }
    for (const auto& d : dataDirs()) candidates.push_back(d / rel);
  }
  for (const auto& c : candidates) {
    if (tried) tried->push_back(c.lexically_normal());
    if (isFile(c)) return c.lexically_normal();
  }
  return std::nullopt;
}

fs::path shippedFile(const fs::path& rel) {
  for (const auto& d : dataDirs())
    if (isFile(d / rel)) return (d / rel).lexically_normal();
  return rel;
}

}  // namespace fssim
