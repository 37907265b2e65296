#pragma once
// Paths and helpers shared by the tests: the source tree, the fssim binary, temporary folders,
// and running the CLI with its exit code and output captured (runFssim: only in test_cli, the one
// test executable that is given FSSIM_BINARY and depends on the fssim target).

#include <sys/wait.h>

#include <cstdlib>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace fssim::test {

inline std::filesystem::path sourceDir() { return FSSIM_SOURCE_DIR; }

/// Test programs find the shipped models and scenarios through the documented data-folder
/// variable (fssim/util/data_paths.hpp), as an installed fssim would; set before main().
inline const bool kDataDirSet = (::setenv("FSSIM_DATA_DIR", FSSIM_SOURCE_DIR, 0), true);
inline std::filesystem::path modelPath(const std::string& name) {
  return sourceDir() / "models" / name;
}

/// A fresh temporary folder, removed when the object goes.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("fssim_" + tag + "_" + std::to_string(rd()) + std::to_string(::getpid()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& f) const { return path_ / f; }

 private:
  std::filesystem::path path_;
};

inline void writeText(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}
inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

#ifdef FSSIM_BINARY
struct CliResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs the fssim binary with `args` (a shell-quoted string), from the source folder; `env`
/// (e.g. "FSSIM_STATS=1") is put before the command.
inline CliResult runFssim(const std::string& args, const std::string& env = "") {
  const std::string cmd = "cd '" + sourceDir().string() + "' && " + env + " '" +
                          std::string(FSSIM_BINARY) + "' " + args + " 2>&1";
  CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}
#endif  // FSSIM_BINARY

}  // namespace fssim::test
