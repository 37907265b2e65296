// Names: the documented character set, and XML escaping of everything else.
#include "fssim/model/names.hpp"

#include <gtest/gtest.h>

namespace fssim {
namespace {

TEST(Names, CharacterSet) {
  for (const char* ok : {"A", "_a", "link_1", "fss_marsman-v2.1", "a-b.c_D9"})
    EXPECT_EQ(nameProblem(ok), "") << ok;
  for (const char* bad : {"", "1a", "-a", ".a", "a b", "a\"", "a<", "a>", "a&", "a'", "a/b", "a,b",
                          "a\tb", "\xc3\xa9t\xc3\xa9", "a\x01"})
    EXPECT_NE(nameProblem(bad), "") << bad;
  EXPECT_EQ(nameProblem(std::string(kMaxNameLength, 'a')), "");
  EXPECT_NE(nameProblem(std::string(kMaxNameLength + 1, 'a')), "");
  EXPECT_EQ(nameProblem("a\x01"),
            "byte 0x01 is not allowed in a name (names use letters, "
            "digits, '_', '.' and '-', and start with a letter or '_')");
}

TEST(Names, XmlEscape) {
  EXPECT_EQ(xmlEscape(R"(a"b'c<d>e&f)"), "a&quot;b&apos;c&lt;d&gt;e&amp;f");
  EXPECT_EQ(xmlEscape(std::string("x\x01y\tz", 5)), "x?y\tz");
  EXPECT_EQ(xmlCommentText("a--b-"), "a- -b- ");
  EXPECT_EQ(xmlCommentText("a---b").find("--"), std::string::npos);
}

}  // namespace
}  // namespace fssim
