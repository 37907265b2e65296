#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <csignal>
#include <deque>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "fssim/render/progress.hpp"
#include "fssim/sweep/case_run.hpp"
#include "fssim/sweep/engine.hpp"
#include "fssim/sweep/process.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::sweep {

namespace {

// How often the driver wakes up to notice a signal without worker output [ms].
constexpr int kPollMs = 200;

volatile std::sig_atomic_t g_stop = 0;
void onStop(int) { g_stop = 1; }

// SIGINT/SIGTERM set g_stop for the lifetime of the object (the old handlers come back).
class StopSignals {
 public:
  StopSignals() {
    g_stop = 0;
    struct sigaction sa {};
    sa.sa_handler = onStop;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// A worker that ended by one of these was stopped, not crashed.
bool stopSignal(int sig) { return sig == SIGINT || sig == SIGTERM || sig == SIGHUP; }

struct Worker {
  std::unique_ptr<Child> child;
  long busy = -1;  // the case it is running
  bool ready = false;
  std::filesystem::path log;
};

}  // namespace

int onlineCpus() {
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

std::string caseRanges(const std::vector<long>& cases) {
  std::string out;
  for (std::size_t k = 0; k < cases.size();) {
    std::size_t e = k;
    while (e + 1 < cases.size() && cases[e + 1] == cases[e] + 1) ++e;
    if (!out.empty()) out += ',';
    out += e == k ? fmt::format("{}", cases[k]) : fmt::format("{}-{}", cases[k], cases[e]);
    k = e + 1;
  }
  return out;
}

std::vector<long> parseCaseRanges(const std::string& text) {
  std::vector<long> out;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) {
    const std::size_t dash = part.find('-');
    std::size_t used = 0;
    const long a = std::stol(part.substr(0, dash), &used);
    if (used != (dash == std::string::npos ? part.size() : dash) || a < 0)
      throw std::invalid_argument("bad case list '" + text + "'");
    long b = a;
    if (dash != std::string::npos) {
      b = std::stol(part.substr(dash + 1), &used);
      if (used != part.size() - dash - 1 || b < a)
        throw std::invalid_argument("bad case list '" + text + "'");
    }
    for (long i = a; i <= b; ++i) out.push_back(i);
  }
  return out;
}

long runWorkerCases(const SweepSpec& spec, const CaseBuilder& b, const SweepDir& dir,
                    const std::vector<long>& cases,
                    const std::function<void(long, const std::string&)>& done) {
  long bad = 0;
  for (long i : cases) {
    if (i < 0 || i >= spec.cases())
      throw std::invalid_argument(fmt::format("case {} out of range 0..{}", i, spec.cases() - 1));
    if (dir.finished(i)) {
      done(i, "skipped");
      continue;
    }
    const CaseRecord r = runCase(spec, b, i);
    writeFileAtomic(dir.caseFile(i), caseJson(spec, r));
    if (!r.ok()) ++bad;
    done(i, r.status);
  }
  return bad;
}

EngineRun runLocal(const SweepSpec& spec, const CaseBuilder& b, const SweepDir& dir,
                   const std::vector<long>& pending, const LocalOptions& opt) {
  EngineRun run;
  std::deque<long> queue(pending.begin(), pending.end());
  const int n = std::max(1, std::min<int>(opt.workers > 0 ? opt.workers : onlineCpus(),
                                          static_cast<int>(pending.size())));
  run.workers = n;
  if (pending.empty()) return run;
  const std::filesystem::path exe = opt.exe.empty() ? selfExecutable() : opt.exe;
  std::filesystem::create_directories(dir.logsDir());
  const StopSignals signals;
  std::vector<Worker> workers(static_cast<std::size_t>(n));
  const auto start = [&](std::size_t k) {
    Worker& w = workers[k];
    w.log = dir.logsDir() / fmt::format("worker-{}.log", k);
    w.child = std::make_unique<Child>(
        std::vector<std::string>{exe.string(), "sweep", "run-case", dir.root().string(), "--stdin"},
        w.log);
    w.busy = -1;
    w.ready = false;
  };
  const auto feed = [&](Worker& w) {
    if (queue.empty()) {
      w.child->closeInput();
      return;
    }
    w.busy = queue.front();
    queue.pop_front();
    if (!w.child->send(fmt::format("{}", w.busy))) {  // it died: the case goes back
      queue.push_front(w.busy);
      w.busy = -1;
    }
  };
  for (std::size_t k = 0; k < workers.size(); ++k) start(k);
  ProgressBar bar(fmt::format("fssim sweep {}", spec.name), static_cast<long>(pending.size()),
                  opt.progress && stderrIsTerminal());
  long alive = n;
  while (alive > 0) {
    if (g_stop) {
      for (auto& w : workers)
        if (w.child) w.child->kill(SIGTERM);
      run.interrupted = true;
    }
    std::vector<pollfd> fds;
    std::vector<std::size_t> owner;
    for (std::size_t k = 0; k < workers.size(); ++k)
      if (workers[k].child && workers[k].child->outputFd() >= 0) {
        fds.push_back({workers[k].child->outputFd(), POLLIN, 0});
        owner.push_back(k);
      }
    if (::poll(fds.data(), fds.size(), kPollMs) <= 0) continue;  // timeout or a signal
    for (std::size_t q = 0; q < fds.size(); ++q) {
      if (!fds[q].revents) continue;
      Worker& w = workers[owner[q]];
      std::vector<std::string> lines;
      const bool open = w.child->receive(lines);
      for (const std::string& l : lines) {
        if (l == "ready") {
          w.ready = true;
          if (!run.interrupted) feed(w);
          continue;
        }
        std::istringstream ls(l);
        std::string word, status;
        long i = -1;
        ls >> word >> i >> status;
        if (word != "done" || i != w.busy) continue;
        ++run.ran;
        if (status != "ok" && status != "skipped") ++run.bad;
        bar.update(run.ran);
        w.busy = -1;
        if (!run.interrupted) feed(w);
      }
      if (open) continue;
      // The worker ended.
      const ProcessResult st = w.child->wait();
      const long lost = w.busy;
      const bool was_ready = w.ready;
      w.child.reset();
      --alive;
      if (run.interrupted || g_stop || stopSignal(st.signal)) {
        run.interrupted = true;
        continue;
      }
      if (!was_ready)
        throw std::runtime_error(fmt::format("a sweep worker did not start ({}): see {}",
                                             st.describe(), w.log.string()));
      if (lost >= 0 && !dir.finished(lost)) {
        CaseRecord r = caseSkeleton(spec, b, lost);
        r.status = "crashed";
        r.reason = fmt::format("the worker process running it ended: {}", st.describe());
        writeFileAtomic(dir.caseFile(lost), caseJson(spec, r));
        ++run.ran;
        ++run.bad;
        bar.update(run.ran);
      }
      if (!queue.empty()) {
        start(owner[q]);
        ++alive;
      }
    }
  }
  bar.finish();
  return run;
}

}  // namespace fssim::sweep
