#include "fssim/util/atomic_file.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace fssim {

namespace fs = std::filesystem;

void writeFileAtomic(const fs::path& path, const std::function<void(std::ostream&)>& fill) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  // Temporary name beside the target (same filesystem, so rename is atomic), unique per process.
  fs::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw std::runtime_error("cannot write " + tmp.string());
      fill(out);
      out.flush();
      if (!out) throw std::runtime_error("error while writing " + tmp.string());
    }
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void writeFileAtomic(const fs::path& path, const std::string& contents) {
  writeFileAtomic(path, [&](std::ostream& out) { out.write(contents.data(), contents.size()); });
}

std::vector<fs::path> writeFileSetAtomic(const fs::path& dir, const std::vector<NamedText>& files,
                                         const std::vector<std::string>& stale) {
  fs::create_directories(dir);
  std::vector<fs::path> tmps, paths;
  const auto removeTemps = [&] {
    std::error_code ec;
    for (const auto& t : tmps) fs::remove(t, ec);
  };
  try {
    for (const NamedText& f : files) {
      paths.push_back(dir / f.name);
      tmps.push_back(dir / (f.name + ".tmp." + std::to_string(::getpid())));
      std::ofstream out(tmps.back(), std::ios::binary | std::ios::trunc);
      if (!out) throw std::runtime_error("cannot write " + tmps.back().string());
      out.write(f.text.data(), static_cast<std::streamsize>(f.text.size()));
      out.flush();
      if (!out) throw std::runtime_error("error while writing " + tmps.back().string());
    }
    // The old set's last file goes first: an interrupted replacement leaves no stale marker.
    if (!paths.empty()) fs::remove(paths.back());
    for (const std::string& name : stale) {
      bool kept = false;
      for (const NamedText& f : files) kept = kept || f.name == name;
      if (!kept) fs::remove(dir / name);
    }
    for (std::size_t i = 0; i < files.size(); ++i) fs::rename(tmps[i], paths[i]);
  } catch (...) {
    removeTemps();
    throw;
  }
  return paths;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace fssim
