#include "orchestrator/observers/run_record.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <ctime>

#include "protocol/trace.hpp"

namespace angio::orchestrator {

namespace {

// Growth's state: the time it reached, the alignment histogram and the network counts.
nlohmann::json growth_summary(const v1::GrowthStatistics& st) {
  return {
      {"time", st.time()},
      {"alignment_histogram",
       {{"bin_width_deg", st.alignment_bin_width_deg()},
        {"fractions", std::vector<double>(st.alignment_histogram().begin(),
                                          st.alignment_histogram().end())}}},
      {"counts",
       {{"active_tips", st.active_tips()},
        {"stress_sprouts", st.stress_sprouts()},
        {"segments", st.segments()},
        {"total_length_um", st.total_length()},
        {"branch_points", st.branch_points()},
        {"anastomoses", st.anastomoses()},
        {"free_ends", st.free_ends()},
        {"fragments", st.fragments()}}},
      {"mean_phi", st.mean_phi()},
  };
}

// Where and when the record was made, and by which build (the id traces carry too).
nlohmann::json provenance() {
  std::array<char, 256> host{};
  if (gethostname(host.data(), host.size() - 1) != 0) host[0] = '\0';
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::array<char, 32> when{};
  std::strftime(when.data(), when.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return {{"build", protocol::build_id()}, {"host", host.data()}, {"finished_utc", when.data()}};
}

// What a fidelity target chose and the error its table predicts for it.
nlohmann::json fidelity_record(const FidelityChoice& f) {
  nlohmann::json target = nlohmann::json::object();
  if (f.target.contraction_error) target["contraction_error"] = *f.target.contraction_error;
  if (f.target.displacement_error) target["displacement_error"] = *f.target.displacement_error;
  std::vector<std::string> settings;
  for (const auto& [path, value] : f.chosen.settings) settings.push_back("mechanics." + path + "=" + value);
  return {{"target", target},
          {"chosen", f.chosen.name},
          {"settings", settings},
          {"predicted_error", {{"contraction_error", f.chosen.error.contraction}, {"displacement_error", f.chosen.error.displacement}}},
          {"predicted_seconds_per_solve", f.chosen.seconds_per_solve},
          {"table", {{"origin", f.table_origin}, {"scene", f.table_scene}, {"date", f.table_date}, {"solves", f.table_solves}}},
          {"meaning", std::string("errors are ") + kFidelityErrorMeaning}};
}

// The units of this file and of stats.csv, so that neither needs the docs to be read.
nlohmann::json units() {
  return {{"time", "d (days since seeding)"},
          {"length", "µm (total_length_um, stats.csv length)"},
          {"probes", "each probe's unit and meaning as its stats.csv column's in stats.csv-metadata.json (a box's exx, eyy, ezz: contraction, > 0 when the gel shrinks)"},
          {"phi", "vessel volume fraction, dimensionless"},
          {"wall_time_s", "s"},
          {"alignment_histogram", "fraction of the imaged region's vessel length per bin of angle to x"}};
}

}  // namespace

void RunRecordObserver::run_started(const RunStart& start) {
  run_id_ = start.run_id;
  step_times_ = start.step_times;
  run_dir_.write_text("config.yaml", resolved_yaml(config_));
}

void RunRecordObserver::service_ready(const ServiceReady& service) {
  services_[service.service] = {{"name", service.reply.service_name()},
                                {"version", service.reply.service_version()},
                                {"backend", service.reply.backend()},
                                {"endpoint", service.endpoint}};
}

void RunRecordObserver::run_resumed(const RunStart& start, std::uint32_t) {
  run_id_ = start.run_id;
  step_times_ = start.step_times;
}

void RunRecordObserver::count(const StepResult& result) {
  for (const auto& solve : result.solves) newton_total_ += solve.report().newton_iterations();
  if (!result.solves.empty()) {
    const auto& u = result.solves.back().kinematics().displacement();
    last_probes_ = config_.probe_set->evaluate(std::vector<double>(u.begin(), u.end()));
  }
}

void RunRecordObserver::run_finished(const RunOutcome& outcome) {
  run_dir_.finish(outcome.status, outcome.reason, summary(outcome));
}

// Each probe's value on the last solve (0 before any): a displacement probe's as {ux, uy, uz}.
nlohmann::json RunRecordObserver::probe_values() const {
  const auto& specs = config_.probe_set->specs();
  std::vector<double> v = last_probes_;
  v.resize(config_.probe_set->columns().size(), 0.0);
  nlohmann::json out = nlohmann::json::object();
  std::size_t i = 0;
  for (const auto& spec : specs) {
    if (spec.kind == geometry::ProbeKind::Displacement) out[spec.name] = {{"ux", v[i]}, {"uy", v[i + 1]}, {"uz", v[i + 2]}}, i += 3;
    else out[spec.name] = v[i++];
  }
  return out;
}

nlohmann::json RunRecordObserver::summary(const RunOutcome& outcome) const {
  const ServiceTime& g = outcome.growth;
  const ServiceTime& m = outcome.mechanics;
  const double waits = g.wait + m.wait, computes = g.compute + m.compute;
  nlohmann::json s = growth_summary(outcome.last_growth);
  s.update({
      {"run_id", run_id_},
      {"seed", config_.run.seed},
      {"steps", step_times_.size()},
      {"end_time", step_times_.empty() ? 0.0 : step_times_.back()},
      {"last_step", outcome.last_step},
      {"last_request", outcome.last_request},
      {"probes", probe_values()},
      {"newton_iterations", newton_total_},
      {"wall_time_s",
       {{"total", outcome.wall},
        {"growth_compute", g.compute},
        {"mechanics_compute", m.compute},
        {"growth_wait", g.wait},
        {"mechanics_wait", m.wait},
        {"transport", std::max(0.0, waits - computes)},
        {"orchestrator", std::max(0.0, outcome.wall - waits)}}},
      {"frames", frames_.frames()},
      {"services", services_},
      {"units", units()},
  });
  if (config_.fidelity) s["fidelity"] = fidelity_record(*config_.fidelity);
  s.update(provenance());
  return s;
}

}  // namespace angio::orchestrator
