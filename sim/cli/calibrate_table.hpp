#pragma once
// `fssim calibrate table LOGDIR... --testbed T -o MAP.yaml`: the table field, pad drags, air
// tube and base Izz identified from coasting floats (lab log folders, docs/LAB_LOGS.md; read
// with the one lab log reader and the streams' codecs), written as a table map and a devices:
// snippet (docs/CALIBRATION.md, "Table identification").

#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "fssim/calibrate/table_ident.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim::cli {

struct TableArgs {
  std::vector<std::string> logs;
  std::string testbed;
  std::string output;    ///< the table map; the snippet goes beside it (.devices.yaml)
  int max_degree = 3;
  int held_out = -1;     ///< runs held out to choose the degree (the last ones); -1: a third
  double rate_hz = 2.0;  ///< samples per second taken from the Vicon stream
  double settle_s = 1.0; ///< skipped after the last non-zero command
  double sigma_position = 0.5e-3;
  double sigma_angle_deg = 0.05;
  std::vector<double> anchor = {0.0, 0.0};  ///< the tube's anchor, measured [m] in I
  std::vector<double> attach = {0.0, 0.0};  ///< the tube's attach point [m] in B from the CoM
};

/// The coasting part of one log: the base marker's Vicon poses from `settle_s` after the last
/// non-zero command (or the start), decimated to `rate_hz`, the joints at their mean telemetry
/// reading over it. InputError (naming the folder and the record) when the base object never
/// appears, fewer than 10 s coast, or a joint moves by more than 2 mrad while coasting.
calib::CoastingRun coastingRunOfLog(const std::filesystem::path& dir, const Testbed& tb,
                                    double rate_hz, double settle_s);

/// Adds `table` to `fssim calibrate`, its options into `t`.
CLI::App* addTableCommand(CLI::App& app, TableArgs& t);
int runTable(const TableArgs& a);

}  // namespace fssim::cli
