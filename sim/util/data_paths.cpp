#include "fssim/util/data_paths.hpp"

#include <dlfcn.h>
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

// Folder of the shared object holding this code when it is not the executable (fssim linked
// into a shared module: the Python extension), or empty.
fs::path moduleDir(const fs::path& exe_dir) {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&moduleDir), &info) == 0 || !info.dli_fname) return {};
  std::error_code ec;
  const fs::path so = fs::canonical(info.dli_fname, ec);
  if (ec || so.parent_path() == exe_dir) return {};
  return so.parent_path();
}

void addDir(std::vector<fs::path>& dirs, const fs::path& d) {
  if (d.empty() || !isDir(d)) return;
  const fs::path n = d.lexically_normal();
  for (const auto& e : dirs)
    if (e == n) return;
  dirs.push_back(n);
}

// The folders above `start` (itself first) that hold both models/ and scenarios/.
void addTreesAbove(std::vector<fs::path>& dirs, const fs::path& start) {
  for (fs::path d = start; !d.empty(); d = d.parent_path()) {
    if (isDir(d / "models") && isDir(d / "scenarios")) addDir(dirs, d);
    if (d == d.root_path()) break;
  }
}

}  // namespace

std::vector<fs::path> dataDirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("FSSIM_DATA_DIR"); env && *env) addDir(dirs, env);
  const fs::path exe = exeDir();
  if (!exe.empty()) {
    addDir(dirs, exe.parent_path() / "share" / "fssim");
    // A build tree inside the source tree: the folders above the executable that hold models/.
    addTreesAbove(dirs, exe);
  }
  // A shared module (the Python package: its own folder when installed, the source tree above
  // the build tree otherwise).
  if (const fs::path mod = moduleDir(exe); !mod.empty()) addTreesAbove(dirs, mod);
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
