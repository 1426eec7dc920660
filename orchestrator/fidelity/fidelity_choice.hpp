#pragma once
// Choosing the cheapest setting of a fidelity table whose measured error meets a scene's target.
// Pure: the caller says which mechanics keys the scene fixes itself (written in the file or by
// --set), and a row that would change one of them is passed over, so the scene's own choices
// always stand and the chosen row's error still describes what runs.
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "orchestrator/fidelity/fidelity_table.hpp"

namespace angio::orchestrator {

// What a table's errors are, for the printout and summary.json alike.
inline constexpr const char* kFidelityErrorMeaning =
    "maxima over every solve of the table's recorded run, path by path against its most accurate setting "
    "(floor included): the mechanics' numerics, not the mesh's discretisation";

struct FidelityTarget {
  std::optional<double> contraction_error, displacement_error;  // at least one is set
};

struct FidelityChoice {
  FidelityTarget target;
  FidelityRow chosen;
  std::string table_origin, table_scene, table_date;
  int table_solves = 0;
  std::optional<FidelityRow> default_row;   // the table's "default" row, for the comparison
  std::vector<std::string> passed_over;     // rows that would change what the scene fixes, and why
  std::string explanation() const;          // what was chosen and why, one paragraph
};

// A value the scene writes for a mechanics-relative path, as YAML text, and where it is written.
struct PinnedValue {
  std::string value, where;
};

class FidelityRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Whether a written YAML scalar and a table value are the same setting (numbers compared as
// numbers, so 1e-06 is 1e-6; booleans as booleans; anything else as text).
bool same_setting_value(const std::string& written, const std::string& table_value);

// The cheapest row (by seconds per solve) whose errors are all within the target and which
// changes nothing in `pinned`. Throws FidelityRefused saying why no row qualifies.
FidelityChoice choose_fidelity(const FidelityTable& table, const FidelityTarget& target,
                               const std::map<std::string, PinnedValue>& pinned);

}  // namespace angio::orchestrator
