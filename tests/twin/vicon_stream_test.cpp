// The Vicon Tracker UDP Object Stream: the byte layout, the decoder against malformed input,
// Euler XYZ, and the objects the twin streams from the simulation's motion capture.
#include "fssim/twin/vicon_stream.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <limits>

#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim::twin {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

ViconObject object(const char* name, double x) {
  ViconObject o;
  o.setName(name);
  o.trans_mm = {x, -2.5, 310.125};
  o.rot_rad = {0.001, -0.002, 1.25};
  return o;
}

TEST(ViconStream, DatagramHasTheTrackerByteLayout) {
  const ViconObject objs[2] = {object("base", 1234.5), object("D_ee", -0.75)};
  std::array<uint8_t, kViconMaxDatagram> buf{};
  const int len = encodeViconDatagram(0x01020304u, objs, buf);
  ASSERT_EQ(len, 5 + 2 * 75);
  // uint32 frame number, little-endian; uint8 item count.
  EXPECT_EQ(buf[0], 0x04);
  EXPECT_EQ(buf[1], 0x03);
  EXPECT_EQ(buf[2], 0x02);
  EXPECT_EQ(buf[3], 0x01);
  EXPECT_EQ(buf[4], 2);
  for (int j = 0; j < 2; ++j) {
    const uint8_t* item = buf.data() + 5 + 75 * j;
    EXPECT_EQ(item[0], 0);                                         // item id: object
    EXPECT_EQ(item[1] | (item[2] << 8), 72);                       // item data size
    EXPECT_EQ(std::memcmp(item + 3, objs[j].name.data(), 24), 0);  // NUL-padded name
    for (int k = 4; k < 24; ++k) EXPECT_EQ(item[3 + k], 0) << k;
    double v[6];
    std::memcpy(v, item + 27, sizeof v);  // six float64 (the test host is little-endian)
    EXPECT_EQ(v[0], objs[j].trans_mm[0]);
    EXPECT_EQ(v[2], 310.125);
    EXPECT_EQ(v[5], 1.25);
  }
}

TEST(ViconStream, DecoderRoundTripsAndRejectsMalformedDatagrams) {
  const ViconObject objs[3] = {object("base", 1.0), object("B_ee", 2.0), object("D_ee", 3.0)};
  std::array<uint8_t, kViconMaxDatagram> buf{};
  const int len = encodeViconDatagram(77, objs, buf);
  const auto d = decodeViconDatagram({buf.data(), static_cast<std::size_t>(len)});
  ASSERT_TRUE(d);
  EXPECT_EQ(d->frame, 77u);
  ASSERT_EQ(d->objects.size(), 3u);
  EXPECT_EQ(d->objects[1].nameView(), "B_ee");
  EXPECT_EQ(d->objects[2].trans_mm, objs[2].trans_mm);
  EXPECT_EQ(d->objects[2].rot_rad, objs[2].rot_rad);
  for (std::size_t cut : {0, 4, 5, 7, 80, 154}) {  // truncated
    EXPECT_FALSE(decodeViconDatagram({buf.data(), cut})) << cut;
  }
  std::array<uint8_t, kViconMaxDatagram> bad = buf;
  bad[6] = 71;  // an object item whose data size is not 72
  EXPECT_FALSE(decodeViconDatagram({bad.data(), static_cast<std::size_t>(len)}));
  EXPECT_FALSE(decodeViconDatagram({buf.data(), static_cast<std::size_t>(len) + 1}));  // trailing
  // An item of another id is skipped by its size.
  std::array<uint8_t, kViconMaxDatagram> other{};
  const int l1 = encodeViconDatagram(5, {objs, 1}, other);
  other[4] = 2;
  const uint8_t extra[5] = {9, 2, 0, 0xaa, 0xbb};
  std::memcpy(other.data() + l1, extra, sizeof extra);
  const auto d2 = decodeViconDatagram({other.data(), static_cast<std::size_t>(l1) + 5});
  ASSERT_TRUE(d2);
  EXPECT_EQ(d2->objects.size(), 1u);
}

TEST(ViconStream, NamesAreTruncatedToFitTheirNulTerminatedField) {
  ViconObject o;
  o.setName("a_name_that_is_much_longer_than_the_field");
  EXPECT_EQ(o.nameView().size(), 23u);
  EXPECT_EQ(o.name.back(), '\0');
}

TEST(ViconStream, EulerXYZRecoversTheAnglesOfRxRyRz) {
  const double a = 0.3, b = -0.7, c = 2.9;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rr = R;
  const auto e = eulerXYZ(Rr.data());
  EXPECT_NEAR(e[0], a, 16 * kEps);
  EXPECT_NEAR(e[1], b, 16 * kEps);
  EXPECT_NEAR(e[2], c, 16 * kEps);
}

TEST(ViconStream, ObjectsAreTheBaseAndEndEffectorSitesInMillimetres) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_two_arm.yaml").string());
  TestbedOptions o;
  o.q_initial = Eigen::VectorXd::LinSpaced(tb.numJoints(), 0.1, 0.8);
  o.base_initial = {0.2, -0.1, 0.4};
  Simulation sim(tb, o);
  ViconObjects v(sim);
  v.capture(sim);
  const auto objs = v.objects();
  const ModelIndex& ix = sim.model().index();
  ASSERT_EQ(objs.size(), 1 + ix.ee_site.size());
  EXPECT_EQ(objs[0].nameView(), "base");
  for (std::size_t j = 0; j < objs.size(); ++j) {
    const int s = j == 0 ? ix.base_marker_site : ix.ee_site[j - 1];
    const double* p = sim.data()->site_xpos + 3 * s;
    const double* R = sim.data()->site_xmat + 9 * s;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(objs[j].trans_mm[k], 1e3 * p[k], 1e3 * 4 * kEps);
    EXPECT_NEAR(objs[j].rot_rad[2], std::atan2(R[3], R[0]), 4 * kEps);  // no noise configured
    EXPECT_EQ(objs[j].rot_rad[0], 0.0);                                 // ideal bearings: no tilt
    EXPECT_EQ(objs[j].rot_rad[1], 0.0);
    if (j > 0) {
      const std::string want = tb.links[static_cast<std::size_t>(ix.leaf_link[j - 1])].name + "_ee";
      EXPECT_EQ(objs[j].nameView(), want);
    }
  }
}

}  // namespace
}  // namespace fssim::twin
