#pragma once
// Text of the generated XML models (MJCF, URDF): numbers in shortest round-trip form, so that a
// reader gets back the very doubles that were written and the same input gives the same bytes,
// and attribute values escaped.

#include <Eigen/Core>
#include <array>
#include <string>

#include "fssim/model/names.hpp"

namespace fssim::detail {

/// Shortest decimal text that reads back as `v` exactly; -0 is written as 0.
std::string num(double v);
/// "x y z" of num().
std::string vec(const Eigen::Vector3d& v);
/// "r g b a" of num().
std::string rgba(const std::array<double, 4>& c);
/// XML escaping: the one implementation, fssim/model/names.hpp.
using fssim::xmlCommentText;
using fssim::xmlEscape;

}  // namespace fssim::detail
