#include "fssim/jobs/compare_job.hpp"

namespace fssim::jobs {

CompareResult runCompare(const CompareJob& job) {
  CompareResult res;
  Simulation sim(job.scenario);
  const Scenario& s = *job.scenario;
  res.run = compare::runForComparison(sim, job.max_duration, job.progress);
  res.comparison = compare::compareRun(s, res.run);
  if (!job.dir) return res;
  res.written = compare::writeComparison(res.comparison, *job.dir, job.plots);
  if (job.video)
    res.video = compare::renderGhostVideo(sim.model(), s, res.run, res.comparison, *job.dir,
                                          *job.video);
  return res;
}

}  // namespace fssim::jobs
