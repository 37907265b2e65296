// VideoWriter: an MP4 with the expected frame count and duration (probed with ffprobe), the
// PNG-sequence fallback without an encoder, nothing left behind when abandoned.
#include "fssim/render/video_writer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "fssim/util/atomic_file.hpp"
#include "render/render_fixture.hpp"

namespace fssim {
namespace {

namespace fs = std::filesystem;

// ffprobe prints the duration with microsecond resolution [s].
constexpr double kDurationTol = 1e-3;

// A frame whose colour depends on its index, so the encoder sees motion.
Image testFrame(int w, int h, int k) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto* p = img.pixel(x, y);
      p[0] = static_cast<std::uint8_t>((x * 4 + k * 9) & 0xff);
      p[1] = static_cast<std::uint8_t>((y * 4) & 0xff);
      p[2] = static_cast<std::uint8_t>((k * 23) & 0xff);
    }
  return img;
}

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[256];
  while (std::fgets(buf, sizeof(buf), p)) out += buf;
  ::pclose(p);
  return out;
}

TEST(VideoWriter, Mp4HasExpectedFramesAndDuration) {
  if (VideoWriter::findFfmpeg({}).empty()) GTEST_SKIP() << "ffmpeg not installed";
  test::ScratchDir dir("video");
  const fs::path mp4 = dir.path() / "clip.mp4";
  const int n = 25;
  const double fps = 10.0;
  {
    VideoWriter w(mp4, 64, 48, fps);
    EXPECT_FALSE(w.isPngSequence());
    for (int k = 0; k < n; ++k) w.write(testFrame(64, 48, k));
    EXPECT_FALSE(fs::exists(mp4)) << "the MP4 must appear only on finish()";
    w.finish();
    EXPECT_EQ(w.framesWritten(), n);
  }
  ASSERT_TRUE(fs::exists(mp4));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1)
      << "temporary files left behind";
  const std::string probe =
      run("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
          "stream=codec_name,pix_fmt,width,height,nb_read_frames,duration -of "
          "default=noprint_wrappers=1 '" +
          mp4.string() + "'");
  EXPECT_THAT(probe, ::testing::HasSubstr("codec_name=h264"));
  EXPECT_THAT(probe, ::testing::HasSubstr("pix_fmt=yuv420p"));
  EXPECT_THAT(probe, ::testing::HasSubstr("width=64"));
  EXPECT_THAT(probe, ::testing::HasSubstr("height=48"));
  EXPECT_THAT(probe, ::testing::HasSubstr("nb_read_frames=25"));
  const auto at = probe.find("duration=");
  ASSERT_NE(at, std::string::npos) << probe;
  EXPECT_NEAR(std::stod(probe.substr(at + 9)), n / fps, kDurationTol);
}

TEST(VideoWriter, SameFramesGiveTheSameFile) {
  if (VideoWriter::findFfmpeg({}).empty()) GTEST_SKIP() << "ffmpeg not installed";
  test::ScratchDir dir("video_det");
  std::string bytes[2];
  for (int run = 0; run < 2; ++run) {
    const fs::path mp4 = dir.path() / ("clip" + std::to_string(run) + ".mp4");
    VideoWriter w(mp4, 32, 32, 5.0);
    for (int k = 0; k < 6; ++k) w.write(testFrame(32, 32, k));
    w.finish();
    bytes[run] = readFile(mp4);
  }
  EXPECT_FALSE(bytes[0].empty());
  EXPECT_TRUE(bytes[0] == bytes[1]);
}

TEST(VideoWriter, FallsBackToPngSequenceWithANotice) {
  test::ScratchDir dir("video_png");
  VideoOptions opt;
  opt.ffmpeg = "/nonexistent/ffmpeg";
  VideoWriter w(dir.path() / "clip.mp4", 16, 16, 30.0, opt);
  EXPECT_TRUE(w.isPngSequence());
  EXPECT_THAT(w.notice(), ::testing::HasSubstr("ffmpeg not found"));
  EXPECT_THAT(w.notice(), ::testing::HasSubstr("clip_frames"));
  for (int k = 0; k < 3; ++k) w.write(testFrame(16, 16, k));
  EXPECT_FALSE(fs::exists(dir.path() / "clip_frames"));
  w.finish();
  EXPECT_EQ(w.output(), dir.path() / "clip_frames");
  for (int k = 0; k < 3; ++k) {
    const fs::path p = dir.path() / "clip_frames" / ("frame_0000" + std::to_string(k) + ".png");
    ASSERT_TRUE(fs::exists(p)) << p;
    EXPECT_TRUE(readPng(p) == testFrame(16, 16, k));
  }
}

TEST(VideoWriter, AbandonedVideoLeavesNothing) {
  test::ScratchDir dir("video_abandon");
  {
    VideoWriter w(dir.path() / "clip.mp4", 16, 16, 30.0);
    w.write(testFrame(16, 16, 0));
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 0);
}

TEST(VideoWriter, RejectsOddSizesAndWrongFrames) {
  test::ScratchDir dir("video_bad");
  EXPECT_THROW(VideoWriter(dir.path() / "a.mp4", 15, 16, 30.0), std::invalid_argument);
  EXPECT_THROW(VideoWriter(dir.path() / "a.mp4", 16, 16, 0.0), std::invalid_argument);
  VideoWriter w(dir.path() / "b.mp4", 16, 16, 30.0);
  EXPECT_THROW(w.write(testFrame(32, 16, 0)), std::invalid_argument);
}

TEST(Png, RoundTripIsExactAndAtomic) {
  test::ScratchDir dir("png");
  const Image img = testFrame(37, 21, 3);
  const fs::path p = dir.path() / "sub" / "x.png";
  writePng(p, img);
  EXPECT_TRUE(readPng(p) == img);
  EXPECT_EQ(std::distance(fs::directory_iterator(p.parent_path()), fs::directory_iterator()), 1);
  EXPECT_THROW(readPng(dir.path() / "missing.png"), std::runtime_error);
}

}  // namespace
}  // namespace fssim
