// fssim's one CSV reader (fssim/util/csv.hpp) and its one error type (fssim/util/error.hpp):
// the same rules for every CSV input, column lookup that returns -1 or throws by the caller's
// choice, typed reads naming file, line and column, and errors told apart by their kind.
#include "fssim/util/csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fssim/util/error.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

InputError errorOf(const std::string& text) {
  try {
    (void)parseCsv(text, "f.csv");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for " << text;
  return InputError("", 0, "", "");
}

TEST(Csv, SkipsBlankAndCommentLinesAndTrimsCells) {
  const CsvTable t =
      parseCsv("# made by a test\n\n t , a,b\r\n0.5, x ,  2\n\n# end\n1,y,3\n", "f.csv");
  EXPECT_EQ(t.header, (std::vector<std::string>{"t", "a", "b"}));
  EXPECT_EQ(t.header_line, 3);
  ASSERT_EQ(t.numRows(), 2);
  EXPECT_EQ(t.lines, (std::vector<int>{4, 7}));
  EXPECT_EQ(t.text(0, 1), "x");
  EXPECT_DOUBLE_EQ(t.number(1, 2), 3.0);
}

TEST(Csv, ColumnLookupReturnsMinusOneOrThrowsAtTheHeader) {
  const CsvTable t = parseCsv("t,a\n0,1\n", "f.csv");
  EXPECT_EQ(t.column("a"), 1);
  EXPECT_EQ(t.column("b"), -1);
  EXPECT_EQ(t.require("a"), 1);
  try {
    (void)t.require("b", "missing column (needs b)");
    ADD_FAILURE() << "a missing column accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "f.csv");
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.key(), "b");
    EXPECT_EQ(e.message(), "missing column (needs b)");
    EXPECT_EQ(e.kind(), ErrorKind::Input);
  }
}

TEST(Csv, NumbersAreFiniteOrAnErrorAtTheirLineAndColumn) {
  const CsvTable t = parseCsv("t,a\n0,1e-3\n1,abc\n2,inf\n3,\n", "f.csv");
  EXPECT_DOUBLE_EQ(t.number(0, 1), 1e-3);
  const auto why = [&](std::size_t row) {
    try {
      (void)t.number(row, 1);
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), static_cast<int>(row) + 2);
      EXPECT_EQ(e.key(), "a");
      return e.message();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(why(1), "'abc' is not a number");
  EXPECT_EQ(why(2), "'inf' is not a finite number");
  EXPECT_EQ(why(3), "empty cell, expected a number");
}

TEST(Csv, MalformedFilesAreRefusedWithTheirLine) {
  EXPECT_THAT(errorOf("").what(), HasSubstr("empty file (no header row)"));
  EXPECT_THAT(errorOf("# only a comment\n\n").what(), HasSubstr("no header row"));
  const InputError ragged = errorOf("t,a\n0,1\n0,1,2\n");
  EXPECT_EQ(ragged.line(), 3);
  EXPECT_THAT(ragged.what(), HasSubstr("3 cells, the header (line 1) has 2"));
  EXPECT_EQ(errorOf("t,,a\n").line(), 1);
  EXPECT_EQ(errorOf("t,a,t\n0,1,2\n").key(), "t");
}

TEST(Csv, AMissingFileIsAnIoError) {
  try {
    (void)readCsv(test::sourceDir() / "no_such_file.csv");
    ADD_FAILURE() << "a missing file read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_TRUE(e.isInput());
  }
}

TEST(Error, WhatReadsFileLineKeyMessageAndTheKindIsKept) {
  const InputError e("a.yaml", 3, "k", "bad", ErrorKind::UnknownKey);
  EXPECT_STREQ(e.what(), "a.yaml:3: key 'k': bad");
  EXPECT_EQ(e.kind(), ErrorKind::UnknownKey);
  EXPECT_TRUE(e.isInput());
  EXPECT_STREQ(InputError("--flag", 0, "", "no").what(), "--flag: no");
  const Error d(ErrorKind::Diverged, "", 0, "", "the simulation diverged: qpos[0]");
  EXPECT_STREQ(d.what(), "the simulation diverged: qpos[0]");
  EXPECT_FALSE(d.isInput());
  EXPECT_STREQ(toString(ErrorKind::Diverged), "diverged");
}

}  // namespace
}  // namespace fssim
