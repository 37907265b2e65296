#include "fssim/scenario/state_samples.hpp"

#include <stdexcept>

namespace fssim {

int StateSamples::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  throw std::out_of_range("no state column '" + name + "'");
}

std::vector<double> StateSamples::series(const std::string& name) const {
  const int c = column(name);
  std::vector<double> out(rows());
  for (int r = 0; r < rows(); ++r) out[r] = at(r, c);
  return out;
}

}  // namespace fssim
