// The one CSV reader's typed tables (the viewer's plots): columns by name, text and empty cells,
// strict errors with line/column.
#include "fssim/util/csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fssim/util/error.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

CsvSpec telemetrySpec() {
  CsvSpec s;
  s.required = {"t", "link"};
  s.text = {"link"};
  s.may_be_empty = {"t_received"};
  return s;
}

TEST(CsvTyped, ReadsNumbersTextAndEmptyCells) {
  const CsvTable t =
      parseCsv("t,link,torque,t_received\n0.1,A,0.5,0.11\n0.1, B ,-1e-3,\r\n\n0.2,A,2,0.21\n",
                    "tm.csv", telemetrySpec());
  ASSERT_EQ(t.numRows(), 3);
  ASSERT_EQ(t.cols(), 4);
  EXPECT_EQ(t.text(1, 1), "B");
  EXPECT_DOUBLE_EQ(t.at(1, t.column("torque")), -1e-3);
  EXPECT_TRUE(std::isnan(t.at(1, t.column("t_received"))));
  EXPECT_TRUE(std::isnan(t.at(0, t.column("link"))));
  EXPECT_EQ(t.lines[2], 5);  // the blank line is skipped, lines still count
  EXPECT_EQ(t.column("nope"), -1);
  EXPECT_TRUE(t.isText(1));
  EXPECT_FALSE(t.isText(2));
  EXPECT_EQ(t.text(1, 2), "");  // a number column keeps no strings once typed
  EXPECT_TRUE(t.rows.empty());  // the cells are released
}

InputError errorOf(const std::string& text, const CsvSpec& spec = {}) {
  try {
    parseCsv(text, "s.csv", spec);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return InputError("", 0, "", "");
}

TEST(CsvTyped, TruncatedRowNamesItsLine) {
  const InputError e = errorOf("t,a,b\n0,1,2\n0.1,1");
  EXPECT_EQ(e.line(), 3);
  EXPECT_THAT(e.what(), HasSubstr("truncated"));
}

TEST(CsvTyped, BadCellsNameLineAndColumn) {
  EXPECT_EQ(errorOf("t,a\n0,1\n0.1,x\n").key(), "a");
  EXPECT_EQ(errorOf("t,a\n0,1\n0.1,nan\n").line(), 3);
  EXPECT_EQ(errorOf("t,a\n0,1\n0.1,\n").key(), "a");  // empty not allowed here
  const InputError back = errorOf("t,a\n0.2,1\n0.1,1\n");
  EXPECT_EQ(back.key(), "t");
  EXPECT_THAT(back.what(), HasSubstr("backwards"));
  EXPECT_THAT(errorOf("").what(), HasSubstr("no header"));
  EXPECT_THAT(errorOf("t,a\n").what(), HasSubstr("no rows"));
  CsvSpec need;
  need.required = {"t", "link"};
  EXPECT_EQ(errorOf("t,a\n0,1\n", need).key(), "link");
}

}  // namespace
}  // namespace fssim
