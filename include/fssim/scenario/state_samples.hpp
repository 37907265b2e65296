#pragma once
/// @file state_samples.hpp
/// @brief The recorded state of a run in memory: rows of samples with named columns (the state
/// CSV's columns, fssim/simulation/state_sampler.hpp). A pure table, no MuJoCo.

#include <string>
#include <vector>

namespace fssim {

/// Rows of samples, row-major, with named columns.
struct StateSamples {
  std::vector<std::string> columns;
  std::vector<double> values;  ///< rows() x columns.size()

  int cols() const { return static_cast<int>(columns.size()); }
  int rows() const { return cols() == 0 ? 0 : static_cast<int>(values.size() / columns.size()); }
  double at(int row, int col) const { return values[static_cast<std::size_t>(row) * cols() + col]; }
  /// Index of the column called `name`; throws std::out_of_range when there is none.
  int column(const std::string& name) const;
  /// A copy of one column.
  std::vector<double> series(const std::string& name) const;
};

}  // namespace fssim
