// docs/TESTBED_FORMAT.md cannot drift from the loader: each section's key tables list exactly
// the keys of the loader's table for that level (sim/model/testbed_fields.hpp, servo keys).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <sstream>

#include "model/testbed_fields.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

// The lines of the section starting with `heading` (up to the next heading of any level).
std::vector<std::string> section(const std::string& doc, const std::string& heading) {
  std::istringstream in(doc);
  std::vector<std::string> lines;
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      if (inside) break;
      inside = line.rfind(heading, 0) == 0;
      continue;
    }
    if (inside) lines.push_back(line);
  }
  return lines;
}

// The key in a table cell that is exactly " `key` ", else "".
std::string keyCell(const std::string& cell) {
  const auto b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
  if (b == std::string::npos || e - b < 2 || cell[b] != '`' || cell[e] != '`') return "";
  const std::string key = cell.substr(b + 1, e - b - 1);
  return key.find_first_of("` ") == std::string::npos ? key : "";
}

// Keys in the key column(s) of the section's tables: first cells (and third cells of a table
// with two key columns, the servo table) that are exactly `key`.
std::set<std::string> documentedKeys(const std::vector<std::string>& lines, bool two_columns) {
  std::set<std::string> keys;
  for (const std::string& l : lines) {
    if (l.rfind("| ", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream ss(l.substr(1));
    std::string c;
    while (std::getline(ss, c, '|')) cells.push_back(c);
    for (std::size_t i = 0; i < cells.size() && i <= (two_columns ? 2u : 0u); i += 2) {
      const std::string key = keyCell(cells[i]);
      if (!key.empty()) keys.insert(key);
    }
  }
  return keys;
}

std::set<std::string> asSet(const std::vector<std::string>& v) { return {v.begin(), v.end()}; }

TEST(TestbedFormatDoc, EverySectionListsExactlyTheLoadersKeys) {
  const std::string doc = test::readText(test::sourceDir() / "docs" / "TESTBED_FORMAT.md");
  ASSERT_FALSE(doc.empty());
  std::vector<std::string> entry_only;
  for (const std::string& k : detail::linkEntryKeys())
    if (std::find(detail::linkFieldKeys().begin(), detail::linkFieldKeys().end(), k) ==
        detail::linkFieldKeys().end())
      entry_only.push_back(k);
  const std::vector<std::pair<std::string, std::vector<std::string>>> sections = {
      {"## Top level", detail::topKeys()},
      {"## base", detail::baseKeys()},
      {"### base.faces.FACE", detail::faceKeys()},
      {"### Pads", detail::padKeys()},
      {"## Link fields", detail::linkFieldKeys()},
      {"### joint", detail::jointKeys()},
      {"### attach", detail::attachKeys()},
      {"### servo", servoParamKeys()},
      {"## arms[i]", detail::armKeys()},
      {"### base_to_joint1", detail::baseToJoint1Keys()},
      {"### Link entries", entry_only},
      {"## vehicles[i]", detail::vehicleKeys()},
      {"### vehicles[i].pose", detail::vehiclePoseKeys()},
      {"### vehicles[i].twist", detail::vehicleTwistKeys()},
      {"### tool", detail::toolKeys()},
      {"### vehicles[i].fixture", detail::fixtureKeys()},
      {"## capture_contact", detail::captureContactKeys()},
  };
  for (const auto& [heading, keys] : sections) {
    SCOPED_TRACE(heading);
    const std::vector<std::string> lines = section(doc, heading);
    ASSERT_FALSE(lines.empty()) << "no section '" << heading << "'";
    EXPECT_EQ(documentedKeys(lines, heading == "### servo"), asSet(keys));
  }
}

}  // namespace
}  // namespace fssim
