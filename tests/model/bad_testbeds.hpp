#pragma once
// The nominal testbed file and the table of bad edits to it, shared by the loader's tests
// (tests/model) and the `fssim model` command's tests (tests/cli).

#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "support/paths.hpp"

namespace fssim::test {

inline std::string nominalText() { return readText(modelPath("fss_marsman_nominal.yaml")); }

// Replaces the first occurrence of `from` (which must exist) in `text`.
inline std::string edit(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test setup: '" << from << "' not in the nominal file";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

// One row per kind of bad input: the edit that makes it, and what the message must say.
struct BadCase {
  const char* label;
  const char* from;
  const char* to;
  const char* message;
  int line;  // expected line in the message, 0 = not checked
};

inline constexpr BadCase kBadCases[] = {
    {"unknown_top_key", "timestep: 0.001", "timestpe: 0.001",
     "key 'timestpe': unknown key (did you mean 'timestep'?)", 7},
    {"unknown_link_key", "    mass: 2.88 ", "    mas: 2.88 ",
     "key 'link_types.marsman.mas': unknown key (did you mean 'mass'?)", 0},
    {"missing_required", "  mass: 12.0                        # [kg]\n", "",
     "missing required key 'mass'", 0},
    {"nonpositive_mass", "mass: 12.0 ", "mass: -1.0 ", "key 'base.mass': must be positive", 10},
    {"not_positive_definite", "inertia: [0.22, 0.22, 0.22]", "inertia: [0.22, -0.22, 0.22]",
     "not positive definite", 11},
    {"triangle_inequality", "inertia: [0.04, 0.04, 0.04]", "inertia: [0.01, 0.01, 0.04]",
     "violates the triangle inequality", 0},
    {"not_symmetric", "inertia: [0.22, 0.22, 0.22]",
     "inertia: [[0.22, 0.01, 0], [0, 0.22, 0], [0, 0, 0.22]]", "not symmetric", 11},
    {"unknown_face", "face: +x", "face: +z", "'+z' is not one of +x, -x, +y, -y", 0},
    {"duplicate_name", "{name: C, type: marsman}", "{name: A, type: marsman}", "duplicate name 'A'",
     0},
    {"non_finite", "com_height: 0.25", "com_height: .nan", "number must be finite", 13},
    {"unknown_type", "{name: B, type: marsman,", "{name: B, type: marsmen,",
     "unknown link type 'marsmen' (did you mean 'marsman'?)", 0},
    {"unknown_parent", "{name: C, type: marsman}", "{name: C, type: marsman, parent: Q}",
     "parent 'Q' is not an earlier link", 0},
    {"not_a_number", "gravity: 9.80665", "gravity: strong", "expected a number, got 'strong'", 0},
    // Names reach the MJCF: only [A-Za-z0-9_.-], starting with a letter or '_'.
    {"mjcf_injection_testbed_name", "name: fss_marsman_nominal",
     "name: 't\"><default><joint damping=\"50\"/></default><!-- '",
     "key 'name': '\"' is not allowed in a name", 3},
    {"quote_in_link_name", "{name: C, type: marsman}", "{name: 'C\"', type: marsman}",
     "key 'arms[0].links[2].name': '\"' is not allowed in a name", 0},
    {"space_in_arm_name", "  - name: arm", "  - name: my arm", "' ' is not allowed in a name", 45},
    {"digit_first_type_name",
     "  marsman:", "  9marsman:", "key 'link_types': a name may not start with '9'", 27},
    {"reserved_link_name", "{name: C, type: marsman}", "{name: base_x, type: marsman}",
     "duplicate name 'base_x'", 0},
    // A list or a map where a scalar key is expected.
    {"sequence_as_key", "timestep: 0.001", "[a, b]: 0.001",
     "a key must be a plain word, not a list", 7},
    {"map_as_type_name", "  marsman:", "  {x: 1}:",
     "key 'link_types': a key must be a plain word, "
     "not a map",
     27},
    // Travel: a limit beyond the default other one names the key given.
    {"empty_travel_lower_only",
     "lower_deg: -90                # mechanical travel; the firmware stops at 85 deg\n"
     "      upper_deg: 90",
     "lower_deg: 95",
     "key 'link_types.marsman.joint.lower_deg': empty travel: lower_deg 95 must be below the "
     "default upper_deg 90; give upper_deg too",
     0},
    {"empty_travel_both", "upper_deg: 90", "upper_deg: -95",
     "key 'link_types.marsman.joint.upper_deg': empty travel: upper_deg -95 must exceed lower_deg",
     0},
    // Joint 1 placed twice: by the face's mount and by the arm's base_to_joint1.
    {"mount_and_base_to_joint1",
     "    -x: {mount:", "    +x: {mount: [0.2, 0.0, -0.13]}\n    -x: {mount:",
     "key 'arms[0].base_to_joint1': joint 1 of arm 'arm' is placed twice: by base.faces.+x", 0},
};

inline void PrintTo(const BadCase& c, std::ostream* os) { *os << c.label; }

}  // namespace fssim::test
