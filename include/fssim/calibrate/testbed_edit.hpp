#pragma once
/// @file testbed_edit.hpp
/// @brief Writing calibrated values back into a testbed file: the input YAML document is kept
/// as it is (keys, order, flow/block style, link types) and only the calibrated keys of the
/// named arms and links are set, as per-link overrides so that a link type shared with other
/// links is never changed. The result is checked by loading it again before it is written.
/// yaml-cpp does not keep comments; a header comment says what was calibrated.

#include <optional>
#include <string>
#include <vector>

#include "fssim/model/testbed.hpp"

namespace fssim::calib {

struct LinkEdit {
  std::string name;
  std::optional<double> length;  ///< DH a [m]
  std::optional<double> offset;  ///< joint offset [rad] (written as offset_deg)
  std::optional<double> izz;     ///< inertia about the link's z axis [kg m^2]
  std::optional<double> com_x;   ///< CoM x in L [m] (a - b)
  std::optional<double> mass;    ///< [kg]
};

struct ArmEdit {
  std::string name;
  std::optional<double> x, y;   ///< base_to_joint1 x, y in the face frame [m]
  std::optional<double> theta;  ///< base_to_joint1 theta [rad] (written as theta_deg)
};

struct TestbedEdits {
  std::vector<LinkEdit> links;
  std::vector<ArmEdit> arms;
  std::vector<std::string> comment;  ///< header comment lines (without '#')
};

/// The text of testbed file `file` (already loaded as `tb`) with `edits` applied. Throws
/// fssim::InputError when the result does not load (e.g. an inertia made non-physical).
std::string editTestbedYaml(const std::string& file, const Testbed& tb, const TestbedEdits& edits);

}  // namespace fssim::calib
