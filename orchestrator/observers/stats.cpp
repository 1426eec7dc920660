#include "orchestrator/observers/stats.hpp"

namespace angio::orchestrator {

StepStats step_stats(const StepResult& result, const StepTimings& timings, const geometry::ProbeSet& probes) {
  StepStats s;
  s.step = result.step.index;
  s.time = result.step.time_end;
  const auto& st = result.growth.statistics();
  s.tips = st.active_tips();
  s.stress_sprouts = st.stress_sprouts();
  s.segments = st.segments();
  s.length = st.total_length();
  s.branch_points = st.branch_points();
  s.anastomoses = st.anastomoses();
  s.phi = st.mean_phi();
  for (const auto& solve : result.solves) s.newton_iterations += solve.report().newton_iterations();
  if (!result.solves.empty()) {
    const auto& u = result.solves.back().kinematics().displacement();
    s.probes = probes.evaluate(std::vector<double>(u.begin(), u.end()));
  } else {
    s.probes.assign(probes.columns().size(), 0.0);
  }
  s.growth_compute = timings.growth.compute;
  s.growth_wait = timings.growth.wait;
  s.mechanics_compute = timings.mechanics.compute;
  s.mechanics_wait = timings.mechanics.wait;
  s.wall = timings.wall;
  return s;
}

void StatsObserver::step_completed(const StepResult& result, const StepTimings& timings) {
  if (result.step.kind == StepKind::kFinal) return;
  table_->add(step_stats(result, timings, *probes_));
}

}  // namespace angio::orchestrator
