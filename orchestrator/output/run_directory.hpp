#pragma once
// The run directory a researcher opens (docs/orchestrator.md#run-directory).
//
// create() makes DIR.partial (DIR and DIR.partial must not exist yet: a run never overwrites
// another one). While the run goes, everything is written there. finish() writes summary.json,
// adds a FAILED or INTERRUPTED file with the reason when the status is not "completed", and renames
// DIR.partial to DIR. A directory still called DIR.partial is a run whose angio-run was killed
// outright. Throws std::runtime_error with the path on I/O failure.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/probes.hpp"

namespace angio::orchestrator {

class RunDirectory {
 public:
  static RunDirectory create(const std::string& final_path);
  // A resumed run: the directory of an unfinished run, found as DIR (finished "interrupted" or
  // "failed") or as DIR.partial (killed). It is DIR.partial again while the run goes on; the
  // ending it had (summary.json, FAILED, INTERRUPTED) is removed.
  static RunDirectory reopen(const std::string& final_path);

  const std::string& path() const { return partial_; }  // where files go while running
  const std::string& final_path() const { return final_; }
  std::string file(const std::string& name) const { return partial_ + "/" + name; }
  void write_text(const std::string& name, const std::string& text) const;

  // status: "completed", "failed" or "interrupted"; summary gets "status" and "reason" added.
  void finish(const std::string& status, const std::string& reason, nlohmann::json summary);
  bool finished() const { return finished_; }

 private:
  RunDirectory(std::string final_path, std::string partial)
      : final_(std::move(final_path)), partial_(std::move(partial)) {}
  std::string final_;
  std::string partial_;
  bool finished_ = false;
};

// stats.csv: one row per step, flushed per row so a failed run keeps its rows.
struct StepStats {
  std::uint32_t step = 0;
  double time = 0;
  std::uint32_t tips = 0;
  std::uint32_t stress_sprouts = 0;
  std::uint32_t segments = 0;
  double length = 0;
  std::uint32_t branch_points = 0;
  std::uint32_t anastomoses = 0;
  double phi = 0;
  std::vector<double> probes;  // one per probe column (the run's ProbeSet, e.g. a box's exx, eyy, ezz)
  std::uint32_t newton_iterations = 0;
  double growth_compute = 0, growth_wait = 0;
  double mechanics_compute = 0, mechanics_wait = 0;
  double wall = 0;
};

class StatsTable {
 public:
  // The probes' columns come after phi, in their order.
  StatsTable(const std::string& path, std::vector<geometry::ProbeColumn> probes);
  // A resumed run's table: keeps the header and the rows of steps 0 .. last_step, appends after.
  static StatsTable continue_after(const std::string& path, std::vector<geometry::ProbeColumn> probes,
                                   std::uint32_t last_step);
  void add(const StepStats& row);
  std::string header() const;

 private:
  explicit StatsTable(std::vector<geometry::ProbeColumn> probes) : probes_(std::move(probes)) {}
  std::vector<geometry::ProbeColumn> probes_;
  std::string path_;
  std::ofstream out_;
};

}  // namespace angio::orchestrator
