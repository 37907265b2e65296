#pragma once
// Watches a contact-bearing run for an air pad that floats off the granite table.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/simulation/simulation.hpp"

namespace fssim {

/// The first air pad (a base pad or a link's pad) whose centre leaves the table, watched at
/// the recorded rows of a contact-bearing run (the contact model is an infinite plane: it
/// carries a pad past the granite's edge without a word). Sites `base_pad<k>` and `<link>_pad`,
/// centre p_I (x, y) against the table's half sizes; no allocation after construction.
class PadEdgeWatch {
 public:
  explicit PadEdgeWatch(const Simulation& sim);
  /// Checks every pad of sim's current state (positions of its last forward pass).
  void check(const Simulation& sim);
  /// Appends the flag of the first pad seen off the table, if any.
  void flag(const Testbed& tb, std::vector<std::string>& flags) const;

 private:
  bool active_ = false;
  Eigen::Vector2d half_ = Eigen::Vector2d::Zero();
  std::vector<int> site_;  ///< base pads, then one per link
  int hit_ = -1;           ///< index into site_ of the first pad off the table
  double t_hit_ = 0.0;
  Eigen::Vector2d p_I_hit_ = Eigen::Vector2d::Zero();
};

}  // namespace fssim
