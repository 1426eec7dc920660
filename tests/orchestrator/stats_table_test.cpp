// A resumed run's stats.csv: the rows of steps 0 .. the checkpoint's are kept and the rest
// dropped; a table that lacks a row up to the checkpoint is refused with the reason, not
// continued into one with a missing step (a kill between a step's checkpoint and its row once
// left such a table, and its resumed run looked complete).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "e2e_support.hpp"
#include "orchestrator/output/run_directory.hpp"

namespace fs = std::filesystem;
using angio::orchestrator::StatsTable;
using angio::orchestrator::StepStats;

namespace {

// A table of steps 0 .. last, written as a run writes it.
fs::path table_with_steps(const fs::path& dir, std::uint32_t last) {
  const fs::path file = dir / "stats.csv";
  StatsTable t(file.string(), {});
  for (std::uint32_t s = 0; s <= last; ++s) {
    StepStats row;
    row.step = s;
    row.time = 0.125 * s;
    t.add(row);
  }
  return file;
}

std::size_t lines(const std::string& text) { return std::size_t(std::count(text.begin(), text.end(), '\n')); }

TEST(StatsTable, AResumedTableKeepsTheRowsUpToTheCheckpoint) {
  const fs::path file = table_with_steps(angio::test::make_temp_dir("angio-stats"), 6);
  { StatsTable t = StatsTable::continue_after(file.string(), {}, 4); }
  EXPECT_EQ(lines(angio::test::slurp(file.string())), 1u + 5u);  // the header and steps 0 .. 4
}

TEST(StatsTable, ATableMissingARowUpToTheCheckpointIsRefused) {
  const fs::path file = table_with_steps(angio::test::make_temp_dir("angio-stats"), 7);
  try {
    StatsTable::continue_after(file.string(), {}, 8);
    FAIL() << "a table without step 8's row was continued after checkpoint 8";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("steps 0 .. 8 expected"), std::string::npos) << e.what();
  }
}

}  // namespace
