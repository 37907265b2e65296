#pragma once
/// @file video_writer.hpp
/// @brief Videos from rendered frames: H.264 MP4 in yuv420p (plays in browsers), encoded by the
/// ffmpeg program fed raw RGB through a pipe, into a temporary file renamed on success. Without
/// ffmpeg, a PNG sequence in a folder, with a notice saying so.

#include <sys/types.h>

#include <filesystem>
#include <string>

#include "fssim/render/image.hpp"

namespace fssim {

struct VideoOptions {
  /// The encoder program. Empty: $FSSIM_FFMPEG if set, else `ffmpeg` on the PATH.
  std::string ffmpeg;
  int crf = 20;                     ///< x264 constant rate factor (lower = better, larger)
  std::string preset = "veryfast";  ///< x264 preset
  int png_compression = 3;          ///< zlib level of the PNG-sequence fallback
};

/// Writes one video. Frames must all have the size given at construction (even width and
/// height: yuv420p halves the chroma). finish() makes the result appear; destroying the writer
/// without finish() leaves nothing behind.
class VideoWriter {
 public:
  /// `mp4_path` is the MP4 to make; the fallback writes `<stem>_frames/frame_00000.png`... beside
  /// it. Throws std::invalid_argument for bad sizes/fps, std::runtime_error when ffmpeg cannot
  /// be started.
  VideoWriter(std::filesystem::path mp4_path, int width, int height, double fps,
              VideoOptions opt = {});
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame (blocks while the encoder is behind).
  void write(const Image& frame);
  /// Ends the stream, waits for the encoder and renames the result into place. Throws
  /// std::runtime_error with ffmpeg's message when encoding failed.
  void finish();

  /// True when frames go to a PNG sequence because no encoder was found.
  bool isPngSequence() const { return png_sequence_; }
  /// The MP4 file, or the PNG folder of the fallback.
  const std::filesystem::path& output() const { return output_; }
  /// Empty, or a message for the user (why the PNG fallback is used).
  const std::string& notice() const { return notice_; }
  int framesWritten() const { return frames_; }

  /// The ffmpeg program `opt` selects, or empty when there is none.
  static std::filesystem::path findFfmpeg(const VideoOptions& opt);

 private:
  void abandon();
  std::filesystem::path output_;
  std::filesystem::path tmp_;  ///< temporary MP4 or PNG folder
  std::filesystem::path log_;  ///< ffmpeg's stderr
  int width_, height_;
  double fps_;
  VideoOptions opt_;
  bool png_sequence_ = false;
  bool finished_ = false;
  std::string notice_;
  int frames_ = 0;
  int pipe_fd_ = -1;
  pid_t pid_ = -1;
};

}  // namespace fssim
