#include "model/xml_text.hpp"

#include <fmt/format.h>

namespace fssim::detail {

std::string num(double v) {
  if (v == 0.0) return "0";  // also folds -0 to 0
  return fmt::format("{}", v);
}

std::string vec(const Eigen::Vector3d& v) {
  return fmt::format("{} {} {}", num(v.x()), num(v.y()), num(v.z()));
}

std::string rgba(const std::array<double, 4>& c) {
  return fmt::format("{} {} {} {}", num(c[0]), num(c[1]), num(c[2]), num(c[3]));
}

}  // namespace fssim::detail
