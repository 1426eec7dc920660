// angio-run CONFIG.yaml [--set key.path=value]... [--dry-run] [--quiet | --progress json]
// angio-run --resume RUN_DIR [--quiet | --progress json]
// angio-run --list-parameters
// Reads and validates the config (exit 2 on any problem, nothing created), then runs the
// co-simulation (exit 0 completed, 3 failed, 75 interrupted with a checkpoint, 130 interrupted
// without one). --resume continues an unfinished run from its last valid checkpoint, or refuses
// (0 already complete, 2, 4 no valid checkpoint, 5 another build). See docs/orchestrator.md.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "orchestrator/config/run_config.hpp"
#include "orchestrator/session/run_resumption.hpp"
#include "orchestrator/session/session.hpp"
#include "orchestrator/supervision/interrupt.hpp"
#include "protocol/version.hpp"

namespace {

std::string program_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

// --resume: the checks first (nothing is changed when they refuse), then the run goes on.
int resume(const std::string& dir, const angio::orchestrator::SessionOptions& options) {
  using namespace angio::orchestrator;
  try {
    const ResumePoint point = prepare_resume(dir, program_dir());
    for (const auto& skipped : point.skipped)
      std::fprintf(stderr, "angio-run: passed over %s\n", skipped.c_str());
    install_interrupt_handlers();
    return resume_session(point, options);
  } catch (const ResumeRefused& e) {
    std::fprintf(stderr, "angio-run: %s%s\n", e.exit_code() == kExitCompleted ? "" : "cannot resume: ",
                 e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "angio-run: cannot resume: %s\n", e.what());
    return kExitConfigError;
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace angio::orchestrator;
  CLI::App app{"angio-run: co-simulation of angiogenesis in a collagen gel (growth + mechanics)"};
  std::string config_path, resume_dir;
  std::vector<std::string> overrides;
  bool dry_run = false, quiet = false, list_parameters = false;
  std::string progress = "text";
  app.add_option("config", config_path, "run configuration (YAML)");
  app.add_flag("--list-parameters", list_parameters,
               "print every model parameter with default, range, unit and meaning (Markdown) and exit");
  app.add_option("--set", overrides, "override a config value: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->take_all();
  app.add_flag("--dry-run", dry_run, "validate, print the resolved config and exit");
  auto* resume_option = app.add_option("--resume", resume_dir,
                                "continue the unfinished run in this directory (DIR or DIR.partial) "
                                "from its last checkpoint, with its own config.yaml");
  resume_option->excludes("config")->excludes("--set")->excludes("--dry-run");
  app.add_flag("-q,--quiet", quiet, "no progress output (errors only)");
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "text progress: also a line per mechanics solve (Newton, linear solver, sigma_A error)");
  app.add_option("--progress", progress, "progress format on stderr")
      ->check(CLI::IsMember({"text", "json", "quiet"}));
  app.set_version_flag("--version", [] { return angio::protocol::version_line("angio-run"); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitConfigError;
  }

  if (list_parameters) {
    std::cout << parameter_reference();
    return kExitCompleted;
  }
  SessionOptions options;
  options.progress = quiet || progress == "quiet" ? ProgressMode::kQuiet
                     : progress == "json"         ? ProgressMode::kJson
                                                  : ProgressMode::kText;
  options.verbose = verbose;
  if (!resume_dir.empty()) return resume(resume_dir, options);
  if (config_path.empty()) {
    std::fprintf(stderr, "angio-run: a config file is required (see --help)\n");
    return kExitConfigError;
  }

  RunConfig config;
  try {
    LoadOptions options;
    options.overrides = overrides;
    options.program_dir = program_dir();
    config = load_config(config_path, options);
  } catch (const ConfigError& e) {
    for (const auto& p : e.problems()) std::fprintf(stderr, "%s\n", p.c_str());
    std::fprintf(stderr, "angio-run: %zu problem%s in the configuration; nothing was started\n",
                 e.problems().size(), e.problems().size() == 1 ? "" : "s");
    return kExitConfigError;
  }
  if (config.fidelity && (dry_run || options.progress == ProgressMode::kText))
    std::fprintf(stderr, "angio-run: %s\n", config.fidelity->explanation().c_str());
  if (dry_run) {
    std::cout << resolved_yaml(config);
    // On stderr, so that stdout stays the resolved config that load_config reads back.
    std::fprintf(stderr, "angio-run: memory estimate (order of magnitude): %s\n", memory_estimate(config).c_str());
    return kExitCompleted;
  }

  install_interrupt_handlers();
  try {
    return run_session(config, options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "angio-run: %s\n", e.what());
    return kExitConfigError;
  }
}
