#include "orchestrator/output/run_directory.hpp"

#include "orchestrator/output/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "protocol/trace.hpp"

namespace angio::orchestrator {

namespace fs = std::filesystem;

RunDirectory RunDirectory::create(const std::string& final_path) {
  if (final_path.empty()) throw std::runtime_error("empty run directory path");
  const std::string partial = final_path + ".partial";
  std::error_code ec;
  if (fs::exists(final_path, ec))
    throw std::runtime_error(final_path + ": run directory exists already (choose another "
                             "run.output_dir or remove it)");
  if (fs::exists(partial, ec))
    throw std::runtime_error(partial + ": exists (a run that was killed, or one still running)");
  const fs::path parent = fs::path(final_path).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  if (!fs::create_directory(partial, ec))
    throw std::runtime_error(partial + ": cannot create: " + ec.message());
  return RunDirectory(final_path, partial);
}

RunDirectory RunDirectory::reopen(const std::string& final_path) {
  const std::string partial = final_path + ".partial";
  std::error_code ec;
  if (fs::exists(final_path, ec) && fs::exists(partial, ec))
    throw std::runtime_error(final_path + " and " + partial + " both exist: which one to resume is "
                             "not clear (remove the one that is not this run)");
  if (fs::exists(final_path, ec)) {
    fs::rename(final_path, partial, ec);
    if (ec) throw std::runtime_error("cannot rename " + final_path + " to " + partial + ": " + ec.message());
  } else if (!fs::is_directory(partial, ec)) {
    throw std::runtime_error(final_path + ": no such run directory (nor " + partial + ")");
  }
  for (const char* ending : {"summary.json", "FAILED", "INTERRUPTED"}) fs::remove(fs::path(partial) / ending, ec);
  return RunDirectory(final_path, partial);
}

void RunDirectory::write_text(const std::string& name, const std::string& text) const {
  write_file_atomically(file(name), text);
}

void RunDirectory::finish(const std::string& status, const std::string& reason,
                          nlohmann::json summary) {
  if (finished_) return;
  finished_ = true;
  summary["status"] = status;
  summary["reason"] = reason;
  // The reason first: on a disk with little room the small file still tells what happened.
  if (status == "failed") write_text("FAILED", reason + "\n");
  if (status == "interrupted") write_text("INTERRUPTED", reason + "\n");
  write_text("summary.json", summary.dump(2) + "\n");
  std::error_code ec;
  fs::rename(partial_, final_, ec);
  if (ec) throw std::runtime_error("cannot rename " + partial_ + " to " + final_ + ": " + ec.message());
  partial_ = final_;
}

namespace {

// stats.csv's columns, in order: the one home of their names, types, units and meanings. The
// header line and the CSVW sidecar (stats.csv-metadata.json) are both made from it. The run's
// probe columns go after phi.
struct StatsColumn {
  std::string name, datatype, unit, description;
};
const StatsColumn kLeadingColumns[] = {
    {"step", "integer", "1", "growth step n (0: the initial state)"},
    {"time", "double", "d", "end time t_n of the step, days since seeding"},
    {"tips", "integer", "1", "active growing tips"},
    {"stress_sprouts", "integer", "1", "sprouts exerting active stress (active and wall-stopped tips)"},
    {"segments", "integer", "1", "vessel segments"},
    {"length", "double", "µm", "total vessel length"},
    {"branch_points", "integer", "1", "branch points"},
    {"anastomoses", "integer", "1", "anastomoses"},
    {"phi", "double", "1", "mean vessel volume fraction φ over the elements"},
};
const StatsColumn kTrailingColumns[] = {
    {"newton_iterations", "integer", "1", "Newton iterations of the step's solves"},
    {"growth_compute_s", "double", "s", "growth service compute time of the step"},
    {"growth_wait_s", "double", "s", "time the orchestrator waited for growth (compute + transfer)"},
    {"mechanics_compute_s", "double", "s", "mechanics service compute time of the step"},
    {"mechanics_wait_s", "double", "s", "time the orchestrator waited for mechanics (compute + transfer)"},
    {"wall_s", "double", "s", "wall time of the whole step"},
};

std::vector<StatsColumn> stats_columns(const std::vector<geometry::ProbeColumn>& probes) {
  std::vector<StatsColumn> all(std::begin(kLeadingColumns), std::end(kLeadingColumns));
  for (const auto& p : probes) all.push_back({p.name, "double", p.unit, "probe: " + p.description});
  all.insert(all.end(), std::begin(kTrailingColumns), std::end(kTrailingColumns));
  return all;
}

// W3C "CSV on the Web" metadata next to the table: pandas, R and CSVW tools read the units and
// meanings from it, and the CSV itself stays a plain table.
void write_stats_metadata(const std::string& csv_path, const std::vector<StatsColumn>& all) {
  nlohmann::json columns = nlohmann::json::array();
  for (const auto& c : all)
    columns.push_back({{"name", c.name}, {"titles", c.name}, {"datatype", c.datatype}, {"unit", c.unit},
                       {"dc:description", c.description}});
  const nlohmann::json meta{{"@context", "http://www.w3.org/ns/csvw"},
                            {"url", fs::path(csv_path).filename().string()},
                            {"dc:creator", "angiocosim " + protocol::build_id()},
                            {"tableSchema", {{"columns", columns}}}};
  write_file_atomically(csv_path + "-metadata.json", meta.dump(1) + "\n");
}

}  // namespace

std::string StatsTable::header() const {
  std::string s;
  for (const auto& c : stats_columns(probes_)) s += (s.empty() ? "" : ",") + c.name;
  return s;
}

StatsTable::StatsTable(const std::string& path, std::vector<geometry::ProbeColumn> probes)
    : probes_(std::move(probes)), path_(path), out_(path) {
  if (!out_) throw std::runtime_error(path + ": cannot write");
  out_ << header() << "\n";
  out_.flush();
  write_stats_metadata(path, stats_columns(probes_));
}

StatsTable StatsTable::continue_after(const std::string& path, std::vector<geometry::ProbeColumn> probes,
                                      std::uint32_t last_step) {
  StatsTable table(std::move(probes));
  std::string kept;
  {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot read");
    std::string line;
    if (!std::getline(in, line) || line != table.header())
      throw std::runtime_error(path + ": not a stats table of this build and probes (header differs)");
    kept = line + "\n";
    // Rows are in step order; a row cut off by a kill has no newline and is dropped with the rest.
    std::uint32_t next = 0;  // the step the next kept row must have
    while (std::getline(in, line) && !in.eof()) {
      const auto step = std::stoul(line.substr(0, line.find(',')));
      if (step > last_step) break;
      if (step != next)
        throw std::runtime_error(path + ": row for step " + std::to_string(step) + " where step " +
                                 std::to_string(next) + " was expected");
      kept += line + "\n";
      ++next;
    }
    // A checkpoint is written after its step's row, so every row up to it must be here.
    if (next != last_step + 1)
      throw std::runtime_error(path + ": " + std::to_string(next) + " rows (steps 0 .. " + std::to_string(last_step) +
                               " expected): the table is older than the checkpoint");
  }
  table.path_ = path;
  // Replaced whole, so a kill during the cut cannot leave a table shorter than its checkpoint.
  write_file_atomically(path, kept);
  table.out_.open(path, std::ios::binary | std::ios::app);
  if (!table.out_) throw std::runtime_error(path + ": cannot write");
  return table;
}

void StatsTable::add(const StepStats& r) {
  if (r.probes.size() != probes_.size())
    throw std::logic_error("stats.csv: a row with " + std::to_string(r.probes.size()) + " probe values for " +
                           std::to_string(probes_.size()) + " columns");
  char cell[64];
  std::string line;
  auto put = [&](const char* format, auto v) {
    std::snprintf(cell, sizeof cell, format, v);
    line += (line.empty() ? "" : ",") + std::string(cell);
  };
  put("%u", r.step), put("%.10g", r.time), put("%u", r.tips), put("%u", r.stress_sprouts), put("%u", r.segments);
  put("%.10g", r.length), put("%u", r.branch_points), put("%u", r.anastomoses), put("%.10g", r.phi);
  for (double v : r.probes) put("%.10g", v);
  put("%u", r.newton_iterations), put("%.6f", r.growth_compute), put("%.6f", r.growth_wait);
  put("%.6f", r.mechanics_compute), put("%.6f", r.mechanics_wait), put("%.6f", r.wall);
  out_ << line << "\n";
  if (!out_.flush()) throw std::runtime_error(path_ + ": cannot write: " + std::strerror(errno));
}

}  // namespace angio::orchestrator
