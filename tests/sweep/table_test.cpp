// The results table and threshold crossings from case records; JSON paths into run
// documents; task chunking and case lists of the engines.
#include "fssim/sweep/table.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fssim/sweep/engine.hpp"
#include "fssim/sweep/figures.hpp"
#include "fssim/sweep/json_path.hpp"
#include "fssim/sweep/param_space.hpp"
#include "fssim/sweep/slurm_engine.hpp"
#include "sweep/sweep_fixture.hpp"

namespace fssim::sweep {
namespace {

using ::testing::HasSubstr;

// A log interpolation of an exact power law is exact to rounding.
constexpr double kInterpTol = 1e-12;

// Sweep over a (6 log values) x b (2 values) with metric y; rows filled with y = c / a^2.
struct PowerLaw {
  test::SweepFiles files{"table"};
  SweepSpec spec;
  Table table;

  PowerLaw() {
    spec = files.spec(R"(parameters:
  - {name: a, path: testbed.base.mass, grid: {from: 1, to: 100000, count: 6, scale: log}}
  - {name: b, path: scenario.seed, values: [1, 2]}
metrics:
  - {name: y, derived: mass_ratio}
thresholds:
  - {name: t, metric: y, along: a, levels: [0.5, 1e-3, 1e-12]}
figures:
  - {name: f, x: a, y: y, series: b, log: [x, y], levels: [0.01]}
)");
    for (long i = 0; i < spec.cases(); ++i) {
      CaseRecord r;
      r.index = i;
      r.status = "ok";
      const auto idx = spec.valueIndices(i);
      for (std::size_t p = 0; p < 2; ++p) r.values.push_back(spec.parameters[p].values[idx[p]]);
      const double a = r.values[0].number, b = r.values[1].number;
      r.metrics = {b / (a * a)};
      table.rows.push_back(r);
      ++table.ok;
    }
  }
};

TEST(Thresholds, PowerLawCrossingsInterpolateExactly) {
  const PowerLaw p;
  const auto cs = thresholdCrossings(p.spec, p.table);
  ASSERT_EQ(cs.size(), 6u);  // 2 groups (b) x 3 levels
  for (const Crossing& c : cs) {
    const double b = c.group[1].number;
    EXPECT_TRUE(c.group[0].text.empty());  // the `along` column
    if (c.level == 1e-12) {
      EXPECT_TRUE(std::isnan(c.value));
      EXPECT_THAT(c.note, HasSubstr("never crosses"));
      continue;
    }
    const double a = std::sqrt(b / c.level);  // b / a^2 = level
    if (a < 1) {
      EXPECT_TRUE(std::isnan(c.value)) << "level " << c.level;  // above at the first value
    } else {
      EXPECT_NEAR(c.value, a, kInterpTol * a) << "level " << c.level << " b " << b;
    }
  }
  const std::string csv = thresholdsCsv(p.spec, cs);
  EXPECT_THAT(csv, HasSubstr("threshold,along,level,a,b,report,value,note\n"));
  EXPECT_THAT(csv, HasSubstr("t,a,0.001,,1,a,31.6227766016838"));
}

TEST(ResultsTable, CsvAndJsonLinesCarryEveryRow) {
  PowerLaw p;
  p.table.rows[1].status = "failed";
  p.table.rows[1].reason = "m = -1, \"bad\"";
  p.table.rows[1].metrics[0] = std::nan("");
  const std::string csv = resultsCsv(p.spec, p.table);
  EXPECT_THAT(csv, HasSubstr("case,status,seed,a,b,y,reason\n0,ok,0,1,1,1,\n"));
  EXPECT_THAT(csv, HasSubstr("\n1,failed,0,1,2,,\"m = -1, \"\"bad\"\"\"\n"));  // quoted, empty y
  const std::string jl = resultsJsonl(p.spec, p.table);
  EXPECT_EQ(std::count(jl.begin(), jl.end(), '\n'), 12);
  EXPECT_THAT(
      jl,
      HasSubstr(
          R"({"case":1,"status":"failed","seed":0,"parameters":{"a":1.0,"b":2.0},"metrics":{"y":null})"));
}

TEST(Figures, DataBlocksPerSeriesSortedByX) {
  const PowerLaw p;
  const FigureData d = figureData(p.spec, p.spec.figures[0], p.table);
  EXPECT_EQ(d.blocks, (std::vector<std::string>{"1", "2"}));
  EXPECT_EQ(d.rows, 12);
  EXPECT_THAT(d.text, HasSubstr("# b = 2\n1 2\n10 0.02\n"));
  const std::string g = figureScript(p.spec.figures[0], d);
  EXPECT_THAT(g, HasSubstr("set logscale x\nset format x '%g'\nset logscale y\n"));
  EXPECT_THAT(g, HasSubstr("'f.dat' index 1 using 1:2"));
  EXPECT_THAT(g, HasSubstr("0.01 with lines dt 2"));
}

TEST(JsonPath, FindsNumbersAndExplainsMisses) {
  const auto j = nlohmann::ordered_json::parse(
      R"({"base": {"drift": {"x": 0.5}}, "maneuvers": [{"yaw": 2}], "ok": true, "n": null})");
  EXPECT_EQ(lookupNumber(j, parseKeyPath("base.drift.x")).value, 0.5);
  EXPECT_EQ(lookupNumber(j, parseKeyPath("maneuvers[0].yaw")).value, 2.0);
  EXPECT_EQ(lookupNumber(j, parseKeyPath("ok")).value, 1.0);
  EXPECT_TRUE(std::isnan(lookupNumber(j, parseKeyPath("n")).value));
  const JsonLookup typo = lookupNumber(j, parseKeyPath("base.drfit.x"));
  EXPECT_FALSE(typo.found);
  EXPECT_THAT(typo.why, HasSubstr("no key 'drfit' in 'base' (did you mean 'drift'?)"));
  const JsonLookup past = lookupNumber(j, parseKeyPath("maneuvers[3].yaw"));
  EXPECT_TRUE(past.past_end);
  EXPECT_THAT(lookupNumber(j, parseKeyPath("base")).why, HasSubstr("an object, not a number"));
}

TEST(Engines, CaseListsRoundTrip) {
  const std::vector<long> c = {0, 1, 2, 3, 7, 9, 10, 11, 20};
  EXPECT_EQ(caseRanges(c), "0-3,7,9-11,20");
  EXPECT_EQ(parseCaseRanges("0-3,7,9-11,20"), c);
  EXPECT_THROW(parseCaseRanges("3-1"), std::invalid_argument);
  EXPECT_THROW(parseCaseRanges("1x"), std::invalid_argument);
}

TEST(Engines, ChunksFitTheArrayLimitAndTheCpus) {
  // 10^5 cases, MaxArraySize 1001: on 400 CPUs one task per CPU (250 cases each); on 10^4
  // CPUs the array limit decides (100 cases each, 1000 tasks).
  EXPECT_EQ(autoCasesPerTask(100000, 1001, 400), 250);
  EXPECT_EQ(autoCasesPerTask(100000, 1001, 10000), 100);
  // Few cases on 2 CPUs: one task per CPU.
  EXPECT_EQ(autoCasesPerTask(40, 1001, 2), 20);
  EXPECT_EQ(autoCasesPerTask(1, 1001, 2), 1);
  std::vector<long> pending;
  for (long i = 0; i < 2503; ++i) pending.push_back(2 * i);  // a resumed sweep: gaps
  const long per = autoCasesPerTask(2503, 1001, 1);
  const auto chunks = chunkCases(pending, autoCasesPerTask(2503, 1001, 4000));
  EXPECT_LE(chunks.size(), 1001u);
  std::size_t n = 0;
  for (const auto& ch : chunks) {
    EXPECT_LE(ch.size(), 3u);
    n += ch.size();
  }
  EXPECT_EQ(n, pending.size());
  EXPECT_EQ(per, 2503);
}

}  // namespace
}  // namespace fssim::sweep
