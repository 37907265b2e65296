#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <csignal>
#include <deque>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "fssim/sweep/case_run.hpp"
#include "fssim/sweep/engine.hpp"
#include "fssim/sweep/process.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/progress.hpp"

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

namespace {

// The driver of the local engine: workers, the queue of cases, the progress bar.
class Pool {
 public:
  Pool(const SweepSpec& spec, const CaseBuilder& b, const SweepDir& dir,
       const std::vector<long>& pending, const LocalOptions& opt, int n)
      : spec_(spec),
        b_(b),
        dir_(dir),
        queue_(pending.begin(), pending.end()),
        exe_(opt.exe.empty() ? selfExecutable() : opt.exe),
        workers_(static_cast<std::size_t>(n)),
        bar_(fmt::format("fssim sweep {}", spec.name), static_cast<long>(pending.size()),
             opt.progress && stderrIsTerminal()) {
    std::filesystem::create_directories(dir.logsDir());
    for (std::size_t k = 0; k < workers_.size(); ++k) start(k);
  }

  EngineRun run() {
    while (alive_ > 0) {
      if (g_stop) stop();
      std::vector<pollfd> fds;
      std::vector<std::size_t> owner;
      for (std::size_t k = 0; k < workers_.size(); ++k)
        if (workers_[k].child && workers_[k].child->outputFd() >= 0) {
          fds.push_back({workers_[k].child->outputFd(), POLLIN, 0});
          owner.push_back(k);
        }
      if (::poll(fds.data(), fds.size(), kPollMs) <= 0) continue;  // timeout or a signal
      for (std::size_t q = 0; q < fds.size(); ++q)
        if (fds[q].revents) service(owner[q]);
    }
    bar_.finish();
    run_.workers = static_cast<int>(workers_.size());
    return run_;
  }

 private:
  void start(std::size_t k) {
    Worker& w = workers_[k];
    w.log = dir_.logsDir() / fmt::format("worker-{}.log", k);
    w.child = std::make_unique<Child>(std::vector<std::string>{exe_.string(), "sweep", "run-case",
                                                               dir_.root().string(), "--stdin"},
                                      w.log);
    w.busy = -1;
    w.ready = false;
    ++alive_;
  }

  void stop() {
    for (auto& w : workers_)
      if (w.child) w.child->kill(SIGTERM);
    run_.interrupted = true;
  }

  // The next case to worker w, or end of input when there is none.
  void feed(Worker& w) {
    if (run_.interrupted || queue_.empty()) {
      w.child->closeInput();
      return;
    }
    w.busy = queue_.front();
    queue_.pop_front();
    if (!w.child->send(fmt::format("{}", w.busy))) {  // it died: the case goes back
      queue_.push_front(w.busy);
      w.busy = -1;
    }
  }

  // Worker k has output or has ended.
  void service(std::size_t k) {
    Worker& w = workers_[k];
    std::vector<std::string> lines;
    const bool open = w.child->receive(lines);
    for (const std::string& l : lines) {
      std::istringstream ls(l);
      std::string word, status;
      long i = -1;
      ls >> word >> i >> status;
      if (word == "ready") {
        w.ready = true;
        feed(w);
      } else if (word == "done" && i == w.busy) {
        count(status != "ok" && status != "skipped");
        w.busy = -1;
        feed(w);
      }
    }
    if (!open) ended(k);
  }

  void count(bool bad) {
    ++run_.ran;
    if (bad) ++run_.bad;
    bar_.update(run_.ran);
  }

  // Worker k closed its output: it ended. A case it was running is recorded as crashed (unless
  // it was stopped), and a replacement starts while cases remain.
  void ended(std::size_t k) {
    Worker& w = workers_[k];
    const ProcessResult st = w.child->wait();
    const long lost = w.busy;
    w.child.reset();
    --alive_;
    if (run_.interrupted || g_stop || stopSignal(st.signal)) {
      run_.interrupted = true;
      return;
    }
    if (!w.ready)
      throw std::runtime_error(
          fmt::format("a sweep worker did not start ({}): see {}", st.describe(), w.log.string()));
    if (lost >= 0 && !dir_.finished(lost)) {
      CaseRecord r = caseSkeleton(spec_, b_, lost);
      r.status = "crashed";
      r.reason = fmt::format("the worker process running it ended: {}", st.describe());
      writeFileAtomic(dir_.caseFile(lost), caseJson(spec_, r));
      count(true);
    }
    if (!queue_.empty()) start(k);
  }

  const SweepSpec& spec_;
  const CaseBuilder& b_;
  const SweepDir& dir_;
  std::deque<long> queue_;
  std::filesystem::path exe_;
  std::vector<Worker> workers_;
  ProgressBar bar_;
  EngineRun run_;
  long alive_ = 0;
};

}  // namespace

EngineRun runLocal(const SweepSpec& spec, const CaseBuilder& b, const SweepDir& dir,
                   const std::vector<long>& pending, const LocalOptions& opt) {
  if (pending.empty()) return EngineRun{};
  const int n = std::max(1, std::min<int>(opt.workers > 0 ? opt.workers : onlineCpus(),
                                          static_cast<int>(pending.size())));
  const StopSignals signals;
  Pool pool(spec, b, dir, pending, opt, n);
  return pool.run();
}

}  // namespace fssim::sweep
