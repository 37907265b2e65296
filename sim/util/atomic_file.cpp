#include "fssim/util/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace fssim {

namespace fs = std::filesystem;

namespace {
// "error while writing X: No space left on device": what the failed call left in errno (the
// streams set no reason of their own); errno is cleared before each file is opened.
std::runtime_error ioError(const char* what, const fs::path& file) {
  const int err = errno;
  return std::runtime_error(std::string(what) + " " + file.string() + ": " +
                            (err != 0 ? std::strerror(err) : "unknown I/O error"));
}
}  // namespace

void writeFileAtomic(const fs::path& path, const std::function<void(std::ostream&)>& fill) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  // Temporary name beside the target (same filesystem, so rename is atomic), unique per process.
  fs::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  try {
    {
      errno = 0;
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw ioError("cannot write", tmp);
      fill(out);
      out.flush();
      if (!out) throw ioError("error while writing", tmp);
      out.close();
      if (!out) throw ioError("error while writing", tmp);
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
      errno = 0;
      std::ofstream out(tmps.back(), std::ios::binary | std::ios::trunc);
      if (!out) throw ioError("cannot write", tmps.back());
      out.write(f.text.data(), static_cast<std::streamsize>(f.text.size()));
      out.flush();
      if (!out) throw ioError("error while writing", tmps.back());
      out.close();
      if (!out) throw ioError("error while writing", tmps.back());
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
