#pragma once
/// @file process.hpp
/// @brief Child processes without a shell (fork + execvp): running a tool and capturing its
/// output (sbatch, squeue, gnuplot), and the long-lived workers of the local engine, fed case
/// numbers on stdin and answering on stdout.

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace fssim::sweep {

/// How a child ended.
struct ProcessResult {
  int exit_code = -1;  ///< exit status, or -1 when it did not exit normally
  int signal = 0;      ///< the signal that ended it, or 0
  std::string out, err;
  bool started = true;  ///< false when the program could not be run (not found)
  bool ok() const { return started && exit_code == 0; }
  /// "exit 3", "killed by signal 9 (Killed)", "could not be started: ...".
  std::string describe() const;
};

/// Runs `argv` (looked up in PATH) in `cwd` (empty: ours) with `input` on its stdin, waits,
/// and returns its stdout and stderr.
ProcessResult runProcess(const std::vector<std::string>& argv,
                         const std::filesystem::path& cwd = {}, const std::string& input = {});

/// This program's own executable (/proc/self/exe).
std::filesystem::path selfExecutable();

/// A child whose stdin and stdout are pipes to us; its stderr is appended to a file.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::filesystem::path& stderr_file);
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  /// Writes a line to its stdin; false when the pipe is closed (the child died).
  bool send(const std::string& line);
  /// Closes its stdin (it sees end of file).
  void closeInput();
  /// Reads what is available on its stdout (call when poll says readable); appends complete
  /// lines to `lines`; false at end of file.
  bool receive(std::vector<std::string>& lines);
  int outputFd() const { return out_fd_; }
  pid_t pid() const { return pid_; }
  /// Waits for it to end.
  ProcessResult wait();
  /// Sends it `sig`.
  void kill(int sig) const;

 private:
  pid_t pid_ = -1;
  int in_fd_ = -1, out_fd_ = -1;
  std::string partial_;
  bool waited_ = false;
};

}  // namespace fssim::sweep
