// The strict YAML reading every input file goes through (loadYamlFile): a key given twice in
// one mapping, at any depth, is an error naming the key path and both lines (yaml-cpp keeps
// the first silently); a long key is cut in messages.

#include "fssim/model/yaml_util.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

// The InputError loadYamlFile throws for `text`, or fails the test.
InputError loadError(const std::string& text) {
  test::TempDir dir("yaml_dup");
  const auto file = dir / "f.yaml";
  test::writeText(file, text);
  try {
    (void)loadYamlFile(file.string());
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return InputError("", 0, "", "");
}

TEST(YamlDuplicateKeys, TopLevelNamesBothLines) {
  const InputError e = loadError("name: a\nduration: 20\nseed: 1\nduration: 5\n");
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.key(), "duration");
  EXPECT_THAT(e.message(), HasSubstr("first on line 2, again on line 4"));
}

TEST(YamlDuplicateKeys, NestedBlockFlowAndSequenceElements) {
  // A map inside a map inside a sequence.
  const InputError a = loadError(
      "commands:\n  - type: move\n    link: B\n  - type: step\n    opts:\n"
      "      x: 1\n      y: 2\n      x: 3\n");
  EXPECT_EQ(a.key(), "commands[1].opts.x");
  EXPECT_EQ(a.line(), 8);
  EXPECT_THAT(a.message(), HasSubstr("first on line 6"));
  // A flow map.
  const InputError b = loadError("devices: {servo: ideal, telemetry: {loss: 0.1, loss: 0.2}}\n");
  EXPECT_EQ(b.key(), "devices.telemetry.loss");
  EXPECT_EQ(b.line(), 1);
}

TEST(YamlDuplicateKeys, SameKeyInDifferentMapsAndAliasesAreFine) {
  test::TempDir dir("yaml_ok");
  const auto file = dir / "ok.yaml";
  test::writeText(file,
                  "a: {x: 1, y: 2}\nb: {x: 1, y: 2}\nlist:\n  - {x: 1}\n  - {x: 2}\n"
                  "base: &b {k: 1}\nc: *b\nd: *b\n");
  const YAML::Node n = loadYamlFile(file.string());
  EXPECT_EQ(n["list"][1]["x"].as<int>(), 2);
  EXPECT_EQ(n["d"]["k"].as<int>(), 1);
}

// A testbed file: a nested key given twice (the first one used to win silently).
TEST(YamlDuplicateKeys, TestbedFileNested) {
  const std::string text = test::readText(test::modelPath("fss_marsman_nominal.yaml"));
  const std::size_t at = text.find("    mass: 2.88");
  ASSERT_NE(at, std::string::npos);
  const std::string dup = text.substr(0, at) + "    mass: 3.5\n" + text.substr(at);
  test::TempDir dir("yaml_tb");
  const auto file = dir / "tb.yaml";
  test::writeText(file, dup);
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
  try {
    (void)loadTestbed(file.string());
    FAIL() << "a duplicate testbed key was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.line(), line + 1);
    EXPECT_THAT(e.key(), HasSubstr(".mass"));
    EXPECT_THAT(e.message(), HasSubstr(fmt::format("first on line {}", line)));
  }
}

// A 3,000-byte key is shown by its first kShownKeyHead bytes and its length.
TEST(YamlMessages, ALongKeyIsCut) {
  const std::string key(3000, 'x');
  const InputError e("f.yaml", 3, key, "unknown key");
  const std::string w = e.what();
  EXPECT_LT(w.size(), 200u);
  EXPECT_THAT(w, HasSubstr(std::string(kShownKeyHead, 'x') + "... (3000 bytes)"));
  EXPECT_EQ(e.key(), key);  // kept whole for the code
  // A short key is shown whole; a cut never splits a UTF-8 character.
  EXPECT_THAT(std::string(InputError("f", 1, "seed", "m").what()), HasSubstr("key 'seed'"));
  const std::string wide = std::string(kShownKeyHead - 1, 'a') + "\xc3\xa9" + std::string(100, 'b');
  EXPECT_EQ(shownKey(wide).substr(0, kShownKeyHead - 1), std::string(kShownKeyHead - 1, 'a'));
  EXPECT_EQ(shownKey(wide).substr(kShownKeyHead - 1, 3), "...");
}

}  // namespace
}  // namespace fssim
