// The cost of power-loss safety in the atomic writers (fssim/util/atomic_file.hpp): writing a
// small file the size of a sweep's case record (1.2 KB) with writeFileAtomic (temporary file,
// fsync, rename, fsync of the folder) beside the same write without the two fsyncs (what the
// writers did before: temporary file and rename only). Run it on the disk the results go to:
// the files are written into the current folder's bench_atomic_file.tmp/ (removed at the end).
//
//   bench_atomic_file [--benchmark_min_time=0.2]

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "fssim/util/atomic_file.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kDir = "bench_atomic_file.tmp";
const std::string kRecord(1200, 'x');

// The file names cycle over as many files as a sweep folder of cases/000/ holds.
fs::path target(int64_t k) { return kDir / ("case_" + std::to_string(k % 1000) + ".json"); }

void BM_WriteFileAtomic(benchmark::State& st) {
  fs::create_directories(kDir);
  int64_t k = 0;
  for (auto _ : st) fssim::writeFileAtomic(target(k++), kRecord);
  st.SetItemsProcessed(st.iterations());
}

// The baseline: the same temporary file and rename, no fsync.
void BM_WriteFileNoSync(benchmark::State& st) {
  fs::create_directories(kDir);
  int64_t k = 0;
  for (auto _ : st) {
    const fs::path path = target(k++);
    fs::path tmp = path;
    tmp += ".tmp." + std::to_string(::getpid());
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out.write(kRecord.data(), static_cast<std::streamsize>(kRecord.size()));
    }
    fs::rename(tmp, path);
  }
  st.SetItemsProcessed(st.iterations());
}

BENCHMARK(BM_WriteFileNoSync)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WriteFileAtomic)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(kDir, ec);
  return 0;
}
