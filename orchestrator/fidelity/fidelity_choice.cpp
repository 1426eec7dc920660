#include "orchestrator/fidelity/fidelity_choice.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>

namespace angio::orchestrator {

namespace {

std::optional<double> as_number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  return v;
}

std::optional<bool> as_bool(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  if (s == "true") return true;
  if (s == "false") return false;
  return std::nullopt;
}

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string seconds(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f s", v);
  return b;
}

bool meets(const FidelityErrors& e, const FidelityTarget& t) {
  return (!t.contraction_error || e.contraction <= *t.contraction_error) &&
         (!t.displacement_error || e.displacement <= *t.displacement_error);
}

std::string target_text(const FidelityTarget& t) {
  std::string s;
  if (t.contraction_error) s += "contraction_error ≤ " + sci(*t.contraction_error);
  if (t.displacement_error) s += std::string(s.empty() ? "" : " and ") + "displacement_error ≤ " + sci(*t.displacement_error);
  return s;
}

std::string errors_text(const FidelityErrors& e) {
  return "max |Δε| " + sci(e.contraction) + ", max |Δu| / max |u| " + sci(e.displacement);
}

// Why `row` may not run in this scene: the first pinned key it would change, or nothing.
std::optional<std::string> contradiction(const FidelityRow& row, const std::map<std::string, PinnedValue>& pinned) {
  for (const auto& [path, value] : row.settings) {
    const auto p = pinned.find(path);
    if (p != pinned.end() && !same_setting_value(p->second.value, value))
      return "'" + row.name + "' would set mechanics." + path + "=" + value + ", which the scene sets to " +
             p->second.value + " (" + p->second.where + ")";
  }
  return std::nullopt;
}

std::string table_text(const std::string& origin, const std::string& scene, const std::string& date, int solves) {
  return origin + " (measured on " + scene + (date.empty() ? "" : ", " + date) + ", path by path over " +
         std::to_string(solves) + " solves)";
}

// Why no row qualifies: none is accurate enough, or every one that is changes what the scene fixes.
[[noreturn]] void refuse(const FidelityTable& table, const FidelityTarget& target, const std::vector<std::string>& blocked) {
  const std::string from = table_text(table.origin, table.scene, table.date, table.solves);
  if (!blocked.empty()) {
    std::string why;
    for (const auto& b : blocked) why += "; " + b;
    throw FidelityRefused("no setting of " + from + " meets " + target_text(target) +
                          " without changing what the scene fixes" + why +
                          ". Remove those keys from the scene or loosen the target");
  }
  // The most accurate in the measure the target names first.
  const auto error_of = [&](const FidelityRow& r) { return target.contraction_error ? r.error.contraction : r.error.displacement; };
  const auto best = std::min_element(table.rows.begin(), table.rows.end(),
                                     [&](const auto& a, const auto& b) { return error_of(a) < error_of(b); });
  throw FidelityRefused("no setting of " + from + " meets " + target_text(target) + ": the most accurate, '" +
                        best->name + "', is known only to " + errors_text(best->error) +
                        " (its difference from a finer setting). Loosen the target, or measure a table with "
                        "finer settings for this scene (tools/speed_accuracy.py --fidelity-table)");
}

}  // namespace

bool same_setting_value(const std::string& written, const std::string& table_value) {
  if (const auto a = as_number(written), b = as_number(table_value); a && b) return *a == *b;
  if (const auto a = as_bool(written), b = as_bool(table_value); a && b) return *a == *b;
  return written == table_value;
}

FidelityChoice choose_fidelity(const FidelityTable& table, const FidelityTarget& target,
                               const std::map<std::string, PinnedValue>& pinned) {
  if (!target.contraction_error && !target.displacement_error)
    throw FidelityRefused("a fidelity target needs contraction_error or displacement_error");
  std::vector<const FidelityRow*> by_cost;
  for (const auto& r : table.rows) by_cost.push_back(&r);
  std::stable_sort(by_cost.begin(), by_cost.end(),
                   [](const auto* a, const auto* b) { return a->seconds_per_solve < b->seconds_per_solve; });
  std::vector<std::string> blocked;
  for (const FidelityRow* r : by_cost) {
    if (!meets(r->error, target)) continue;
    if (const auto why = contradiction(*r, pinned)) {
      blocked.push_back(*why);
      continue;
    }
    FidelityChoice c{target, *r, table.origin, table.scene, table.date, table.solves, std::nullopt, blocked};
    if (const FidelityRow* d = table.find("default")) c.default_row = *d;
    return c;
  }
  refuse(table, target, blocked);
}

std::string FidelityChoice::explanation() const {
  std::string s = "fidelity " + target_text(target) + ": chose '" + chosen.name + "', " +
                  seconds(chosen.seconds_per_solve) + " per solve";
  if (default_row && default_row->name != chosen.name)
    s += " against " + seconds(default_row->seconds_per_solve) + " for 'default'";
  s += ", predicted " + errors_text(chosen.error) + ", from " +
       table_text(table_origin, table_scene, table_date, table_solves) +
       "; the errors are " + kFidelityErrorMeaning + ". It sets";
  for (const auto& [path, value] : chosen.settings) s += " mechanics." + path + "=" + value;
  s += ".";
  for (const auto& p : passed_over) s += " Passed over (cheaper and accurate enough): " + p + ".";
  return s;
}

}  // namespace angio::orchestrator
