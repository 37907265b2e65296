// The streamed motion capture: frames at its rate, each delivered its latency later, describing
// the state at its capture time; its noise drawn from its own stream.
#include "fssim/devices/mocap_stream.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"
#include "support/test_model.hpp"

namespace fssim::devices {
namespace {

TEST(MocapStream, FramesArriveTheirLatencyLateAndDescribeTheirCaptureTime) {
  const test::TestModel m = test::compile(loadTestbed(test::modelPath("fss_marsman_nominal.yaml")));
  const ModelIndex& ix = m.cm->index();
  MjDataPtr d(mj_makeData(m.get()));
  MocapStream s(*m.cm, MocapConfig{}, 100.0, 0.015, 7);
  const double dt = 0.001;
  int deliveries = 0;
  double last_t = -1.0;
  for (int k = 0; k <= 200; ++k) {
    d->time = k * dt;
    d->qpos[m->jnt_qposadr[ix.base_planar_joint[0]]] = d->time;  // base x = t
    mj_forward(m.get(), d.get());
    s.update(m.get(), d.get());
    const MocapSample* f = s.latest();
    if (k < 15) {
      EXPECT_EQ(f, nullptr) << k;
      continue;
    }
    ASSERT_NE(f, nullptr) << k;
    // The newest delivered frame is the last one captured at least 15 ms ago, on the 10 ms grid.
    const double expect_t = std::floor((d->time - 0.015) / 0.01 + 1e-9) * 0.01;
    EXPECT_NEAR(f->t, expect_t, 1e-12) << k;
    EXPECT_NEAR(f->base.x, f->t, 1e-12) << k;  // noise-free: the state at capture
    if (f->t != last_t) ++deliveries;
    last_t = f->t;
  }
  EXPECT_EQ(deliveries, 19);  // frames 0 .. 0.18 s delivered by 0.2 s
}

TEST(MocapStream, NoiseIsItsOwnStream) {
  const test::TestModel m = test::compile(loadTestbed(test::modelPath("fss_marsman_nominal.yaml")));
  MjDataPtr d(mj_makeData(m.get()));
  mj_forward(m.get(), d.get());
  MocapConfig noise;
  noise.position_sigma = 1e-3;
  MocapStream a(*m.cm, noise, 100.0, 0.0, 3), b(*m.cm, noise, 100.0, 0.0, 3);
  a.update(m.get(), d.get());
  b.update(m.get(), d.get());
  // Same seed: same numbers; and not those of the scenario's capture device.
  EXPECT_EQ(a.latest()->base.x, b.latest()->base.x);
  Mocap capture(*m.cm, noise, 3);
  EXPECT_NE(capture.capture(m.get(), d.get()).base.x, a.latest()->base.x);
  EXPECT_NE(a.latest()->base.x, 0.0);
}

}  // namespace
}  // namespace fssim::devices
