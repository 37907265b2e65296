#pragma once
/// @file atomic_file.hpp
/// @brief Writing result files so that a reader never sees a half-written file and a failed
/// run loses nothing that was there before: write to a temporary file beside the target, then
/// rename it over the target.
///
/// Power-loss safe as well as crash safe: the temporary file's data is fsync'ed before the
/// rename, and the folder (and any folder these calls created) after it, so that after a power
/// cut the target is either the old file or the whole new one, never an empty or partial file
/// under the new name. Every writer takes this path: the cost is a few milliseconds per file
/// set on a local disk (bench/atomic_file.cpp; docs/SWEEPS.md gives the figure for case
/// records), small beside the runs that produce the files.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace fssim {

/// Writes `contents` to `path` atomically (temporary file + rename). Creates parent folders.
void writeFileAtomic(const std::filesystem::path& path, const std::string& contents);

/// Streams into a temporary file through `fill`, then renames it to `path`. If `fill` throws,
/// the temporary file is removed and `path` is left as it was.
void writeFileAtomic(const std::filesystem::path& path,
                     const std::function<void(std::ostream&)>& fill);

/// One file of a set written together: its name inside the folder and its contents.
struct NamedText {
  std::string name;
  std::string text;
};

/// Replaces a set of files in `dir` as a whole: every file is first written to a temporary
/// file beside its target (a failure there removes them and leaves `dir` as it was); then the
/// files of `stale` not in `files` (members of the set an older run wrote, e.g. a CSV this run
/// does not write) are removed, and the temporaries renamed into place in order, so the LAST
/// file (a run's summary.json) appears only once everything before it is in place. A reader
/// that finds the last file finds the whole set it belongs to. Creates `dir`. Returns the paths.
std::vector<std::filesystem::path> writeFileSetAtomic(const std::filesystem::path& dir,
                                                      const std::vector<NamedText>& files,
                                                      const std::vector<std::string>& stale = {});

/// Why `dir` cannot become an output folder ("'x' is an existing file, not a folder", "'x' is
/// inside 'p', an existing file", "'x' cannot be made ('m': Permission denied)"), "" if it can:
/// checked before a run, so that a run is never lost to a folder its writer cannot create. The
/// folder's first missing component is made and removed again (mkdir/rmdir) to learn that.
std::string outputFolderProblem(const std::filesystem::path& dir);
/// A file written as it goes (the live twin's recording, record_stream.hpp): opened (created or
/// truncated) at once, rows appended to buffer(), written out by flush() (write(2): once in
/// the kernel, a killed process loses nothing of it), fsync'ed and closed by finish(). The
/// buffer's capacity is reserved up front (kBufferBytes) and the owner flushes when it holds
/// kFlushBytes (flushIfFull), so appending rows allocates nothing. Errors are
/// std::runtime_error "error while writing FILE: REASON" (the errno text, e.g. "No space left
/// on device").
class StreamFile {
 public:
  static constexpr std::size_t kFlushBytes = std::size_t{64} << 10;
  static constexpr std::size_t kBufferBytes = std::size_t{1} << 20;

  StreamFile() = default;
  /// Creates or truncates `path` (its folder must exist); throws naming it when it cannot.
  explicit StreamFile(const std::filesystem::path& path);
  ~StreamFile();
  StreamFile(StreamFile&& o) noexcept;
  StreamFile& operator=(StreamFile&& o) noexcept;
  StreamFile(const StreamFile&) = delete;
  StreamFile& operator=(const StreamFile&) = delete;

  std::string& buffer() { return buf_; }
  const std::filesystem::path& path() const { return path_; }
  void flushIfFull() {
    if (buf_.size() >= kFlushBytes) flush();
  }
  /// Writes the buffer out (all of it, or throws; then the file is cut back to its last whole
  /// line, so it never ends inside a row).
  void flush();
  /// flush, fsync, close.
  void finish();

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::string buf_;
  std::uint64_t offset_ = 0;  ///< bytes written so far
};

/// fsync of the folder `dir` (its entries: a file created, renamed or removed); throws naming it.
void syncFolder(const std::filesystem::path& dir);

/// fsync calls the writers above have made in this process (files and folders; for tests).
std::uint64_t atomicFileSyncs();

/// Reads a whole file; throws std::runtime_error naming it when it cannot be read.
std::string readFile(const std::filesystem::path& path);

}  // namespace fssim
