// The fidelity table and the choice made from it (orchestrator/fidelity/): the cheapest row that
// meets every stated error, what a scene fixes left standing, and a clear refusal otherwise.
#include <gtest/gtest.h>

#include <string>

#include "orchestrator/fidelity/fidelity_choice.hpp"
#include "orchestrator/fidelity/fidelity_table.hpp"

using namespace angio::orchestrator;

namespace {

// Three settings: accurate and dear, the default, and cheap but rough (costs in s per solve).
const char* kTable = R"({
  "format": "angiocosim fidelity table 1",
  "measured_on": {"scene": "TEST", "date": "2026-12-22", "solves": 48},
  "floor": {"contraction_error": 1e-6, "displacement_error": 1e-5},
  "rows": [
    {"name": "reference", "settings": ["backend_properties.active_stress_exact_sum=true", "fibres.quadrature_points=2560"],
     "seconds_per_solve": 1.25, "contraction_error": 1e-6, "displacement_error": 1e-5},
    {"name": "default", "settings": ["backend_properties.active_stress_exact_sum=false", "fibres.quadrature_points=640",
     "solver.residual_tolerance=1e-8"], "seconds_per_solve": 0.5, "contraction_error": 3e-5, "displacement_error": 1.5e-3},
    {"name": "cheap", "settings": ["backend=small_strain", "fibres.quadrature_points=80"],
     "seconds_per_solve": 0.4, "contraction_error": 6e-4, "displacement_error": 3.6e-2}
  ]})";

FidelityTable table() { return parse_fidelity_table(kTable, "test table"); }

FidelityTarget contraction(double e) {
  FidelityTarget t;
  t.contraction_error = e;
  return t;
}

std::string refusal(const FidelityTable& t, const FidelityTarget& target, const std::map<std::string, PinnedValue>& pinned = {}) {
  try {
    choose_fidelity(t, target, pinned);
  } catch (const FidelityRefused& e) {
    return e.what();
  }
  ADD_FAILURE() << "the target was met";
  return {};
}

std::string parse_problem(std::string text) {
  try {
    parse_fidelity_table(text, "t.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << text;
  return {};
}

}  // namespace

TEST(FidelityChoice, TheCheapestRowWithinEveryStatedErrorIsChosen) {
  EXPECT_EQ(choose_fidelity(table(), contraction(1e-3), {}).chosen.name, "cheap");
  EXPECT_EQ(choose_fidelity(table(), contraction(6e-4), {}).chosen.name, "cheap");  // the bound is inclusive
  EXPECT_EQ(choose_fidelity(table(), contraction(1e-4), {}).chosen.name, "default");
  EXPECT_EQ(choose_fidelity(table(), contraction(1e-6), {}).chosen.name, "reference");
  FidelityTarget both = contraction(1e-3);
  both.displacement_error = 1e-2;  // cheap's 3.6e-2 is out: both bounds hold at once
  const FidelityChoice c = choose_fidelity(table(), both, {});
  EXPECT_EQ(c.chosen.name, "default");
  ASSERT_TRUE(c.default_row);
  EXPECT_EQ(c.table_scene, "TEST");
  EXPECT_NE(c.explanation().find("chose 'default'"), std::string::npos) << c.explanation();
  EXPECT_NE(c.explanation().find("mechanics.fibres.quadrature_points=640"), std::string::npos) << c.explanation();
}

TEST(FidelityChoice, WhatTheSceneFixesStandsAndTheRowThatWouldChangeItIsPassedOver) {
  // The scene writes finite_strain: the small-strain row may not run; equal values do not block.
  const std::map<std::string, PinnedValue> pinned{{"backend", {"finite_strain", "run.yaml:14:12: mechanics.backend"}},
                                                  {"solver.residual_tolerance", {"1e-08", "run.yaml:15:3"}}};
  const FidelityChoice c = choose_fidelity(table(), contraction(1e-3), pinned);
  EXPECT_EQ(c.chosen.name, "default");
  ASSERT_EQ(c.passed_over.size(), 1u);
  EXPECT_NE(c.passed_over[0].find("'cheap' would set mechanics.backend=small_strain"), std::string::npos) << c.passed_over[0];
  EXPECT_NE(c.passed_over[0].find("run.yaml:14:12"), std::string::npos) << c.passed_over[0];
  // Everything accurate enough changes a fixed key: refused, naming the key.
  const std::string why = refusal(table(), contraction(1e-4), {{"fibres.quadrature_points", {"320", "run.yaml:9:5"}}});
  EXPECT_NE(why.find("without changing what the scene fixes"), std::string::npos) << why;
  EXPECT_NE(why.find("fibres.quadrature_points"), std::string::npos) << why;
}

TEST(FidelityChoice, ATargetNoSettingMeetsIsRefusedWithTheBestThatIsKnown) {
  const std::string why = refusal(table(), contraction(1e-9));
  EXPECT_NE(why.find("no setting of test table"), std::string::npos) << why;
  EXPECT_NE(why.find("contraction_error ≤ 1e-09"), std::string::npos) << why;
  EXPECT_NE(why.find("the most accurate, 'reference', is known only to max |Δε| 1e-06"), std::string::npos) << why;
  EXPECT_NE(refusal(table(), FidelityTarget{}).find("needs contraction_error or displacement_error"), std::string::npos);
}

TEST(FidelityChoice, SettingValuesCompareAsTheirType) {
  EXPECT_TRUE(same_setting_value("1e-06", "1e-6"));
  EXPECT_TRUE(same_setting_value("640", "640.0"));
  EXPECT_FALSE(same_setting_value("640", "320"));
  EXPECT_TRUE(same_setting_value("True", "true"));
  EXPECT_FALSE(same_setting_value("false", "true"));
  EXPECT_TRUE(same_setting_value("finite_strain", "finite_strain"));
  EXPECT_FALSE(same_setting_value("finite_strain", "small_strain"));
}

TEST(FidelityTable, AMalformedTableIsRefusedSayingWhere) {
  EXPECT_NE(parse_problem("{").find("t.json: not JSON"), std::string::npos);
  EXPECT_NE(parse_problem(R"({"format": "other"})").find("not a fidelity table"), std::string::npos);
  std::string t = kTable;
  const auto swap = [&](const std::string& from, const std::string& to) {
    std::string s = t;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  EXPECT_NE(parse_problem(swap("\"seconds_per_solve\": 0.5", "\"seconds_per_solve\": -0.5")).find("rows[1].seconds_per_solve: must be finite and not negative"), std::string::npos);
  EXPECT_NE(parse_problem(swap("\"name\": \"cheap\"", "\"name\": \"default\"")).find("the name 'default' is used twice"), std::string::npos);
  EXPECT_NE(parse_problem(swap("\"fibres.quadrature_points=80\"", "\"fibres.quadrature_points\"")).find("is not path=value"), std::string::npos);
  EXPECT_NE(parse_problem(swap("\"scene\": \"TEST\"", "\"scene\": \"\"")).find("measured_on.scene: missing"), std::string::npos);
  EXPECT_NE(parse_problem(swap("\"contraction_error\": 6e-4", "\"contraction_error\": \"small\"")).find("rows[2].contraction_error: missing or not a number"), std::string::npos);
}

TEST(FidelityTable, TheShippedTableReadsAndHoldsTheReferenceAndTheDefault) {
  const FidelityTable& t = shipped_fidelity_table();
  ASSERT_NE(t.find("reference"), nullptr);
  ASSERT_NE(t.find("default"), nullptr);
  // The reference is the most accurate row: nothing else is known better than it.
  for (const auto& r : t.rows) {
    EXPECT_GE(r.error.contraction, t.find("reference")->error.contraction) << r.name;
    EXPECT_GE(r.error.contraction, t.floor.contraction) << r.name;  // every error includes the floor
    EXPECT_GT(r.seconds_per_solve, 0) << r.name;
  }
}
