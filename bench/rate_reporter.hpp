#pragma once
// Google Benchmark console reporter that also keeps each run's items_per_second (the median when
// repetitions are asked for), so a benchmark program can print its ratio to the reference that
// ran beside it.

#include <benchmark/benchmark.h>

#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fssim::bench {

/// The command line with the defaults for a ratio on a shared machine: 9 repetitions in random
/// interleaving (the run and its reference alternate, so a slow spell hits both) and medians.
/// Anything given on the command line wins; an explicit --benchmark_repetitions turns the
/// defaults off. The returned vector owns the strings that `args` points into.
inline std::vector<std::string> interleavedArgs(int argc, char** argv, std::vector<char*>& args) {
  std::vector<std::string> own(argv, argv + argc);
  bool repetitions = false;
  for (const std::string& a : own) repetitions |= a.rfind("--benchmark_repetitions", 0) == 0;
  if (!repetitions) {
    own.insert(own.begin() + 1,
               {"--benchmark_repetitions=9", "--benchmark_enable_random_interleaving=true",
                "--benchmark_min_time=0.3"});
  }
  args.clear();
  for (std::string& a : own) args.push_back(a.data());
  args.push_back(nullptr);
  return own;
}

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
