#include "orchestrator/fidelity/fidelity_table.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

namespace angio::orchestrator {

extern const char* const kShippedFidelityTableJson;

namespace {

constexpr const char* kFormat = "angiocosim fidelity table 1";

[[noreturn]] void refuse(const std::string& origin, const std::string& why) {
  throw std::invalid_argument(origin + ": " + why);
}

// A measured figure: present, a number, finite and not negative.
double figure(const nlohmann::json& j, const char* key, const std::string& origin, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number()) refuse(origin, where + "." + key + ": missing or not a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v) || v < 0) refuse(origin, where + "." + key + ": must be finite and not negative");
  return v;
}

FidelityErrors errors(const nlohmann::json& j, const std::string& origin, const std::string& where) {
  return {figure(j, "contraction_error", origin, where), figure(j, "displacement_error", origin, where)};
}

FidelityRow row(const nlohmann::json& j, const std::string& origin, std::size_t index) {
  const std::string where = "rows[" + std::to_string(index) + "]";
  FidelityRow r;
  if (!j.contains("name") || !j["name"].is_string() || j["name"].get<std::string>().empty())
    refuse(origin, where + ".name: missing");
  r.name = j["name"];
  if (!j.contains("settings") || !j["settings"].is_array()) refuse(origin, where + ".settings: missing");
  for (const auto& s : j["settings"]) {
    const std::string text = s.is_string() ? s.get<std::string>() : "";
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
      refuse(origin, where + ".settings: '" + text + "' is not path=value");
    r.settings.emplace_back(text.substr(0, eq), text.substr(eq + 1));
  }
  r.seconds_per_solve = figure(j, "seconds_per_solve", origin, where);
  r.error = errors(j, origin, where);
  return r;
}

}  // namespace

const FidelityRow* FidelityTable::find(const std::string& name) const {
  for (const auto& r : rows)
    if (r.name == name) return &r;
  return nullptr;
}

FidelityTable parse_fidelity_table(const std::string& json_text, const std::string& origin) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::parse_error& e) {
    refuse(origin, std::string("not JSON (") + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != kFormat)
    refuse(origin, std::string("not a fidelity table (its \"format\" must be \"") + kFormat + "\")");
  FidelityTable t;
  t.origin = origin;
  const auto& on = j.value("measured_on", nlohmann::json::object());
  t.scene = on.value("scene", "");
  t.date = on.value("date", "");
  t.solves = on.value("solves", 0);
  if (t.scene.empty()) refuse(origin, "measured_on.scene: missing");
  t.floor = errors(j.value("floor", nlohmann::json::object()), origin, "floor");
  std::set<std::string> names;
  for (std::size_t i = 0; i < j.value("rows", nlohmann::json::array()).size(); ++i) {
    t.rows.push_back(row(j["rows"][i], origin, i));
    if (!names.insert(t.rows.back().name).second) refuse(origin, "rows: the name '" + t.rows.back().name + "' is used twice");
  }
  if (t.rows.empty()) refuse(origin, "rows: none");
  return t;
}

const FidelityTable& shipped_fidelity_table() {
  static const FidelityTable table = parse_fidelity_table(kShippedFidelityTableJson, "the shipped fidelity table");
  return table;
}

}  // namespace angio::orchestrator
