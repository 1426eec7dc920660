#pragma once
// Progress on stderr: one human line per step (text), one JSON object per line (json, for
// scripts and tests: events "started", "step", "finished"), or nothing but errors (quiet).
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "orchestrator/output/run_directory.hpp"

namespace angio::orchestrator {

enum class ProgressMode { kText, kJson, kQuiet };

class Progress {
 public:
  Progress(ProgressMode mode, std::FILE* out = stderr) : mode_(mode), out_(out) {}
  // `steps` is N; eta_seconds < 0 = unknown; `probes` names s.probes.
  void step(const StepStats& s, const std::vector<geometry::ProbeColumn>& probes, std::uint32_t steps,
            double eta_seconds);
  void event(const nlohmann::json& event);  // json mode only
  void note(const std::string& text);       // text mode only
  ProgressMode mode() const { return mode_; }

  static std::string duration(double seconds);  // "3.2 s", "4m05s", "1h02m"

 private:
  ProgressMode mode_;
  std::FILE* out_;
};

}  // namespace angio::orchestrator
