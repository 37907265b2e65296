#include "fssim/render/video_writer.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "fssim/util/atomic_file.hpp"

extern char** environ;

namespace fssim {

namespace fs = std::filesystem;

namespace {

// Pipe buffer asked for, so the renderer can run about a frame ahead of the encoder [bytes].
constexpr int kPipeBytes = 1 << 20;

bool isExecutable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

std::string tail(const std::string& s, std::size_t n) {
  return s.size() <= n ? s : "..." + s.substr(s.size() - n);
}

}  // namespace

fs::path VideoWriter::findFfmpeg(const VideoOptions& opt) {
  std::string prog = opt.ffmpeg;
  if (prog.empty()) {
    const char* env = std::getenv("FSSIM_FFMPEG");
    prog = env && *env ? env : "ffmpeg";
  }
  if (prog.find('/') != std::string::npos) return isExecutable(prog) ? fs::path(prog) : fs::path();
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const auto colon = dirs.find(':', start);
    const std::string dir = dirs.substr(start, colon == std::string::npos ? colon : colon - start);
    const fs::path cand = fs::path(dir.empty() ? "." : dir) / prog;
    if (isExecutable(cand)) return cand;
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return {};
}

// Raw RGB frames on stdin; H.264 in yuv420p (what browsers play) with the index up front
// (faststart); bit-exact flags so the same frames give the same file.
static std::vector<std::string> ffmpegArgs(const fs::path& ffmpeg, int width, int height,
                                           double fps, const VideoOptions& opt,
                                           const fs::path& out) {
  // clang-format off
  return {ffmpeg.string(), "-nostdin", "-hide_banner", "-loglevel", "error", "-y",
          "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", fmt::format("{}x{}", width, height),
          "-r", fmt::format("{}", fps), "-i", "-", "-an",
          "-c:v", "libx264", "-preset", opt.preset, "-crf", std::to_string(opt.crf),
          "-pix_fmt", "yuv420p", "-movflags", "+faststart",
          "-fflags", "+bitexact", "-flags:v", "+bitexact", "-map_metadata", "-1",
          "-f", "mp4", out.string()};
  // clang-format on
}

VideoWriter::VideoWriter(fs::path mp4_path, int width, int height, double fps, VideoOptions opt)
    : width_(width), height_(height), fps_(fps), opt_(std::move(opt)) {
  if (width <= 0 || height <= 0 || width % 2 || height % 2)
    throw std::invalid_argument(fmt::format(
        "video size {}x{}: width and height must be positive and even (yuv420p)", width, height));
  if (!(fps > 0) || !std::isfinite(fps))
    throw std::invalid_argument(fmt::format("video frame rate {} must be positive", fps));
  if (mp4_path.has_parent_path()) fs::create_directories(mp4_path.parent_path());
  const std::string pid = std::to_string(::getpid());

  const fs::path ffmpeg = findFfmpeg(opt_);
  if (ffmpeg.empty()) {
    // Fallback: numbered PNGs in a folder, written under a temporary name and renamed.
    png_sequence_ = true;
    output_ = mp4_path.parent_path() / (mp4_path.stem().string() + "_frames");
    tmp_ = output_;
    tmp_ += ".tmp." + pid;
    fs::remove_all(tmp_);
    fs::create_directories(tmp_);
    notice_ = fmt::format(
        "no video encoder: ffmpeg not found ({}); writing PNG frames to {}/ instead of {} "
        "(install the Debian package ffmpeg, or set FSSIM_FFMPEG to its path)",
        opt_.ffmpeg.empty() ? "looked for $FSSIM_FFMPEG and ffmpeg on the PATH" : opt_.ffmpeg,
        output_.string(), mp4_path.string());
    return;
  }

  output_ = mp4_path;
  tmp_ = mp4_path;
  tmp_ += ".tmp." + pid;
  log_ = mp4_path;
  log_ += ".ffmpeg-log." + pid;

  // A write to a pipe whose reader died must fail with EPIPE, not kill the process.
  ::signal(SIGPIPE, SIG_IGN);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::system_error(errno, std::generic_category(), "pipe for ffmpeg");
  ::fcntl(fds[1], F_SETPIPE_SZ, kPipeBytes);  // best effort

  std::vector<std::string> args = ffmpegArgs(ffmpeg, width, height, fps, opt_, tmp_);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[0]);
  if (rc != 0) {
    ::close(fds[1]);
    pid_ = -1;
    throw std::system_error(rc, std::generic_category(), "cannot start " + ffmpeg.string());
  }
  pipe_fd_ = fds[1];
}

VideoWriter::~VideoWriter() {
  if (!finished_) abandon();
}

void VideoWriter::abandon() {
  if (pipe_fd_ >= 0) {
    ::close(pipe_fd_);
    pipe_fd_ = -1;
  }
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  std::error_code ec;
  if (!tmp_.empty()) fs::remove_all(tmp_, ec);
  if (!log_.empty()) fs::remove(log_, ec);
  finished_ = true;
}

void VideoWriter::write(const Image& frame) {
  if (finished_) throw std::logic_error("VideoWriter::write after finish");
  if (frame.width != width_ || frame.height != height_)
    throw std::invalid_argument(fmt::format("video frame is {}x{}, the video is {}x{}", frame.width,
                                            frame.height, width_, height_));
  if (png_sequence_) {
    const fs::path p = tmp_ / fmt::format("frame_{:05d}.png", frames_);
    writeFileAtomic(p, encodePng(frame, opt_.png_compression));
    ++frames_;
    return;
  }
  const auto* data = reinterpret_cast<const char*>(frame.rgb.data());
  std::size_t left = frame.rgb.size();
  while (left > 0) {
    const ssize_t n = ::write(pipe_fd_, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      std::string log;
      try {
        ::close(pipe_fd_);
        pipe_fd_ = -1;
        int status = 0;
        ::waitpid(pid_, &status, 0);
        pid_ = -1;
        log = readFile(log_);
      } catch (...) {
      }
      abandon();
      throw std::runtime_error(
          fmt::format("ffmpeg stopped taking frames ({}): {}", std::strerror(err), tail(log, 600)));
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  ++frames_;
}

void VideoWriter::finish() {
  if (finished_) return;
  if (png_sequence_) {
    std::error_code ec;
    fs::remove_all(output_, ec);
    fs::rename(tmp_, output_);
    finished_ = true;
    return;
  }
  ::close(pipe_fd_);
  pipe_fd_ = -1;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string log;
    try {
      log = readFile(log_);
    } catch (...) {
    }
    abandon();
    throw std::runtime_error(
        fmt::format("ffmpeg failed to encode {} (status {}): {}", output_.string(),
                    WIFEXITED(status) ? WEXITSTATUS(status) : -1, tail(log, 600)));
  }
  std::error_code ec;
  fs::remove(log_, ec);
  fs::rename(tmp_, output_);
  finished_ = true;
}

}  // namespace fssim
