// Plot groups are data-driven (every column lands in one plot; new columns are not lost), and
// thinning keeps real samples, the extremes and the ends within the row budget.
#include "fssim/view/plots.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace fssim::view {
namespace {

CsvTable table(const std::string& text) {
  CsvSpec spec;
  return parseCsv(text, "state.csv", spec);
}

TEST(Plots, EveryColumnInExactlyOnePlotNewOnesIncluded) {
  const CsvTable t = table(
      "t,base_x,base_y,base_yaw,q_A,q_B,qdot_A,qdot_B,tau_A,tau_B,P_x,L_z,com_x,base_qw,"
      "err_A,mystery\n0,1,2,3,4,5,6,7,8,9,10,11,12,1,13,14\n");
  const std::vector<Plot> plots = groupColumns(t, statePlotRules(), "");
  std::multiset<std::string> seen;
  for (const Plot& p : plots)
    for (const std::string& l : p.labels) seen.insert(l);
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(t.cols() - 1));  // all but t, once each
  for (int c = 1; c < t.cols(); ++c) EXPECT_EQ(seen.count(t.header[c]), 1u) << t.header[c];
  const auto plot = [&](const std::string& id) {
    return *std::find_if(plots.begin(), plots.end(), [&](const Plot& p) { return p.id == id; });
  };
  EXPECT_THAT(plot("q").labels, ::testing::ElementsAre("q_A", "q_B"));  // not qdot_*
  EXPECT_THAT(plot("err").labels, ::testing::ElementsAre("err_A"));
  EXPECT_THAT(plot("other").labels, ::testing::ElementsAre("mystery"));
  EXPECT_FALSE(plot("other").shown);
  EXPECT_DOUBLE_EQ(plot("tau").y[1][0], 9.0);
}

TEST(Plots, TelemetryKeepsAcceptedDatagramsPerLink) {
  CsvSpec spec;
  spec.text = {"link"};
  spec.may_be_empty = {"t_received"};
  const CsvTable tm = parseCsv(
      "t,link,position,velocity,torque,checksum,accepted,t_received\n"
      "0.1,A,1,2,3,6,1,0.11\n0.1,B,4,5,6,15,0,\n0.15,B,7,8,9,24,1,0.16\n",
      "telemetry.csv", spec);
  const std::vector<Plot> plots = telemetryPlots(tm);
  ASSERT_EQ(plots.size(), 3u);
  const Plot& torque = plots[2];
  EXPECT_THAT(torque.labels, ::testing::ElementsAre("A", "B"));
  EXPECT_THAT(torque.t, ::testing::ElementsAre(0.1, 0.15));
  EXPECT_DOUBLE_EQ(torque.y[0][0], 3.0);
  EXPECT_TRUE(std::isnan(torque.y[1][0]));  // B's datagram at 0.1 was rejected
  EXPECT_DOUBLE_EQ(torque.y[1][1], 9.0);
}

TEST(Plots, ThinningKeepsSpikesEndsAndRealSamples) {
  Plot p;
  p.labels = {"a", "b"};
  const int n = 100000;
  p.y.assign(2, std::vector<double>(n));
  for (int i = 0; i < n; ++i) {
    p.t.push_back(1e-3 * i);
    p.y[0][i] = std::sin(1e-3 * i);
    p.y[1][i] = 0.0;
  }
  p.y[1][54321] = 7.0;  // one-sample spike
  p.y[1][12345] = -3.0;
  const Plot original = p;
  thin(&p, 4000);
  EXPECT_LE(p.t.size(), 4002u);
  EXPECT_GT(p.t.size(), 2000u);
  EXPECT_EQ(p.t.front(), 0.0);
  EXPECT_EQ(p.t.back(), original.t.back());
  EXPECT_EQ(*std::max_element(p.y[1].begin(), p.y[1].end()), 7.0);
  EXPECT_EQ(*std::min_element(p.y[1].begin(), p.y[1].end()), -3.0);
  EXPECT_EQ(*std::max_element(p.y[0].begin(), p.y[0].end()),
            *std::max_element(original.y[0].begin(), original.y[0].end()));
  // Every kept row is a real sample: value and time together.
  for (std::size_t i = 0; i < p.t.size(); ++i) {
    const auto r = static_cast<std::size_t>(std::lround(p.t[i] * 1e3));
    EXPECT_EQ(p.y[0][i], original.y[0][r]);
  }
  Plot small = original;
  small.t.resize(10);
  small.y[0].resize(10);
  small.y[1].resize(10);
  thin(&small, 4000);
  EXPECT_EQ(small.t.size(), 10u);  // within budget: untouched
}

}  // namespace
}  // namespace fssim::view
