#include "orchestrator/observers/checkpoints.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace angio::orchestrator {

namespace fs = std::filesystem;

void CheckpointObserver::step_completed(const StepResult& result, const StepTimings&) {
  const Step& step = result.step;
  if (interval_ == 0 || step.kind != StepKind::kCoupled || step.index % interval_ != 0) return;
  char name[32];
  std::snprintf(name, sizeof name, "step_%04u", step.index);
  const fs::path dir = fs::path(run_dir_) / "checkpoints" / name;
  fs::create_directories(dir);
  for (Origin service : {Origin::kGrowth, Origin::kMechanics}) {
    const v1::CheckpointReply reply = request_(service, step.index);
    const std::string stem = origin_name(service);
    std::ofstream(dir / (stem + ".state"), std::ios::binary) << reply.state();
    std::ofstream(dir / (stem + ".format")) << reply.format() << "\n";
  }
}

}  // namespace angio::orchestrator
