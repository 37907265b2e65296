#pragma once
/// @file plots.hpp
/// @brief Which columns of a run's CSV files are plotted together, and how long runs are thinned
/// for the page. Data-driven: a table of rules (exact names, prefix, suffix) puts each column in
/// the first plot whose rule matches; a column no rule names goes to an "other columns" plot, so
/// a column added to state.csv later (controller errors, ...) is plotted without a code change.
///
/// Thinning (a plot with more rows than the budget): the rows are cut into equal buckets of
/// consecutive rows and each bucket keeps, for every series, the row of its minimum and the row
/// of its maximum (real samples at their own times: peaks and the envelope survive), plus the
/// first and last rows of the plot.

#include <string>
#include <vector>

#include "fssim/util/csv.hpp"

namespace fssim::view {

/// One plot: a time axis [s] and series over it (NaN: no sample at that time).
struct Plot {
  std::string id;
  std::string title;
  std::string unit;
  std::string source;  ///< the file it comes from
  bool shown = true;   ///< drawn when the page opens (the others are one click away)
  std::vector<std::string> labels;
  std::vector<double> t;
  std::vector<std::vector<double>> y;  ///< labels.size() series of t.size() values
  int source_rows = 0;                 ///< rows before thinning
};

/// Columns that go into one plot: `exact` names, or names with the prefix and suffix.
struct PlotRule {
  std::string id;
  std::string title;
  std::string unit;
  std::vector<std::string> exact;
  std::string prefix;
  std::string suffix;
  bool shown = true;
  bool matches(const std::string& column) const;
};

/// Rules for state.csv (state_sampler.hpp columns), telemetry.csv and compare.csv.
const std::vector<PlotRule>& statePlotRules();
const std::vector<PlotRule>& comparePlotRules();

/// The plots of a table: one per rule that matches a column (in rule order), then one plot of
/// the columns no rule matched. The time column `t` and text columns are not plotted.
std::vector<Plot> groupColumns(const CsvTable& table, const std::vector<PlotRule>& rules,
                               const std::string& id_prefix);

/// Telemetry as the ground station received it: position, velocity and torque of the accepted
/// datagrams, one series per link, at the firmware tick times. The series are `links` (the live
/// feed gives every link, so that each of its events has the same series), or when empty the
/// links in the order they first appear in the table.
std::vector<Plot> telemetryPlots(const CsvTable& telemetry,
                                 const std::vector<std::string>& links = {});

/// Rows of `p` kept by the thinning above so that at most about `max_rows` remain.
std::vector<int> thinRows(const Plot& p, int max_rows);
/// Applies thinRows to `p`.
void thin(Plot* p, int max_rows);

}  // namespace fssim::view
