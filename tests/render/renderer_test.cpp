// Renderer: size, non-blank output, the base where the camera projection puts it, determinism,
// trails and the ghost.
#include "fssim/render/renderer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "render/render_fixture.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim {
namespace {

using test::MujocoWarningGuard;

// Centroid of the base's silhouette vs the projection of its centre [px]: perspective shows a
// sliver of the box's sides, which moves the centroid by about a pixel at this size.
constexpr double kProjectionTolPx = 3.0;
// A blank image has (near) zero spread of its grey levels; a scene has tens of levels.
constexpr double kMinGreyStdDev = 10.0;
// A trail's end pixel vs the projection of its end point: the line's half width and rounding.
constexpr int kEndTolPx = 2;

double greyStdDev(const Image& img) {
  double sum = 0, sum2 = 0;
  const double n = static_cast<double>(img.width) * img.height;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const auto* p = img.pixel(x, y);
      const double g = (p[0] + p[1] + p[2]) / 3.0;
      sum += g;
      sum2 += g * g;
    }
  }
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sum2 / n - mean * mean));
}

// Pixel (column, row from the top) of world point p_I seen by model camera `cam`, from the
// camera pose in `d` and the model's fovy: pinhole looking along the camera's -z, y up.
Eigen::Vector2d project(const mjModel* m, const mjData* d, int cam, const Eigen::Vector3d& p_I,
                        int width, int height) {
  const Eigen::Vector3d c(d->cam_xpos + 3 * cam);
  Eigen::Matrix3d R_IC;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R_IC(i, j) = d->cam_xmat[9 * cam + 3 * i + j];
  const Eigen::Vector3d p_C = R_IC.transpose() * (p_I - c);
  const double f = 0.5 * height / std::tan(0.5 * m->cam_fovy[cam] * M_PI / 180.0);
  return {0.5 * width + f * p_C.x() / -p_C.z(), 0.5 * height - f * p_C.y() / -p_C.z()};
}

// Places the ideal-bearing base at (x, y, yaw) with the arm at zero and runs mj_forward.
void placeBase(const mjModel* m, mjData* d, double x, double y, double yaw) {
  mj_resetData(m, d);
  d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "base_x")]] = x;
  d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "base_y")]] = y;
  d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "base_yaw")]] = yaw;
  mj_forward(m, d);
}

TEST(Renderer, StillHasRequestedSizeAndIsNotBlank) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  MjDataPtr d(mj_makeData(m.get()));
  placeBase(m.get(), d.get(), 0.0, 0.0, 0.0);
  RenderOptions opt;
  opt.width = 160;
  opt.height = 120;
  opt.camera = CameraSpec::named("oblique");
  Renderer r(*m, opt);
  const Image img = r.renderFrame(d.get(), FrameOverlay{});
  EXPECT_EQ(img.width, 160);
  EXPECT_EQ(img.height, 120);
  ASSERT_EQ(img.rgb.size(), 160u * 120u * 3u);
  EXPECT_GT(greyStdDev(img), kMinGreyStdDev);
  test::expectNoMujocoWarnings(d.get());
}

// The base's silhouette (segmentation pixels of its top deck, base_deck_top, centred over the
// CoM) is centred where the camera projection of the deck's centre says, for the fixed top camera and the tracking camera.
TEST(Renderer, BaseAppearsAtItsProjectedPosition) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  MjDataPtr d(mj_makeData(m.get()));
  const int W = 320, H = 240;
  const int box = mj_name2id(m.get(), mjOBJ_GEOM, "base_deck_top");
  const int base = mj_name2id(m.get(), mjOBJ_BODY, "base");
  ASSERT_GE(box, 0);
  for (const char* cam_name : {"top", "track"}) {
    SCOPED_TRACE(cam_name);
    const int cam = mj_name2id(m.get(), mjOBJ_CAMERA, cam_name);
    ASSERT_GE(cam, 0);
    RenderOptions opt;
    opt.width = W;
    opt.height = H;
    opt.camera = CameraSpec::named(cam_name);
    opt.segmentation = true;
    Renderer r(*m, opt);
    placeBase(m.get(), d.get(), 0.7, -0.45, 0.4);
    const Image img = r.renderFrame(d.get(), FrameOverlay{});
    const int seg = r.segmentOfGeom(box);
    ASSERT_GE(seg, 0);
    double su = 0, sv = 0;
    long count = 0;
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        if (Renderer::segmentId(img.pixel(x, y)) == seg) {
          su += x + 0.5;
          sv += y + 0.5;
          ++count;
        }
      }
    }
    ASSERT_GT(count, 50) << "base not visible";
    const Eigen::Vector3d p_I(d->geom_xpos + 3 * box);  // the deck's centre, on the base
    EXPECT_LT((Eigen::Vector2d(p_I.x(), p_I.y()) - Eigen::Vector2d(d->xpos[3 * base],
                                                                    d->xpos[3 * base + 1]))
                  .norm(),
              1e-9);  // over the CoM
    const Eigen::Vector2d uv = project(m.get(), d.get(), cam, p_I, W, H);
    EXPECT_NEAR(su / count, uv.x(), kProjectionTolPx);
    EXPECT_NEAR(sv / count, uv.y(), kProjectionTolPx);
  }
}

// Same state, same pixels: twice with one renderer, once with a second one, and once more with
// the first after the second was made (each renders into its own framebuffer), with the
// model's multisampling and with 4 samples (what stills use).
FrameOverlay timeOverlay(double t) {
  FrameOverlay o;
  o.time = t;
  return o;
}

TEST(Renderer, SameStateGivesSamePixels) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  MjDataPtr d(mj_makeData(m.get()));
  placeBase(m.get(), d.get(), 0.3, 0.2, -0.5);
  for (int samples : {-1, 4}) {
    SCOPED_TRACE(samples);
    RenderOptions opt;
    opt.width = 128;
    opt.height = 96;
    opt.camera = CameraSpec::named("oblique");
    opt.samples = samples;
    Renderer r(*m, opt);
    r.recordTrail(d.get());
    const Image a = r.renderFrame(d.get(), timeOverlay(1.5));
    const Image b = r.renderFrame(d.get(), timeOverlay(1.5));
    Renderer r2(*m, opt);
    r2.recordTrail(d.get());
    const Image c = r2.renderFrame(d.get(), timeOverlay(1.5));
    const Image e = r.renderFrame(d.get(), timeOverlay(1.5));
    EXPECT_TRUE(a == b);
    EXPECT_TRUE(a == c);
    EXPECT_TRUE(a == e);
  }
}

// -1 takes the model's offsamples, an explicit count replaces it (and changes edge pixels),
// segmentation never multisamples, and counts outside -1..16 are refused.
TEST(Renderer, MultisamplingFollowsTheOptions) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  MjDataPtr d(mj_makeData(m.get()));
  placeBase(m.get(), d.get(), 0.3, 0.2, -0.5);
  RenderOptions opt;
  opt.width = 128;
  opt.height = 96;
  opt.camera = CameraSpec::named("oblique");
  Renderer model_default(*m, opt);
  EXPECT_EQ(model_default.samples(), m->vis.quality.offsamples);
  opt.samples = 4;
  Renderer four(*m, opt);
  EXPECT_EQ(four.samples(), 4);
  EXPECT_FALSE(model_default.renderFrame(d.get(), FrameOverlay{}) ==
               four.renderFrame(d.get(), FrameOverlay{}));
  opt.segmentation = true;
  EXPECT_EQ(Renderer(*m, opt).samples(), 0);
  opt.segmentation = false;
  for (int bad : {-2, 17}) {
    opt.samples = bad;
    EXPECT_THROW(Renderer(*m, opt), std::invalid_argument) << bad;
  }
}

// Counts pixels that differ between two images of the same size.
long differingPixels(const Image& a, const Image& b) {
  long n = 0;
  for (std::size_t i = 0; i < a.rgb.size(); i += 3) {
    if (a.rgb[i] != b.rgb[i] || a.rgb[i + 1] != b.rgb[i + 1] || a.rgb[i + 2] != b.rgb[i + 2]) ++n;
  }
  return n;
}

TEST(Renderer, TrailsFollowTheBaseAndEndEffector) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  MjDataPtr d(mj_makeData(m.get()));
  RenderOptions opt;
  opt.width = 160;
  opt.height = 120;
  opt.camera = CameraSpec::named("top");
  opt.overlays.time = false;
  opt.trail_capacity = 16;
  opt.trail_min_step = 0.01;
  Renderer r(*m, opt);
  ASSERT_EQ(r.numEeTrails(), 1);
  // The base moves 1 m along x in 100 steps of 1 cm (min step 1 cm): the capacity of 16 points
  // is reached several times, and decimation keeps the trail between half and full capacity.
  for (int i = 0; i <= 100; ++i) {
    placeBase(m.get(), d.get(), -0.5 + 0.01 * i, 0.0, 0.0);
    r.recordTrail(d.get());
  }
  EXPECT_GE(r.baseTrailSize(), 8);
  EXPECT_LE(r.baseTrailSize(), 16);
  EXPECT_GE(r.eeTrailSize(0), 8);
  const Image with = r.renderFrame(d.get(), FrameOverlay{});
  r.clearTrails();
  EXPECT_EQ(r.baseTrailSize(), 0);
  const Image without = r.renderFrame(d.get(), FrameOverlay{});
  // A 1 m line of >= 2 px on a ~27 px/m image (top view of a 4 m table at 120 px): >= 40 px.
  EXPECT_GT(differingPixels(with, without), 40);
}

// 8-connected regions of the pixels that differ between two images of the same size.
int differingRegions(const Image& a, const Image& b) {
  const int W = a.width, H = a.height;
  std::vector<char> todo(static_cast<std::size_t>(W) * H, 0);
  for (int i = 0; i < W * H; ++i) {
    const std::size_t k = 3 * static_cast<std::size_t>(i);
    todo[i] = a.rgb[k] != b.rgb[k] || a.rgb[k + 1] != b.rgb[k + 1] || a.rgb[k + 2] != b.rgb[k + 2];
  }
  int regions = 0;
  std::vector<int> stack;
  for (int i = 0; i < W * H; ++i) {
    if (!todo[i]) continue;
    ++regions;
    todo[i] = 0;
    stack.assign(1, i);
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = p % W + dx, y = p / W + dy;
          if (x < 0 || x >= W || y < 0 || y >= H || !todo[y * W + x]) continue;
          todo[y * W + x] = 0;
          stack.push_back(y * W + x);
        }
      }
    }
  }
  return regions;
}

// A gently curving base trail on the table is one unbroken line, also in a multisampled buffer
// seen at a slant (the oblique camera): the pixels it changes form one connected region that
// reaches both of its ends. (Multisampled line strips of short segments that turn a little at
// each point used to come out dashed.)
TEST(Renderer, BaseTrailIsUnbrokenWhenMultisampled) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  MjDataPtr d(mj_makeData(m.get()));
  const int W = 320, H = 240;
  for (int samples : {0, 4}) {
    SCOPED_TRACE(samples);
    RenderOptions opt;
    opt.width = W;
    opt.height = H;
    opt.camera = CameraSpec::named("oblique");
    opt.overlays.time = false;
    opt.overlays.ee_trail = false;
    opt.samples = samples;
    Renderer r(*m, opt);
    // The base goes 1.2 m along x in 0.6-mm samples (the trail keeps one point per 4 mm)
    // swinging 0.15 m in y, then is put far away, so that nothing hides the trail.
    constexpr double kX0 = -1.4, kX1 = -0.2, kStep = 0.0006;
    const auto y_of = [&](double x) { return -0.6 + 0.15 * std::sin(2 * M_PI * (x - kX0) / 1.2); };
    for (double x = kX0; x <= kX1 + 1e-9; x += kStep) {
      placeBase(m.get(), d.get(), x, y_of(x), 0.0);
      r.recordTrail(d.get());
    }
    placeBase(m.get(), d.get(), 0.8, 0.6, 0.0);
    const Image with = r.renderFrame(d.get(), FrameOverlay{});
    r.clearTrails();
    const Image without = r.renderFrame(d.get(), FrameOverlay{});
    EXPECT_EQ(differingRegions(with, without), 1);
    // Both ends are drawn: the pixel at each projected end point, or a neighbour, changed.
    const int cam = mj_name2id(m.get(), mjOBJ_CAMERA, "oblique");
    for (double x : {kX0, kX1}) {
      const Eigen::Vector2d uv =
          project(m.get(), d.get(), cam, Eigen::Vector3d(x, y_of(x), 0.01), W, H);
      bool changed = false;
      for (int dy = -kEndTolPx; dy <= kEndTolPx; ++dy) {
        for (int dx = -kEndTolPx; dx <= kEndTolPx; ++dx) {
          const int u = static_cast<int>(uv.x()) + dx, v = static_cast<int>(uv.y()) + dy;
          if (u < 0 || u >= W || v < 0 || v >= H) continue;
          const auto* a = with.pixel(u, v);
          const auto* b = without.pixel(u, v);
          changed = changed || std::vector<int>(a, a + 3) != std::vector<int>(b, b + 3);
        }
      }
      EXPECT_TRUE(changed) << "trail end at x = " << x;
    }
  }
}

TEST(Renderer, GhostIsDrawnAtItsPose) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  MjDataPtr d(mj_makeData(m.get()));
  placeBase(m.get(), d.get(), -0.8, 0.0, 0.0);
  RenderOptions opt;
  opt.width = 160;
  opt.height = 120;
  opt.camera = CameraSpec::named("top");
  opt.overlays.ghost = true;
  opt.overlays.time = false;
  Renderer r(*m, opt);
  const Image plain = r.renderFrame(d.get(), FrameOverlay{});
  FrameOverlay ov;
  BasePose ghost;
  ghost.p_I_B = Eigen::Vector3d(0.9, 0.6, 0.25);
  ghost.q_IB = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  ov.ghost = ghost;
  const Image with = r.renderFrame(d.get(), ov);
  // The ghost changes the pixel at its projected centre, and nothing near the real base.
  const int cam = mj_name2id(m.get(), mjOBJ_CAMERA, "top");
  const Eigen::Vector2d g = project(m.get(), d.get(), cam, ghost.p_I_B, 160, 120);
  const Eigen::Vector2d b =
      project(m.get(), d.get(), cam,
              Eigen::Vector3d(d->xpos + 3 * mj_name2id(m.get(), mjOBJ_BODY, "base")), 160, 120);
  const auto* pg0 = plain.pixel(static_cast<int>(g.x()), static_cast<int>(g.y()));
  const auto* pg1 = with.pixel(static_cast<int>(g.x()), static_cast<int>(g.y()));
  EXPECT_NE(std::vector<int>(pg0, pg0 + 3), std::vector<int>(pg1, pg1 + 3));
  const auto* pb0 = plain.pixel(static_cast<int>(b.x()), static_cast<int>(b.y()));
  const auto* pb1 = with.pixel(static_cast<int>(b.x()), static_cast<int>(b.y()));
  EXPECT_EQ(std::vector<int>(pb0, pb0 + 3), std::vector<int>(pb1, pb1 + 3));
}

TEST(Renderer, FreeCameraAndSizesBeyondTheModelBuffer) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel(BearingModel::Ideal, 64);  // 64x64 offscreen buffer
  MjDataPtr d(mj_makeData(m.get()));
  placeBase(m.get(), d.get(), 0, 0, 0);
  RenderOptions opt;
  opt.width = 200;
  opt.height = 100;
  opt.camera = CameraSpec::free(Eigen::Vector3d(0, 0, 0.3), 2.5, 120.0, -30.0);
  Renderer r(*m, opt);
  const Image img = r.renderFrame(d.get(), FrameOverlay{});
  EXPECT_EQ(img.width, 200);
  EXPECT_EQ(img.height, 100);
  EXPECT_GT(greyStdDev(img), kMinGreyStdDev);
}

TEST(Renderer, UnknownCameraNamesTheModelsCameras) {
  const test::TestModel m = test::nominalModel();
  RenderOptions opt;
  opt.camera = CameraSpec::named("topp");
  try {
    Renderer r(*m, opt);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("no camera 'topp'"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("top, oblique, track"));
  }
}

}  // namespace
}  // namespace fssim
