// Render requests from YAML: defaults, cameras, strict validation with file/line/key.
#include "fssim/scenario/render_request.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fssim {
namespace {

using ::testing::HasSubstr;

RenderRequest parse(const std::string& yaml) {
  return parseRenderRequest(YAML::Load(yaml), YamlCtx{"scn.yaml", "render[0]"});
}

InputError parseError(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for: " << yaml;
  return InputError("", 0, "", "");
}

TEST(RenderRequest, StillWithDefaults) {
  const RenderRequest r = parse("{kind: still, times: [0, 2.5]}");
  EXPECT_EQ(r.kind, RenderKind::Still);
  EXPECT_THAT(r.times, ::testing::ElementsAre(0.0, 2.5));
  EXPECT_EQ(r.width, 640);
  EXPECT_EQ(r.height, 480);
  EXPECT_EQ(r.camera.name, "top");
  EXPECT_EQ(r.name, "still_top");
  EXPECT_TRUE(r.overlays.time);
  EXPECT_FALSE(r.overlays.ghost);
  EXPECT_EQ(parse("{kind: still, times: 3}").times.size(), 1u);
}

TEST(RenderRequest, VideoWithFreeCameraAndOverlays) {
  const RenderRequest r = parse(
      "kind: video\nname: maneuver\nspan: [1, 4]\nfps: 24\nwidth: 320\nheight: 240\n"
      "camera: {lookat: [0, 0, 0.3], distance: 2.5, azimuth_deg: 30, elevation_deg: -20}\n"
      "overlays: {time: false, ghost: true}\n");
  EXPECT_EQ(r.kind, RenderKind::Video);
  EXPECT_EQ(r.name, "maneuver");
  EXPECT_DOUBLE_EQ(r.t_begin, 1.0);
  EXPECT_DOUBLE_EQ(r.t_end, 4.0);
  EXPECT_TRUE(r.camera.isFree());
  EXPECT_DOUBLE_EQ(r.camera.distance, 2.5);
  EXPECT_DOUBLE_EQ(r.camera.elevation_deg, -20.0);
  EXPECT_FALSE(r.overlays.time);
  EXPECT_TRUE(r.overlays.ghost);
  EXPECT_TRUE(r.overlays.base_trail);
  // 3 s at 24 frames/s: frames at 1, 1 + 1/24, ..., 4.
  EXPECT_EQ(r.frameCount(r.t_end), 73);
}

TEST(RenderRequest, StrictValidation) {
  EXPECT_THAT(parseError("{kind: still, times: [1], camra: top}").what(),
              HasSubstr("did you mean 'camera'"));
  EXPECT_EQ(parseError("{kind: still}").key(), "render[0]");
  EXPECT_EQ(parseError("{kind: stil, times: 1}").key(), "render[0].kind");
  EXPECT_EQ(parseError("{kind: still, times: [-1]}").key(), "render[0].times[0]");
  EXPECT_EQ(parseError("{kind: still, times: 1, fps: 30}").key(), "render[0].fps");
  EXPECT_EQ(parseError("{kind: video, times: [1]}").key(), "render[0].times");
  EXPECT_EQ(parseError("{kind: video, width: 321}").key(), "render[0].width");
  EXPECT_EQ(parseError("{kind: video, span: [3, 2]}").key(), "render[0].span");
  EXPECT_EQ(parseError("{kind: video, fps: 1000}").key(), "render[0].fps");
  EXPECT_EQ(parseError("{kind: still, times: 1, height: 8}").key(), "render[0].height");
  EXPECT_EQ(parseError("{kind: still, times: 1, name: ../x}").key(), "render[0].name");
  EXPECT_EQ(parseError("{kind: still, times: 1, camera: {distance: 2}}").key(), "render[0].camera");
  const InputError e = parseError("kind: still\ntimes: 1\noverlays: {trail: true}\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.file(), "scn.yaml");
}

// A video's multisampling (`samples`): 0..16, videos only; without the key, the job's default.
TEST(RenderRequest, VideoSamples) {
  EXPECT_EQ(parse("{kind: video, samples: 4}").samples, 4);
  EXPECT_EQ(parse("{kind: video}").samples, -1);
  EXPECT_EQ(parseError("{kind: video, samples: 17}").key(), "render[0].samples");
  EXPECT_EQ(parseError("{kind: video, samples: -1}").key(), "render[0].samples");
  EXPECT_EQ(parseError("{kind: still, times: 1, samples: 4}").key(), "render[0].samples");
  EXPECT_EQ(parseError("{kind: sheet, samples: 4}").key(), "render[0].samples");
}

TEST(RenderRequest, ListOfRequests) {
  const auto v = parseRenderRequests(YAML::Load("[{kind: still, times: 0}, {kind: video}]"),
                                     YamlCtx{"scn.yaml", "render"});
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[1].name, "video_top");
  EXPECT_LT(v[1].t_end, 0.0);  // whole run
}

// Two requests of one name that write a file of the same name (an auto still's end time is only
// known after the run; fixed-time stills at one millisecond): refused at the second one's name,
// naming the first.
TEST(RenderRequest, TwoRequestsOfOneNameAreRefused) {
  const char* lists[] = {
      "[{kind: still, times: auto, camera: top, name: a},\n {kind: still, times: [14], name: a}]",
      "[{kind: still, times: [1, 2], camera: top},\n {kind: still, times: [2.0004], camera: top}]",
      "[{kind: still, times: [1], camera: top},\n {kind: sheet, camera: top, name: still_top}]",
      "[{kind: video, name: v},\n {kind: video, camera: oblique, name: v}]"};
  for (const char* y : lists) {
    try {
      parseRenderRequests(YAML::Load(y), YamlCtx{"scn.yaml", "render"});
      ADD_FAILURE() << "no InputError for " << y;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), "render[1].name") << e.what();
      EXPECT_EQ(e.line(), 2) << e.what();
      EXPECT_THAT(std::string(e.what()), HasSubstr("render[0] (line 1)")) << e.what();
    }
  }
  // Distinct names (the default ones differ by kind and camera) are fine.
  const auto v = parseRenderRequests(YAML::Load("[{kind: still, times: [1], camera: top}, "
                                                "{kind: still, times: [2], camera: oblique}, "
                                                "{kind: sheet}]"),
                                     YamlCtx{"scn.yaml", "render"});
  EXPECT_EQ(v.size(), 3u);
  // Stills of one name at times of different milliseconds write different files
  // (NAME_tS.mmm.png): two unnamed stills of one camera are fine (they were refused).
  const auto w = parseRenderRequests(
      YAML::Load("[{kind: still, times: [1], camera: top}, {kind: still, times: [2, 3.5], "
                 "camera: top, width: 320, height: 240}]"),
      YamlCtx{"scn.yaml", "render"});
  EXPECT_EQ(w.size(), 2u);
}

}  // namespace
}  // namespace fssim
