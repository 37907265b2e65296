#include "fssim/jobs/run_outputs.hpp"

#include "fssim/render/gl_context.hpp"
#include "fssim/render/render_job.hpp"
#include "fssim/simulation/outputs.hpp"

namespace fssim {

namespace {

// Whether `file` is a still of request `name` at some time: NAME_tS.mmm.png (stillFileName).
bool isStillOf(const std::string& file, const std::string& name) {
  const std::string head = name + "_t", tail = ".png";
  if (file.size() <= head.size() + tail.size() || file.compare(0, head.size(), head) != 0 ||
      file.compare(file.size() - tail.size(), tail.size(), tail) != 0)
    return false;
  const std::string t = file.substr(head.size(), file.size() - head.size() - tail.size());
  const std::size_t dot = t.find('.');
  if (dot == std::string::npos || dot == 0 || t.size() - dot != 4) return false;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (i != dot && (t[i] < '0' || t[i] > '9')) return false;
  return true;
}

// An older run's stills of the requests just drawn, at times this run did not draw, would sit
// beside this run's as if they were of it: they go.
void removeOlderStills(const std::filesystem::path& dir, const std::vector<RenderRequest>& reqs,
                       const std::vector<std::filesystem::path>& written) {
  std::error_code ec;
  std::vector<std::filesystem::path> old;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    for (const RenderRequest& q : reqs)
      if (q.kind == RenderKind::Still && isStillOf(f, q.name)) old.push_back(e.path());
  }
  for (const auto& p : old) {
    bool kept = false;
    for (const auto& w : written) kept = kept || w.filename() == p.filename();
    if (!kept) std::filesystem::remove(p, ec);
  }
}

}  // namespace

void writeRunAndRenders(const Simulation& sim, RunResult& r, const std::filesystem::path& dir,
                        const std::vector<RenderRequest>& reqs, bool progress) {
  writeRunAndRenders(sim.model(), sim.scenario(), r, dir, reqs, progress);
}

void writeRunAndRenders(const CompiledModel& cm, const Scenario& s, RunResult& r,
                        const std::filesystem::path& dir, const std::vector<RenderRequest>& reqs,
                        bool progress) {
  r.out_dir = dir;
  r.files = writeRunOutputs(s, r, dir);
  r.notices.clear();  // this writing's own (a second write does not repeat the first's)
  if (reqs.empty()) return;
  RenderJobOptions ro;
  ro.out_dir = dir;
  ro.progress = progress;
  ro.rule_events = r.rule_events;
  ro.gl = OffscreenGl::shared();  // one context for every request of this run
  for (const RenderResult& rr : renderRecorded(cm, r.state, r.t_end, reqs, ro)) {
    for (const auto& f : rr.files) r.files.push_back(f);
    if (!rr.notice.empty()) r.notices.push_back(rr.notice);
  }
  removeOlderStills(dir, reqs, r.files);
}

}  // namespace fssim
