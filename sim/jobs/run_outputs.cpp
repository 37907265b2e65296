#include "fssim/jobs/run_outputs.hpp"

#include "fssim/render/gl_context.hpp"
#include "fssim/render/render_job.hpp"
#include "fssim/simulation/outputs.hpp"

namespace fssim {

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
}

}  // namespace fssim
