#include "orchestrator/session/run_resumption.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "orchestrator/session/session.hpp"
#include "protocol/checkpoint_blob.hpp"
#include "protocol/trace.hpp"

namespace angio::orchestrator {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPartial = ".partial";

[[noreturn]] void refuse(int code, const std::string& reason) { throw ResumeRefused(code, reason); }

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Found {
  std::string final_dir;
  fs::path dir;  // where it is now: DIR or DIR.partial
};

// DIR or DIR.partial, whichever was given, to the one that exists.
Found find_run(std::string given) {
  while (given.size() > 1 && given.back() == '/') given.pop_back();
  std::string final_dir = given;
  if (final_dir.size() > std::strlen(kPartial) &&
      final_dir.compare(final_dir.size() - std::strlen(kPartial), std::string::npos, kPartial) == 0)
    final_dir.resize(final_dir.size() - std::strlen(kPartial));
  const std::string partial = final_dir + kPartial;
  const bool has_final = fs::is_directory(final_dir), has_partial = fs::is_directory(partial);
  if (has_final && has_partial)
    refuse(kExitConfigError, final_dir + " and " + partial + " both exist: which one is the run "
                             "to resume is not clear");
  if (!has_final && !has_partial)
    refuse(kExitConfigError, final_dir + ": no such run directory (nor " + partial + ")");
  return {final_dir, has_final ? fs::path(final_dir) : fs::path(partial)};
}

// A finished directory says how it ended; a .partial one was killed.
void require_unfinished(const Found& run) {
  if (run.dir.string() != run.final_dir) return;
  const fs::path summary = run.dir / "summary.json";
  if (!fs::exists(summary))
    refuse(kExitConfigError, run.final_dir + ": no summary.json: not a run directory");
  std::string status;
  try {
    status = nlohmann::json::parse(slurp(summary)).at("status").get<std::string>();
  } catch (const std::exception& e) {
    refuse(kExitConfigError, summary.string() + ": unreadable (" + e.what() + ")");
  }
  if (status == "completed") refuse(kExitCompleted, run.final_dir + ": already complete");
}

protocol::Trace read_run_trace(const fs::path& dir) {
  try {
    return protocol::read_trace((dir / "trace.pb").string());
  } catch (const std::exception& e) {
    refuse(kExitNoCheckpoint, std::string("cannot resume without the run's trace: ") + e.what());
  }
}

RunConfig load_own_config(const fs::path& dir, const protocol::Trace& trace,
                          const std::string& program_dir) {
  const fs::path path = dir / "config.yaml";
  RunConfig config;
  try {
    LoadOptions options;
    options.program_dir = program_dir;
    config = load_config(path.string(), options);
  } catch (const ConfigError& e) {
    std::string all;
    for (const auto& p : e.problems()) all += "\n" + p;
    refuse(kExitConfigError, path.string() + " is not a valid config:" + all);
  } catch (const std::exception& e) {
    refuse(kExitConfigError, e.what());
  }
  if (resolved_yaml(config) != trace.header.config_yaml())
    refuse(kExitConfigError, path.string() + " was changed after the run started (it differs from "
                             "the config recorded in trace.pb): resume runs the run's own config; "
                             "start a new run for another one");
  return config;
}

v1::CheckpointReply read_state(const CheckpointRecord& c, const char* service, const char* kind) {
  v1::CheckpointReply saved;
  const fs::path dir(c.dir);
  saved.set_state(slurp(dir / (std::string(service) + ".state")));
  std::string format = slurp(dir / (std::string(service) + ".format"));
  while (!format.empty() && std::isspace(static_cast<unsigned char>(format.back()))) format.pop_back();
  const std::string sealed = checkpoint::check_sealed(saved.state(), kind);
  if (sealed != format)
    throw std::runtime_error(std::string(service) + ".format says " + format + ", the state is " + sealed);
  saved.set_format(format);
  return saved;
}

Step step_of(std::uint32_t index, const std::vector<double>& times) {
  if (index == 0) return {StepKind::kInitial, 0, 0.0, 0.0};
  return {StepKind::kCoupled, index, index == 1 ? 0.0 : times.at(index - 2), times.at(index - 1)};
}

// Steps 0 .. k and each channel's numbering from the records before the cut.
void replay_trace(const protocol::Trace& trace, std::size_t records, const RunConfig& config,
                  ResumePoint& point) {
  const std::vector<double> times = step_times(config.run);
  const std::uint32_t k = point.checkpoint.step;
  std::map<std::uint32_t, RecordedStep> steps;
  for (std::size_t i = 0; i < records; ++i) {
    const v1::TraceRecord& record = trace.records[i];
    const v1::Envelope e = protocol::record_envelope(record);
    Numbering& n = record.channel() == "growth" ? point.growth_numbering : point.mechanics_numbering;
    (record.direction() == v1::REQUEST ? n.last_request : n.last_reply) = e.sequence();
    if (e.has_growth_reply()) {
      RecordedStep& s = steps[e.step()];
      s.step = step_of(e.step(), times);
      s.growth = e.growth_reply();
    } else if (e.has_mechanics_reply()) {
      steps[e.step()].solves.push_back(e.mechanics_reply());
    }
  }
  for (std::uint32_t n = 0; n <= k; ++n) {
    const auto it = steps.find(n);
    if (it == steps.end() || it->second.solves.size() != config.coupling.solves_per_step())
      throw std::runtime_error("trace.pb does not hold step " + std::to_string(n) + " whole");
    point.steps.push_back(std::move(it->second));
  }
}

// The kept part of the trace: up to the checkpoint's cut, which must fall between records.
std::size_t records_before(const protocol::Trace& trace, std::uint64_t cut) {
  if (cut == trace.header_end) return 0;
  const auto it = std::find(trace.record_ends.begin(), trace.record_ends.end(), cut);
  if (it == trace.record_ends.end())
    throw std::runtime_error("its trace position (byte " + std::to_string(cut) +
                             ") is not the end of a whole record of trace.pb");
  return static_cast<std::size_t>(it - trace.record_ends.begin()) + 1;
}

bool try_checkpoint(const CheckpointRecord& c, const protocol::Trace& trace, const RunConfig& config,
                    ResumePoint& point, std::string& problem) {
  try {
    if (c.step > step_times(config.run).size()) throw std::runtime_error("a step after the last");
    point.checkpoint = c;
    point.growth_state = read_state(c, "growth", "angio-growth");
    point.mechanics_state = read_state(c, "mechanics", "angio-mechanics");
    point.steps.clear();
    point.growth_numbering = point.mechanics_numbering = {};
    replay_trace(trace, records_before(trace, c.trace_bytes), config, point);
    return true;
  } catch (const std::exception& e) {
    problem = "checkpoints/" + fs::path(c.dir).filename().string() + ": " + e.what();
    return false;
  }
}

std::string next_handshake_name(const fs::path& dir) {
  for (int n = 1;; ++n) {
    const std::string name = "resumes/resume_" + std::to_string(n) + ".pb";
    if (!fs::exists(dir / name)) return name;
  }
}

}  // namespace

ResumePoint prepare_resume(const std::string& given, const std::string& program_dir) {
  const Found run = find_run(given);
  require_unfinished(run);
  if (!fs::exists(run.dir / "config.yaml"))
    refuse(kExitConfigError, run.dir.string() + ": no config.yaml: not a run directory");
  const protocol::Trace trace = read_run_trace(run.dir);
  if (trace.header.build_id() != protocol::build_id())
    refuse(kExitOtherBuild, "the run was written by build " + trace.header.build_id() +
                                ", this is build " + protocol::build_id() +
                                ": resume it with that build (or start it afresh with this one)");
  ResumePoint point;
  point.config = load_own_config(run.dir, trace, program_dir);
  point.config.run.output_dir = run.final_dir;
  point.final_dir = run.final_dir;
  point.run_id = trace.header.run_id();
  const CheckpointListing listing = list_checkpoints(run.dir.string());
  point.skipped = listing.problems;
  for (const CheckpointRecord& c : listing.checkpoints) {
    std::string problem;
    if (try_checkpoint(c, trace, point.config, point, problem)) {
      point.handshake_trace = next_handshake_name(run.dir);
      return point;
    }
    point.skipped.push_back(problem);
  }
  std::string why = listing.checkpoints.empty() && listing.problems.empty()
                        ? " (none was written: set run.checkpoint_interval, or stop runs with SIGTERM)"
                        : ":";
  for (const auto& p : point.skipped) why += "\n  " + p;
  refuse(kExitNoCheckpoint, run.dir.string() + ": no valid checkpoint to resume from" + why);
}

}  // namespace angio::orchestrator
