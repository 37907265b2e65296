#pragma once
// Google Benchmark console reporter that also keeps each run's items_per_second (the median when
// repetitions are asked for), so a benchmark program can print its ratio to the reference that
// ran beside it.

#include <benchmark/benchmark.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fssim::bench {

class RateReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      const auto it = r.counters.find("items_per_second");
      if (it != r.counters.end()) rate_[r.run_name.str()] = it->second.value;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  /// items_per_second of the run called `name`, if it ran.
  std::optional<double> rate(const std::string& name) const {
    const auto it = rate_.find(name);
    if (it == rate_.end()) return std::nullopt;
    return it->second;
  }

 private:
  std::map<std::string, double> rate_;
};

}  // namespace fssim::bench
