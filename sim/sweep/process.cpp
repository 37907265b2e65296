#include "fssim/sweep/process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace fssim::sweep {

namespace {

// Exit status of a child whose exec failed (as a shell does for "command not found").
constexpr int kExecFailed = 127;

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

void makePipe(int fds[2]) {
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
}

// In the child: exec argv, or report why not on fd 2 and exit.
[[noreturn]] void execChild(const std::vector<std::string>& argv) {
  std::vector<char*> a;
  for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
  a.push_back(nullptr);
  ::execvp(a[0], a.data());
  const std::string msg = fmt::format("cannot run {}: {}\n", argv[0], std::strerror(errno));
  [[maybe_unused]] const ssize_t n = ::write(2, msg.data(), msg.size());
  ::_exit(kExecFailed);
}

ProcessResult statusOf(int status) {
  ProcessResult r;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

int waitFor(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 0;
  return status;
}

}  // namespace

std::string ProcessResult::describe() const {
  if (!started) return "could not be started: " + err;
  if (signal) return fmt::format("killed by signal {} ({})", signal, ::strsignal(signal));
  return fmt::format("exit {}", exit_code);
}

ProcessResult runProcess(const std::vector<std::string>& argv, const std::filesystem::path& cwd,
                         const std::string& input) {
  int in[2], out[2], err[2];
  makePipe(in);
  makePipe(out);
  makePipe(err);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(in[0], 0);
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(kExecFailed);
    execChild(argv);
  }
  ::close(in[0]);
  ::close(out[1]);
  ::close(err[1]);
  // Feed stdin and drain stdout/stderr together so that no pipe fills up.
  ::signal(SIGPIPE, SIG_IGN);
  std::size_t fed = 0;
  int fin = in[1];
  if (input.empty()) closeFd(fin);
  ProcessResult r;
  int fds[2] = {out[0], err[0]};
  std::string* sinks[2] = {&r.out, &r.err};
  while (fds[0] >= 0 || fds[1] >= 0) {
    pollfd p[3];
    int np = 0;
    for (int k = 0; k < 2; ++k)
      if (fds[k] >= 0) p[np++] = {fds[k], POLLIN, 0};
    if (fin >= 0) p[np++] = {fin, POLLOUT, 0};
    if (::poll(p, static_cast<nfds_t>(np), -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int q = 0; q < np; ++q) {
      if (!p[q].revents) continue;
      if (p[q].fd == fin) {
        const ssize_t n = ::write(fin, input.data() + fed, input.size() - fed);
        if (n > 0) fed += static_cast<std::size_t>(n);
        if (n < 0 || fed == input.size()) closeFd(fin);
        continue;
      }
      const int k = p[q].fd == fds[0] ? 0 : 1;
      char buf[4096];
      const ssize_t n = ::read(fds[k], buf, sizeof buf);
      if (n > 0)
        sinks[k]->append(buf, static_cast<std::size_t>(n));
      else if (n == 0 || errno != EINTR)
        closeFd(fds[k]);
    }
  }
  closeFd(fin);
  const ProcessResult st = statusOf(waitFor(pid));
  r.exit_code = st.exit_code;
  r.signal = st.signal;
  if (r.exit_code == kExecFailed && r.err.rfind("cannot run ", 0) == 0) r.started = false;
  return r;
}

std::filesystem::path selfExecutable() { return std::filesystem::read_symlink("/proc/self/exe"); }

Child::Child(const std::vector<std::string>& argv, const std::filesystem::path& stderr_file) {
  int in[2], out[2];
  makePipe(in);
  makePipe(out);
  const int err = ::open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (err < 0) throw std::runtime_error(fmt::format("cannot write {}", stderr_file.string()));
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    ::dup2(in[0], 0);
    ::dup2(out[1], 1);
    ::dup2(err, 2);
    execChild(argv);
  }
  ::close(in[0]);
  ::close(out[1]);
  ::close(err);
  in_fd_ = in[1];
  out_fd_ = out[0];
  ::signal(SIGPIPE, SIG_IGN);  // a dead worker's stdin: send() returns false
}

Child::~Child() {
  closeFd(in_fd_);
  closeFd(out_fd_);
  if (!waited_ && pid_ > 0) {
    ::kill(pid_, SIGTERM);
    waitFor(pid_);
  }
}

bool Child::send(const std::string& line) {
  if (in_fd_ < 0) return false;
  const std::string s = line + "\n";
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(in_fd_, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

void Child::closeInput() { closeFd(in_fd_); }

bool Child::receive(std::vector<std::string>& lines) {
  if (out_fd_ < 0) return false;
  char buf[4096];
  const ssize_t n = ::read(out_fd_, buf, sizeof buf);
  if (n < 0 && errno == EINTR) return true;
  if (n <= 0) {
    closeFd(out_fd_);
    return false;
  }
  partial_.append(buf, static_cast<std::size_t>(n));
  std::size_t nl;
  while ((nl = partial_.find('\n')) != std::string::npos) {
    lines.push_back(partial_.substr(0, nl));
    partial_.erase(0, nl + 1);
  }
  return true;
}

ProcessResult Child::wait() {
  closeFd(in_fd_);
  waited_ = true;
  return statusOf(waitFor(pid_));
}

void Child::kill(int sig) const {
  if (pid_ > 0 && !waited_) ::kill(pid_, sig);
}

}  // namespace fssim::sweep
