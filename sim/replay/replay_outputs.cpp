// The files of a replay (fssim/replay/replay.hpp, writeReplay).
#include <span>

#include "fssim/replay/replay.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::replay {

namespace {

std::string tableCsv(const std::vector<std::string>& columns, const std::vector<double>& rows) {
  std::string out;
  appendCsvHeader(out, columns);
  const std::span<const double> all(rows);
  for (std::size_t i = 0; i + columns.size() <= rows.size(); i += columns.size())
    appendStateRow(out, all.subspan(i, columns.size()));
  return out;
}

}  // namespace

void writeReplay(const std::filesystem::path& dir, const ReplayResult& r) {
  writeFileSetAtomic(dir, {{"residuals_vicon.csv", tableCsv(r.vicon_columns, r.vicon_rows)},
                           {"residuals_joints.csv", tableCsv(r.joint_columns, r.joint_rows)},
                           {"summary.json", r.summary.dump(2) + "\n"}});
}

}  // namespace fssim::replay
