#pragma once
// angio-run --resume DIR: whether and from where an unfinished run can go on
// (docs/orchestrator.md#resume). prepare_resume() only reads; the session then reopens the
// directory at the checkpoint (session.hpp, resume_session).
//
// It refuses, with the reason, and the exit code the refusal carries:
//   0  the run completed already ("already complete": nothing to do)
//   2  DIR is not a run directory, both DIR and DIR.partial exist, or config.yaml is unreadable,
//      invalid or differs from the config the run started with (trace.pb's header)
//   4  no valid checkpoint: none written, or each one incomplete, corrupt (checksum) or not
//      matching the trace
//   5  another build wrote the run (trace.pb's build id): its services may not continue it exactly
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "orchestrator/config/run_config.hpp"
#include "orchestrator/coupling/coupling_scheme.hpp"
#include "orchestrator/observers/checkpoints.hpp"

namespace angio::orchestrator {

inline constexpr int kExitNoCheckpoint = 4;
inline constexpr int kExitOtherBuild = 5;

class ResumeRefused : public std::runtime_error {
 public:
  ResumeRefused(int exit_code, const std::string& reason)
      : std::runtime_error(reason), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

// A step completed before the checkpoint, as trace.pb recorded its replies.
struct RecordedStep {
  Step step;
  v1::GrowthReply growth;
  std::vector<v1::MechanicsReply> solves;
  StepResult result() const { return {step, growth, solves}; }
};

// The sequences of the last request and the last reply the kept trace holds on one channel.
struct Numbering {
  std::uint64_t last_request = 0;
  std::uint64_t last_reply = 0;
};

struct ResumePoint {
  RunConfig config;        // the run's own config.yaml; run.output_dir is DIR as found
  std::string final_dir;   // DIR (found as DIR or as DIR.partial)
  std::string run_id;      // trace.pb's
  CheckpointRecord checkpoint;
  v1::CheckpointReply growth_state, mechanics_state;
  std::vector<RecordedStep> steps;  // 0 .. checkpoint.step
  Numbering growth_numbering, mechanics_numbering;
  std::string handshake_trace;      // "resumes/resume_N.pb": this resume's Init and Restore
  std::vector<std::string> skipped;  // later checkpoints passed over, with the reason
};

// `dir`: DIR or DIR.partial; `program_dir`: where angio-run lives (for the default services).
// Throws ResumeRefused.
ResumePoint prepare_resume(const std::string& dir, const std::string& program_dir);

}  // namespace angio::orchestrator
