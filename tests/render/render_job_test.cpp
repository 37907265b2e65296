// Render jobs on a recorded trajectory: stills named by time, a video of the span's frame count,
// times outside the recording rejected.
#include "fssim/render/render_job.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "render/render_fixture.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim {
namespace {

namespace fs = std::filesystem;

TEST(RenderJob, StillsAndVideoFromRecordedStates) {
  test::MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  const StateTable s = parseStateCsv(test::syntheticStatesCsv(21, 0.05), "s.csv");  // 0..1 s
  test::ScratchDir dir("job");
  RenderJobOptions opt = test::quietJob(dir);
  opt.ghost = &s;

  RenderRequest still;
  still.kind = RenderKind::Still;
  still.name = "snap";
  still.times = {1.0, 0.25};
  still.width = 96;
  still.height = 64;
  still.camera = CameraSpec::named("oblique");
  const RenderResult rs = runRenderRequest(*m, s, still, opt);
  EXPECT_EQ(rs.frames, 2);
  ASSERT_EQ(rs.files.size(), 2u);
  EXPECT_EQ(rs.files[0], dir.path() / "snap_t0.250.png");
  EXPECT_EQ(rs.files[1], dir.path() / "snap_t1.000.png");
  const Image a = readPng(rs.files[0]), b = readPng(rs.files[1]);
  EXPECT_EQ(a.width, 96);
  EXPECT_FALSE(a == b);  // the arm moved

  RenderRequest video;
  video.kind = RenderKind::Video;
  video.name = "clip";
  video.t_begin = 0.2;
  video.fps = 10.0;
  video.width = 64;
  video.height = 48;
  video.overlays.ghost = true;
  VideoOptions vo;
  vo.ffmpeg = "/nonexistent/ffmpeg";  // the PNG sequence: frames are countable files
  opt.video = vo;
  const RenderResult rv = runRenderRequest(*m, s, video, opt);
  EXPECT_EQ(rv.frames, 9);  // 0.2, 0.3, ..., 1.0
  EXPECT_THAT(rv.notice, ::testing::HasSubstr("ffmpeg not found"));
  ASSERT_EQ(rv.files.size(), 1u);
  EXPECT_EQ(std::distance(fs::directory_iterator(rv.files[0]), fs::directory_iterator()), 9);
}

// A 96x64 video over [t0, t1] from the oblique camera, without trails.
RenderRequest smallClip(double t0, double t1) {
  RenderRequest video;
  video.kind = RenderKind::Video;
  video.t_begin = t0;
  video.t_end = t1;
  video.width = 96;
  video.height = 64;
  video.camera = CameraSpec::named("oblique");
  video.overlays.base_trail = video.overlays.ee_trail = false;
  return video;
}

// A video that asks for the stills' look (video_samples = kRenderSamples: anti-aliased edges)
// has it: a frame is, byte for byte, the still at its time. (Videos could not multisample.)
TEST(RenderJob, VideoFramesAreDrawnLikeStills) {
  test::MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  const StateTable s = parseStateCsv(test::syntheticStatesCsv(7, 0.05), "s.csv");  // 0..0.3 s
  test::ScratchDir dir("job_aa");
  RenderJobOptions opt = test::quietJob(dir);
  opt.video.ffmpeg = "/nonexistent/ffmpeg";  // the PNG sequence: exact frames
  opt.video_samples = kRenderSamples;
  RenderRequest video = smallClip(0.2, 0.3);
  video.name = "clip";
  video.fps = 10.0;
  ASSERT_EQ(runRenderRequest(*m, s, video, opt).frames, 2);  // 0.2, 0.3
  RenderRequest still = video;
  still.kind = RenderKind::Still;
  still.name = "snap";
  still.times = {0.3};
  runRenderRequest(*m, s, still, opt);
  const Image frame = readPng(dir.path() / "clip_frames" / "frame_00001.png");
  EXPECT_TRUE(frame == readPng(dir.path() / stillFileName("snap", 0.3)));
}

// A scenario's video that asks for `samples: 4` is drawn like the stills without
// --video-samples (the job's default 0); without the key it keeps that default (no
// anti-aliasing: other pixels on the edges).
TEST(RenderJob, ScenarioVideosAskForMultisampling) {
  test::MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  const StateTable s = parseStateCsv(test::syntheticStatesCsv(7, 0.05), "s.csv");  // 0..0.3 s
  test::ScratchDir dir("job_samples");
  RenderJobOptions opt = test::quietJob(dir);
  opt.video.ffmpeg = "/nonexistent/ffmpeg";  // the PNG sequence: exact frames
  ASSERT_EQ(opt.video_samples, 0);
  RenderRequest video = smallClip(0.2, 0.3);
  video.fps = 10.0;  // frames at 0.2 and 0.3 s
  RenderRequest still = video;
  still.kind = RenderKind::Still;
  still.name = "snap";
  still.times = {0.3};
  runRenderRequest(*m, s, still, opt);
  const Image want = readPng(dir.path() / stillFileName("snap", 0.3));
  for (const int samples : {kRenderSamples, -1}) {
    video.samples = samples;
    video.name = samples < 0 ? "plain" : "aa";
    ASSERT_EQ(runRenderRequest(*m, s, video, opt).frames, 2);
    const Image frame = readPng(dir.path() / (video.name + "_frames") / "frame_00001.png");
    EXPECT_EQ(frame == want, samples == kRenderSamples) << "samples " << samples;
  }
}

TEST(RenderJob, RejectsTimesOutsideTheRecordingAndMissingGhost) {
  const test::TestModel m = test::nominalModel();
  const StateTable s = parseStateCsv(test::syntheticStatesCsv(11, 0.1), "s.csv");
  test::ScratchDir dir("job_bad");
  RenderJobOptions opt;
  opt.out_dir = dir.path();
  RenderRequest r;
  r.file = "scn.yaml";
  r.line = 7;
  r.kind = RenderKind::Still;
  r.name = "late";
  r.times = {2.0};
  try {
    runRenderRequest(*m, s, r, opt);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 7);
    EXPECT_THAT(e.what(), ::testing::HasSubstr("outside the recorded span"));
  }
  r.times = {0.5};
  r.overlays.ghost = true;
  EXPECT_THROW(runRenderRequest(*m, s, r, opt), InputError);
  r.overlays.ghost = false;
  r.camera = CameraSpec::named("side");
  EXPECT_THROW(runRenderRequest(*m, s, r, opt), InputError);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 0);
}

}  // namespace
}  // namespace fssim
