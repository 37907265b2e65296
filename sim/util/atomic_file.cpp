#include "fssim/util/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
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

std::atomic<std::uint64_t> g_syncs{0};

// fsync of a file or folder (opened read-only: enough for fsync on Linux); throws naming it.
void syncPath(const fs::path& p, bool dir) {
  const int fd = ::open(p.c_str(), (dir ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot sync " + p.string() + " to disk: " + std::strerror(err));
  }
  ::close(fd);
  g_syncs.fetch_add(1, std::memory_order_relaxed);
}

// The folder a target goes into ("." for a bare name).
fs::path folderOf(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : "."; }

// Creates `dir` and its missing parents; returns the folders whose entries changed (the parent
// of each folder created), to be synced with the files.
std::vector<fs::path> makeFolders(const fs::path& dir) {
  std::vector<fs::path> changed;
  fs::path p = dir;
  while (!p.empty() && !fs::exists(p)) {
    changed.push_back(folderOf(p));
    if (!p.has_parent_path() || p.parent_path() == p) break;
    p = p.parent_path();
  }
  fs::create_directories(dir);
  return changed;
}

}  // namespace

std::uint64_t atomicFileSyncs() { return g_syncs.load(std::memory_order_relaxed); }

void writeFileAtomic(const fs::path& path, const std::function<void(std::ostream&)>& fill) {
  const std::vector<fs::path> created =
      path.has_parent_path() ? makeFolders(path.parent_path()) : std::vector<fs::path>{};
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
    syncPath(tmp, false);
    fs::rename(tmp, path);
    syncPath(folderOf(path), true);
    for (const fs::path& d : created) syncPath(d, true);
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
  const std::vector<fs::path> created = makeFolders(dir);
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
      syncPath(tmps.back(), false);
    }
    // The old set's last file goes first: an interrupted replacement leaves no stale marker.
    if (!paths.empty()) fs::remove(paths.back());
    for (const std::string& name : stale) {
      bool kept = false;
      for (const NamedText& f : files) kept = kept || f.name == name;
      if (!kept) fs::remove(dir / name);
    }
    for (std::size_t i = 0; i < files.size(); ++i) fs::rename(tmps[i], paths[i]);
    syncPath(dir, true);
    for (const fs::path& d : created) syncPath(d, true);
  } catch (...) {
    removeTemps();
    throw;
  }
  return paths;
}

std::string outputFolderProblem(const fs::path& folder) {
  const fs::path dir = folder.empty() ? fs::path(".") : folder;  // a bare file name's folder
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    return fmt::format("'{}' is an existing file, not a folder", dir.string());
  // A parent that is a file: create_directories would fail after the run.
  for (auto p = dir.parent_path(); !p.empty() && p != p.parent_path(); p = p.parent_path())
    if (fs::exists(p, ec) && !fs::is_directory(p, ec))
      return fmt::format("'{}' is inside '{}', an existing file", dir.string(), p.string());
  // A folder that cannot be made (a read-only or virtual file system such as /proc, no
  // permission): try to make its first missing component now and take it away again.
  fs::path missing;
  for (fs::path p = fs::absolute(dir, ec); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    missing = p;
    if (p == p.parent_path()) break;
  }
  if (missing.empty()) {
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
      return fmt::format("'{}' is not writable: {}", dir.string(), std::strerror(errno));
    return "";
  }
  if (::mkdir(missing.c_str(), 0755) != 0) {
    if (errno == EEXIST) return "";  // made meanwhile by another run
    return fmt::format("'{}' cannot be made ('{}': {})", dir.string(), missing.string(),
                       std::strerror(errno));
  }
  ::rmdir(missing.c_str());
  return "";
}

StreamFile::StreamFile(const fs::path& path) : path_(path) {
  errno = 0;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw ioError("cannot write", path);
  buf_.reserve(kBufferBytes);
}

StreamFile::~StreamFile() {
  if (fd_ >= 0) ::close(fd_);
}

StreamFile::StreamFile(StreamFile&& o) noexcept
    : path_(std::move(o.path_)), fd_(o.fd_), buf_(std::move(o.buf_)), offset_(o.offset_) {
  o.fd_ = -1;
}

StreamFile& StreamFile::operator=(StreamFile&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = o.fd_;
    buf_ = std::move(o.buf_);
    offset_ = o.offset_;
    o.fd_ = -1;
  }
  return *this;
}

void StreamFile::flush() {
  std::size_t done = 0;
  while (done < buf_.size()) {
    errno = 0;
    const ssize_t n = ::write(fd_, buf_.data() + done, buf_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::runtime_error e = ioError("error while writing", path_);
      const std::size_t nl = buf_.rfind('\n', done == 0 ? 0 : done - 1);
      const std::size_t keep = done == 0 || nl == std::string::npos ? 0 : nl + 1;
      if (::ftruncate(fd_, static_cast<off_t>(offset_ + keep)) == 0) offset_ += keep;
      throw e;
    }
    done += static_cast<std::size_t>(n);
  }
  offset_ += done;
  buf_.clear();  // keeps its capacity
}

void StreamFile::finish() {
  if (fd_ < 0) return;
  flush();
  errno = 0;
  if (::fsync(fd_) != 0) throw ioError("cannot sync to disk", path_);
  g_syncs.fetch_add(1, std::memory_order_relaxed);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw ioError("error while writing", path_);
}

void syncFolder(const fs::path& dir) { syncPath(dir, true); }

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace fssim
