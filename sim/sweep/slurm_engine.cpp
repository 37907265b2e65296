#include "fssim/sweep/slurm_engine.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "fssim/model/yaml_util.hpp"
#include "fssim/sweep/engine.hpp"
#include "fssim/sweep/process.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/progress.hpp"

namespace fssim::sweep {

namespace fs = std::filesystem;

namespace {

// Seconds between scans of the records: 0.05 s (the last record is seen within it), longer for
// big sweeps (each scan stats every pending case's record on what is usually a shared file
// system).
constexpr double kScanMin = 0.05, kScanMax = 10.0, kCasesPerScanSecond = 4000.0;
// Seconds between squeue calls (at least), and how many failed calls in a row are tolerated.
constexpr double kSqueueMin = 2.0;
constexpr int kSqueueFailures = 30;

std::string quoteForSh(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

ProcessResult slurmTool(const std::vector<std::string>& argv) {
  const ProcessResult r = runProcess(argv);
  if (!r.started)
    throw std::runtime_error(
        fmt::format("{} not found: the slurm engine needs Slurm's client commands (Debian package "
                    "slurm-client; scripts/slurm-up.sh starts a one-node cluster here)",
                    argv.front()));
  return r;
}

std::string firstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

fs::path jobsFile(const SweepDir& dir) { return dir.slurmDir() / "jobs.json"; }

nlohmann::ordered_json readJobs(const SweepDir& dir) {
  if (!fs::exists(jobsFile(dir))) return nlohmann::ordered_json::array();
  return nlohmann::ordered_json::parse(readFile(jobsFile(dir)));
}

// Task states from sacct, for tasks that did not complete (empty notes when all did).
std::vector<std::string> taskStates(const std::string& id) {
  const ProcessResult r =
      runProcess({"sacct", "-n", "-P", "-X", "-j", id, "-o", "JobID,State,ExitCode"});
  if (!r.ok()) return {fmt::format("task states unknown (sacct: {})", firstLine(r.err))};
  std::vector<std::string> notes;
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string job, state, code;
    std::getline(f, job, '|');
    std::getline(f, state, '|');
    std::getline(f, code, '|');
    if (!state.empty() && state != "COMPLETED")
      notes.push_back(fmt::format("task {}: {} (exit {})", job, state, code));
  }
  return notes;
}

}  // namespace

long autoCasesPerTask(long pending, long max_array_size, long cpus) {
  if (pending <= 0) return 1;
  const auto ceilDiv = [](long a, long b) { return (a + b - 1) / b; };
  return std::max(ceilDiv(pending, std::max(1L, max_array_size)),
                  ceilDiv(pending, std::max(1L, cpus)));
}

std::vector<std::vector<long>> chunkCases(const std::vector<long>& pending, long per_task) {
  std::vector<std::vector<long>> out;
  for (std::size_t k = 0; k < pending.size(); k += static_cast<std::size_t>(per_task))
    out.emplace_back(
        pending.begin() + static_cast<std::ptrdiff_t>(k),
        pending.begin() + static_cast<std::ptrdiff_t>(
                              std::min(pending.size(), k + static_cast<std::size_t>(per_task))));
  return out;
}

long slurmMaxArraySize() {
  const ProcessResult r = slurmTool({"scontrol", "show", "config"});
  if (!r.ok())
    throw std::runtime_error(
        fmt::format("scontrol show config failed (is a Slurm cluster up? "
                    "scripts/slurm-up.sh starts one here): {}",
                    firstLine(r.err)));
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos) return std::stol(line.substr(eq + 1));
  }
  throw std::runtime_error("scontrol show config lists no MaxArraySize");
}

long slurmCpus(const std::string& partition) {
  std::vector<std::string> argv = {"sinfo", "-h", "-o", "%P %C"};
  if (!partition.empty()) argv.insert(argv.end(), {"-p", partition});
  const ProcessResult r = slurmTool(argv);
  if (!r.ok()) return 1;
  std::istringstream in(r.out);
  std::string line;
  long total = 0;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string part, cpus;
    f >> part >> cpus;
    // Without a partition: the default one (marked '*').
    if (partition.empty() && (part.empty() || part.back() != '*')) continue;
    const std::size_t slash = cpus.rfind('/');
    if (slash != std::string::npos) total += std::atol(cpus.c_str() + slash + 1);
  }
  return std::max(1L, total);
}

SlurmJob submitSlurm(const SweepSpec& spec, const SweepDir& dir, const std::vector<long>& pending,
                     const SlurmOptions& opt) {
  const long P = static_cast<long>(pending.size());
  const long max_array = slurmMaxArraySize();
  long cpt = opt.cases_per_task > 0 ? opt.cases_per_task : spec.slurm.cases_per_task;
  if (cpt <= 0) cpt = autoCasesPerTask(P, max_array, slurmCpus(spec.slurm.partition));
  cpt = std::max(cpt, autoCasesPerTask(P, max_array, P));  // never more tasks than allowed
  const auto chunks = chunkCases(pending, cpt);
  // A fresh submit-K folder per submission.
  int k = 0;
  while (fs::exists(dir.slurmDir() / fmt::format("submit-{}", k))) ++k;
  const fs::path sub = dir.slurmDir() / fmt::format("submit-{}", k);
  std::string tasks;
  for (const auto& c : chunks) tasks += caseRanges(c) + "\n";
  writeFileAtomic(sub / "tasks.txt", tasks);
  fs::create_directories(dir.slurmDir() / "logs");
  const fs::path exe = fs::absolute(opt.exe.empty() ? selfExecutable() : opt.exe);
  const fs::path root = fs::absolute(dir.root());
  std::string sh =
      "#!/bin/sh\n# fssim sweep " + spec.name + ": one array task per chunk of cases\n";
  sh += fmt::format("#SBATCH --job-name=fssim-{}\n", spec.name);
  sh += fmt::format("#SBATCH --array=0-{}{}\n", chunks.size() - 1,
                    opt.max_running > 0 ? fmt::format("%{}", opt.max_running) : "");
  sh += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  sh += fmt::format("#SBATCH --output={}/%A_%a.log\n", (root / "slurm" / "logs").string());
  if (!spec.slurm.partition.empty()) sh += "#SBATCH --partition=" + spec.slurm.partition + "\n";
  if (!spec.slurm.time.empty()) sh += "#SBATCH --time=" + spec.slurm.time + "\n";
  if (!spec.slurm.account.empty()) sh += "#SBATCH --account=" + spec.slurm.account + "\n";
  for (const auto& e : spec.slurm.extra) sh += "#SBATCH " + e + "\n";
  sh += fmt::format("exec {} sweep run-case {} --task-file {} --task \"$SLURM_ARRAY_TASK_ID\"\n",
                    quoteForSh(exe.string()), quoteForSh(root.string()),
                    quoteForSh(fs::absolute(sub / "tasks.txt").string()));
  writeFileAtomic(sub / "job.sh", sh);
  const ProcessResult r = slurmTool({"sbatch", "--parsable", (sub / "job.sh").string()});
  if (!r.ok())
    throw std::runtime_error(fmt::format("sbatch refused the job: {}", firstLine(r.err)));
  SlurmJob job;
  job.id = firstLine(r.out).substr(0, firstLine(r.out).find(';'));
  job.tasks = static_cast<long>(chunks.size());
  job.cases_per_task = cpt;
  job.cases = P;
  job.script = sub / "job.sh";
  nlohmann::ordered_json jobs = readJobs(dir);
  jobs.push_back({{"id", job.id},
                  {"tasks", job.tasks},
                  {"cases", job.cases},
                  {"cases_per_task", job.cases_per_task},
                  {"script", job.script.string()}});
  writeFileAtomic(jobsFile(dir), jobs.dump(2) + "\n");
  return job;
}

bool slurmJobActive(const std::string& id) {
  const ProcessResult r = slurmTool({"squeue", "-h", "-j", id, "-o", "%i"});
  if (r.ok()) return r.out.find_first_not_of(" \n") != std::string::npos;
  if (r.err.find("Invalid job id") != std::string::npos) return false;
  throw std::runtime_error(fmt::format("squeue failed: {}", firstLine(r.err)));
}

std::vector<std::string> slurmJobs(const SweepDir& dir) {
  std::vector<std::string> out;
  for (const auto& j : readJobs(dir)) out.push_back(j.at("id").get<std::string>());
  return out;
}

std::vector<std::string> followSlurm(const SweepSpec& spec, const SweepDir& dir,
                                     const SlurmJob& job, const std::vector<long>& cases,
                                     bool progress) {
  using Clock = std::chrono::steady_clock;
  const double scan =
      std::clamp(static_cast<double>(cases.size()) / kCasesPerScanSecond, kScanMin, kScanMax);
  const double squeue_every = std::max(kSqueueMin, 4.0 * scan);
  ProgressBar bar(fmt::format("fssim sweep {} (job {})", spec.name, job.id),
                  static_cast<long>(cases.size()), progress && stderrIsTerminal());
  auto last_squeue = Clock::now();
  int failures = 0;
  const long total = static_cast<long>(cases.size());
  while (true) {
    long done = dir.countFinished(cases);
    bar.update(done);
    if (done == total) break;
    if (std::chrono::duration<double>(Clock::now() - last_squeue).count() >= squeue_every) {
      last_squeue = Clock::now();
      bool active = true;
      try {
        active = slurmJobActive(job.id);
        failures = 0;
      } catch (const std::runtime_error&) {
        if (++failures >= kSqueueFailures) throw;
      }
      if (!active) {
        done = dir.countFinished(cases);  // records written just before the job ended
        bar.update(done);
        if (done == total) break;
        bar.finish();
        std::vector<std::string> notes = {fmt::format(
            "job {} ended with {} of {} case(s) without a record (task logs: {}/{}_*.log); run "
            "the same command again to submit only those",
            job.id, total - done, total, (dir.slurmDir() / "logs").string(), job.id)};
        for (auto& n : taskStates(job.id)) notes.push_back(std::move(n));
        return notes;
      }
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(scan));
  }
  bar.finish();
  return {};
}

namespace {

// Every chunk of a tasks.txt, which must have a chunk `task`.
std::vector<std::vector<long>> taskChunks(const fs::path& task_file, long task) {
  std::istringstream in(readFile(task_file));
  std::vector<std::vector<long>> out;
  std::string line;
  for (int t = 1; std::getline(in, line); ++t) {
    try {
      out.push_back(parseCaseRanges(line));
    } catch (const std::exception& e) {
      throw InputError(task_file.string(), t, "", e.what());
    }
  }
  if (task < 0 || task >= static_cast<long>(out.size()))
    throw InputError(task_file.string(), 0, "", fmt::format("no task {} in the task list", task));
  return out;
}

// Claims case i for `task`: true when this task made the claim file (or made it before it was
// requeued), false when another task holds it.
bool claimCase(const fs::path& claims, long i, long task) {
  const fs::path f = claims / fmt::format("{:06d}", i);
  const std::string me = fmt::format("task {}\n", task);
  const int fd = ::open(f.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd >= 0) {
    const bool ok = ::write(fd, me.data(), me.size()) == static_cast<ssize_t>(me.size());
    ::close(fd);
    if (!ok) throw std::runtime_error("cannot write the claim " + f.string());
    return true;
  }
  if (errno != EEXIST) throw std::runtime_error("cannot create the claim " + f.string());
  return readFile(f) == me;
}

}  // namespace

std::vector<long> taskOrder(const std::vector<std::vector<long>>& chunks, long task) {
  const auto n = static_cast<long>(chunks.size());
  std::vector<long> out = chunks[static_cast<std::size_t>(task)];
  for (long k = 1; k < n; ++k) {
    const auto& c = chunks[static_cast<std::size_t>((task + k) % n)];
    out.insert(out.end(), c.rbegin(), c.rend());
  }
  return out;
}

long runSlurmTask(const SweepSpec& spec, const CaseBuilder& b, const SweepDir& dir,
                  const fs::path& task_file, long task,
                  const std::function<void(long, const std::string&)>& done) {
  const auto chunks = taskChunks(task_file, task);
  const fs::path claims = task_file.parent_path() / "claims";
  fs::create_directories(claims);
  long bad = 0;
  for (long i : taskOrder(chunks, task))
    if (claimCase(claims, i, task)) bad += runWorkerCases(spec, b, dir, {i}, done);
  return bad;
}

}  // namespace fssim::sweep
