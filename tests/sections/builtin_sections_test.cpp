// What the scenario loader accepts is the set of sections it is given, nothing else: every
// shipped scenario loads with builtinSections(); without a section in the set, a file holding it
// is refused with the key; a set made here adds a section of its own; and no call changes what a
// later call accepts (on main the loader read a process-wide registry that grew with every
// registerSection() call and static initialiser a program happened to link).

#include "fssim/sections/builtin_sections.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "fssim/model/yaml_util.hpp"
#include "support/paths.hpp"
#include "support/shipped.hpp"

namespace fssim {
namespace {

using test::shippedScenarios;

// The section keys the file has at its top level.
std::vector<std::string> sectionKeysOf(const std::filesystem::path& file,
                                       const ScenarioSections& known) {
  const YAML::Node root = loadYamlFile(file.string());
  std::vector<std::string> keys;
  for (const SectionSpec& s : known)
    if (root[s.key]) keys.push_back(s.key);
  return keys;
}

// A core-only scenario with one more top-level key, `extra:`.
const char* kExtraScenario =
    "testbed: models/fss_marsman_nominal.yaml\nduration: 1\nextra:\n  value: 3\n";

struct ExtraData : ScenarioSectionData {
  int value = 0;
};

SectionSpec extraSection() {
  return {"extra", {}, "", [](const YAML::Node& n, const YamlCtx&, const SectionInput&) {
            auto d = std::make_shared<ExtraData>();
            d->value = n["value"].as<int>();
            SectionOutput out;
            out.data = d;
            return out;
          }};
}

TEST(BuiltinSections, AreCaptureControlReactionlessAndTwinInKeyOrder) {
  std::vector<std::string> keys;
  for (const SectionSpec& s : builtinSections()) keys.push_back(s.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"capture", "control", "reactionless", "twin"}));
}

TEST(BuiltinSections, ASetRefusesTwoSectionsOfOneKey) {
  EXPECT_THROW(ScenarioSections({extraSection(), extraSection()}), std::invalid_argument);
}

// Every shipped scenario: accepted with every part's sections; with none, refused exactly when
// it holds one, naming that key; the order of the calls changes nothing (the empty set is asked
// first, then the full one, then the empty one again).
TEST(BuiltinSections, EachLoadAcceptsTheSetItIsGivenWhateverCameBefore) {
  const ScenarioSections all = builtinSections();
  const auto files = shippedScenarios();
  ASSERT_GE(files.size(), 20u);
  int with_sections = 0;
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    const std::vector<std::string> keys = sectionKeysOf(file, all);
    for (int pass = 0; pass < 2; ++pass) {
      if (keys.empty()) {
        EXPECT_NO_THROW((void)loadScenario(file, ScenarioSections{}));
      } else {
        try {
          (void)loadScenario(file, ScenarioSections{});
          ADD_FAILURE() << "a section accepted without its parser";
        } catch (const InputError& e) {
          EXPECT_EQ(e.kind(), ErrorKind::UnknownKey);  // told apart by kind, not by its text
          EXPECT_NE(std::find(keys.begin(), keys.end(), e.key()), keys.end()) << e.what();
          EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
        }
      }
      if (pass == 0) {
        const Scenario s = loadScenario(file);
        for (const std::string& k : keys) EXPECT_TRUE(s.sections.count(k)) << k;
      }
    }
    if (!keys.empty()) ++with_sections;
  }
  EXPECT_GE(with_sections, 3);  // the test exercises sections, not only core files
}

TEST(BuiltinSections, ASetOfItsOwnAddsASectionTheBuiltinSetRefuses) {
  const std::filesystem::path file = test::sourceDir() / "scenarios" / "extra_section_test.yaml";
  const YAML::Node doc = YAML::Load(kExtraScenario);
  EXPECT_THROW((void)parseScenario(doc, file), InputError);
  const Scenario s = parseScenario(doc, file, ScenarioSections{extraSection()});
  const ExtraData* d = s.section<ExtraData>("extra");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->value, 3);
  EXPECT_THROW((void)parseScenario(doc, file), InputError);  // and still refused afterwards
}

}  // namespace
}  // namespace fssim
