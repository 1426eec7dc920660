#pragma once
// The fidelity table: what a scene's `fidelity:` target chooses from (docs/speed_accuracy.md,
// "Fidelity per scene"). Each row is one whole mechanics setting with its measured cost and its
// measured error against the most accurate setting, path by path (tools/speed_accuracy.py
// --fidelity-table). The shipped table (lac_fidelity_table.json, measured on the LAC scene) is
// compiled in; a user may measure their own scene and name the file instead.
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace angio::orchestrator {

// The errors a target may bound, both maxima over every solve of the recorded run:
//   contraction_error   |ε − ε_ref| of the box's ε_xx, ε_yy, ε_zz (model.md §1), strain units
//   displacement_error  |u − u_ref| / max |u_ref| over every node
struct FidelityErrors {
  double contraction = 0, displacement = 0;
};

struct FidelityRow {
  std::string name;
  std::vector<std::pair<std::string, std::string>> settings;  // mechanics-relative path, YAML value
  double seconds_per_solve = 0;  // the mechanics' compute on one thread, on the machine of the table
  FidelityErrors error;          // measured, with the floor already added (a bound against `finer`)
};

struct FidelityTable {
  std::string origin;   // "the shipped table" or the file's path
  std::string scene;    // where it was measured (e.g. LAC)
  std::string date;     // when
  int solves = 0;       // how many solves of the recorded run each error spans
  FidelityErrors floor; // how well the most accurate row itself is known (against a finer setting)
  std::vector<FidelityRow> rows;
  const FidelityRow* find(const std::string& name) const;
};

// Throws std::invalid_argument naming what is wrong (the format line, a missing or negative
// number, a setting that is not path=value, a name used twice, no rows).
FidelityTable parse_fidelity_table(const std::string& json_text, const std::string& origin);

// The table compiled into this build.
const FidelityTable& shipped_fidelity_table();

}  // namespace angio::orchestrator
