#include "orchestrator/observers/checkpoints.hpp"

#include "orchestrator/output/atomic_file.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace angio::orchestrator {

namespace fs = std::filesystem;

namespace {

std::string folder_name(std::uint32_t step) {
  char name[32];
  std::snprintf(name, sizeof name, "step_%04u", step);
  return name;
}

// Flushed and closed with the errors checked: a checkpoint that did not reach the disk whole must
// fail the run now, not a resume later.
void write_file(const fs::path& path, const std::string& bytes) { write_file_atomically(path.string(), bytes); }

CheckpointRecord read_record(const fs::path& dir) {
  std::ifstream in(dir / "checkpoint.json");
  if (!in) throw std::runtime_error("no checkpoint.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  CheckpointRecord r;
  r.step = j.at("step").get<std::uint32_t>();
  r.trace_bytes = j.at("trace_bytes").get<std::uint64_t>();
  r.taken = j.at("taken").get<std::string>();
  r.dir = dir.string();
  if (dir.filename().string() != folder_name(r.step))
    throw std::runtime_error("checkpoint.json names step " + std::to_string(r.step));
  return r;
}

}  // namespace

CheckpointListing list_checkpoints(const std::string& run_dir) {
  CheckpointListing listing;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(run_dir) / "checkpoints", ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || name.rfind("step_", 0) != 0) continue;  // .partial: never finished
    try {
      listing.checkpoints.push_back(read_record(entry.path()));
    } catch (const std::exception& e) {
      listing.problems.push_back("checkpoints/" + name + ": " + e.what());
    }
  }
  std::sort(listing.checkpoints.begin(), listing.checkpoints.end(),
            [](const CheckpointRecord& a, const CheckpointRecord& b) { return a.step > b.step; });
  return listing;
}

void CheckpointObserver::run_resumed(const RunStart&, std::uint32_t checkpoint_step) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(run_dir_) / "checkpoints", ec)) {
    const std::string name = entry.path().filename().string();
    const bool unfinished = name.rfind(".step_", 0) == 0;
    const bool later = name.rfind("step_", 0) == 0 && name > folder_name(checkpoint_step);
    if (unfinished || later) fs::remove_all(entry.path(), ec);
  }
  last_written_ = checkpoint_step;
  any_written_ = true;
}

void CheckpointObserver::step_completed(const StepResult& result, const StepTimings&) {
  const Step& step = result.step;
  if (interval_ == 0 || step.kind != StepKind::kCoupled || step.index % interval_ != 0) return;
  write(step.index, "interval");
}

void CheckpointObserver::write_on_signal(const Step& step) {
  if (step.kind == StepKind::kFinal || (any_written_ && last_written_ == step.index)) return;
  write(step.index, "signal");
}

void CheckpointObserver::write(std::uint32_t step, const char* taken) {
  if (flush_outputs_) flush_outputs_();
  const fs::path root = fs::path(run_dir_) / "checkpoints";
  const fs::path dir = root / folder_name(step);
  const fs::path partial = root / ("." + folder_name(step) + ".partial");
  fs::remove_all(partial);
  fs::create_directories(partial);
  // An uninterrupted run has no signal checkpoint: its requests are cut off the trace on resume.
  const std::uint64_t before = trace_position_();
  for (Origin service : {Origin::kGrowth, Origin::kMechanics}) {
    const v1::CheckpointReply reply = request_(service, step);
    const std::string stem = origin_name(service);
    write_file(partial / (stem + ".state"), reply.state());
    write_file(partial / (stem + ".format"), reply.format() + "\n");
  }
  const std::uint64_t cut = std::string(taken) == "signal" ? before : trace_position_();
  const nlohmann::json record{{"step", step}, {"trace_bytes", cut}, {"taken", taken}};
  write_file(partial / "checkpoint.json", record.dump(2) + "\n");
  fs::remove_all(dir);
  fs::rename(partial, dir);
  last_written_ = step;
  any_written_ = true;
}

void CheckpointObserver::run_finished(const RunOutcome& outcome) {
  if (outcome.status != "completed") return;
  std::error_code ec;
  for (const CheckpointRecord& c : list_checkpoints(run_dir_).checkpoints)
    if (c.taken == "signal") fs::remove_all(c.dir, ec);
  fs::remove(fs::path(run_dir_) / "checkpoints", ec);  // only when empty
}

}  // namespace angio::orchestrator
