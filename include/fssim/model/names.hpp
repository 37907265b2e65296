#pragma once
/// @file names.hpp
/// @brief The names a testbed may use, and XML escaping for everything the MJCF writer emits.
///
/// A name (testbed, link type, arm, link) is 1 to kMaxNameLength characters from
/// [A-Za-z0-9_.-], starting with a letter or an underscore: `^[A-Za-z_][A-Za-z0-9_.-]*$`.
/// Names become MuJoCo body, joint, actuator, sensor and site names (with suffixes such as
/// `_pad`, `_ee`, `_q`), CSV column names and JSON keys, so quotes, angle brackets, spaces,
/// separators and control bytes are refused at load rather than escaped downstream. The MJCF
/// writer escapes all text anyway (defence in depth: testbeds built in code skip the loader).
/// Reserved (the generated model's own names): kReservedNames.

#include <string>
#include <string_view>
#include <vector>

namespace fssim {

/// Longest accepted name [characters].
inline constexpr std::size_t kMaxNameLength = 64;

/// Names the generated MJCF uses itself: no link or arm may take them.
const std::vector<std::string>& reservedNames();

/// Empty if `name` is acceptable, else the reason (for an error message).
std::string nameProblem(std::string_view name);

/// `s` with &, <, >, " and ' replaced by XML entities; control bytes other than tab, newline
/// and carriage return (not allowed in XML 1.0) become '?'. Safe inside attribute values and
/// element text.
std::string xmlEscape(std::string_view s);

/// `s` made safe inside an XML comment: escaped as above and "--" broken up.
std::string xmlCommentText(std::string_view s);

}  // namespace fssim
