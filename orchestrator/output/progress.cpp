#include "orchestrator/output/progress.hpp"

#include <cmath>

namespace angio::orchestrator {

std::string Progress::duration(double seconds) {
  char buffer[64];
  if (seconds < 0 || !std::isfinite(seconds)) return "?";
  if (seconds < 60) {
    std::snprintf(buffer, sizeof buffer, "%.1f s", seconds);
  } else if (seconds < 3600) {
    const int s = static_cast<int>(std::lround(seconds));
    std::snprintf(buffer, sizeof buffer, "%dm%02ds", s / 60, s % 60);
  } else {
    const int m = static_cast<int>(std::lround(seconds / 60));
    std::snprintf(buffer, sizeof buffer, "%dh%02dm", m / 60, m % 60);
  }
  return buffer;
}

void Progress::step(const StepStats& s, const std::vector<geometry::ProbeColumn>& probes, std::uint32_t steps,
                    double eta_seconds) {
  if (mode_ == ProgressMode::kQuiet) return;
  if (mode_ == ProgressMode::kJson) {
    nlohmann::json values = nlohmann::json::object();
    for (std::size_t i = 0; i < probes.size() && i < s.probes.size(); ++i) values[probes[i].name] = s.probes[i];
    event({{"event", "step"},
           {"step", s.step},
           {"steps", steps},
           {"day", s.time},
           {"tips", s.tips},
           {"segments", s.segments},
           {"newton_iterations", s.newton_iterations},
           {"probes", values},
           {"wall_s", s.wall},
           {"eta_s", eta_seconds}});
    return;
  }
  std::fprintf(out_,
               "angio-run: step %3u/%u  day %6.3f  tips %6u  segments %7u  newton %2u  "
               "step %s  ETA %s\n",
               s.step, steps, s.time, s.tips, s.segments, s.newton_iterations,
               duration(s.wall).c_str(), duration(eta_seconds).c_str());
  std::fflush(out_);
}

void Progress::event(const nlohmann::json& event) {
  if (mode_ != ProgressMode::kJson) return;
  std::fprintf(out_, "%s\n", event.dump().c_str());
  std::fflush(out_);
}

void Progress::note(const std::string& text) {
  if (mode_ != ProgressMode::kText) return;
  std::fprintf(out_, "angio-run: %s\n", text.c_str());
  std::fflush(out_);
}

}  // namespace angio::orchestrator
