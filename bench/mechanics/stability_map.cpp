// stability_map: where the mechanics solve fails, and how the service answers (issue 13, item 3).
//
//   build/bin/stability_map [--csv OUT.csv] [--maps load_step,tau,newton,poisson]
//   tools/stability_map_plot.py OUT.csv --out docs/img      (one PNG per map)
//
// Every cell drives one fixed growth history through the mechanics service's handler (the coarse
// LAC eighth, 7 × 2 × 1 elements, three growth steps of 0.25 d whose sprouts grow from 40 to 120,
// the history of tests/mechanics/time_scheme_test.cpp: at load ×1 it strains the gel ≈ 4.5 %,
// as a LAC run near day 4) with the cell's settings, and classifies what came back:
//   converged          every solve converged without a cut-back;
//   cut-back           converged, some solve only after halving its load;
//   failed             the service answered an Error with a reason (the run would stop there);
//   WRONG              a solve reported converged whose answer is not right: its reply fails the
//                      value checks, or its ε_yy differs by more than 1e-6 (relative) from the
//                      same cell solved to 1e-12 (the answer a converged solve stands for).
// WRONG must never appear. The maps:
//   load_step  load scale (a × 1 … 100) × solves per growth step (1 … 8), per time scheme;
//   tau        τ/Δt from 1e-6 to 10 (τ varied, the physical scheme) × load scale;
//   newton     line search on/off × cut-back on/off × load scale, and the default with the strict
//              active stress (σ_A at every Newton iterate, no split);
//   poisson    ν of the matrix → 0.5 × mesh (7 × 2 × 1 and 14 × 4 × 2): hex8 volumetric
//              locking shows as a coarse mesh that departs from the finer one as ν grows.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/probes.hpp"

#include "fe_helpers.hpp"
#include "handler_helpers.hpp"
#include "mechanics_service/fe/sprout_field_source.hpp"
#include "mechanics_service/service/mechanics_handler.hpp"
#include "protocol/defaults.hpp"
#include "protocol/mesh_codec.hpp"
#include "protocol/reply_checks.hpp"

using namespace angio;
using namespace angio::mechanics;
namespace v1 = protocol::v1;
namespace history = angio::mechanics::testing;  // the fixed growth history and the coarse gel

namespace {

constexpr double kBaseMagnitude = 1e-9;  // load ×1: ≈ 4.5 % strain after the three steps

struct Cell {
  v1::ViscoelasticTimeScheme scheme = v1::PHYSICAL;
  double load = 1;             // × kBaseMagnitude
  int solves_per_step = 1;
  double tau_over_dt = 0;      // 0: the default τ; else τ = this × the solve's Δt (physical)
  bool line_search = true;
  int max_cutbacks = 5;
  double poisson = 0;
  int refine = 1;              // mesh 7r × 2r × r
  bool strict_active_stress = false;  // active_stress_tolerance 0: σ_A at every Newton iterate
  double residual_tolerance = 1e-8, displacement_tolerance = 1e-6;
};

struct Outcome {
  std::string kind;            // converged, cut-back, failed, WRONG
  std::string detail;
  double eyy = NAN;
  int iterations = 0, cutbacks = 0;
  double min_jacobian = NAN;
};

v1::Envelope init_envelope(const Cell& c) {
  v1::MechanicsConfig m = protocol::default_mechanics_config();
  m.mutable_fibres()->set_quadrature_points(80);
  m.mutable_viscoelastic()->set_time_scheme(c.scheme);
  if (c.tau_over_dt > 0) m.mutable_viscoelastic()->set_relaxation_time(c.tau_over_dt * history::kHistoryStepDays / c.solves_per_step * 86400);
  m.mutable_active_stress()->set_magnitude(kBaseMagnitude * c.load);
  m.mutable_matrix()->set_poisson_ratio(c.poisson);
  m.mutable_solver()->set_line_search(c.line_search);
  m.mutable_solver()->set_max_cutbacks(c.max_cutbacks);
  m.mutable_solver()->set_residual_tolerance(c.residual_tolerance);
  m.mutable_solver()->set_displacement_tolerance(c.displacement_tolerance);
  if (c.strict_active_stress) {
    auto* p = m.add_backend_properties();
    p->set_name("active_stress_tolerance");
    p->set_value("0");
  }
  v1::Envelope e = mechanics::testing::coarse_lac_init(m);
  if (c.refine != 1)
    *e.mutable_init()->mutable_mesh() = protocol::to_proto(
        geometry::make_box_mesh({0, 0, 0}, mechanics::testing::kCoarseLacSize, {7u * c.refine, 2u * c.refine, 1u * c.refine}));
  return e;
}

v1::Envelope solve_envelope(int step, double dt_days, std::size_t elements, std::size_t nodes) {
  return mechanics::testing::history_solve(step, dt_days, elements, nodes);
}

Outcome drive(const Cell& c) {
  MechanicsHandler h(sprout_field_factory());
  const v1::Envelope init = init_envelope(c);
  const std::size_t nodes = std::size_t(init.init().mesh().node_coordinates_size() / 3);
  const std::size_t elements = std::size_t(init.init().mesh().hex_connectivity_size() / 8);
  const geometry::HexMesh mesh = protocol::from_proto(init.init().mesh());
  Outcome o;
  std::string where = "Init";
  auto answer = [&](const v1::Envelope& request) -> bool {
    v1::Envelope r;
    try {
      r = h.handle(request);
    } catch (const std::exception& ex) {  // what the service host turns into an Error reply
      o.kind = "failed";
      o.detail = where + ": " + ex.what();
      return false;
    }
    if (r.has_error()) {
      o.kind = r.error().reason().empty() ? "WRONG" : "failed";
      o.detail = where + ": " + v1::ErrorCode_Name(r.error().code()) + ": " + r.error().reason();
      return false;
    }
    if (!r.has_mechanics_reply()) return true;
    const auto& rep = r.mechanics_reply();
    const std::string problem = protocol::mechanics_reply_problem(rep, nodes, elements, c.residual_tolerance);
    if (!problem.empty()) {
      o.kind = "WRONG";
      o.detail = where + ": a converged reply with " + problem;
      return false;
    }
    o.eyy = geometry::box_contraction(mesh, rep.kinematics().displacement())[1];
    o.iterations += int(rep.report().newton_iterations());
    o.cutbacks += int(rep.report().cutbacks());
    o.min_jacobian = std::isnan(o.min_jacobian) ? rep.report().min_jacobian()
                                                : std::min(o.min_jacobian, rep.report().min_jacobian());
    return true;
  };
  if (!answer(init)) return o;
  where = "step 0";
  if (!answer(solve_envelope(0, 0.0, elements, nodes))) return o;
  for (int step = 1; step <= history::kHistorySteps; ++step)
    for (int i = 0; i < c.solves_per_step; ++i) {
      where = "step " + std::to_string(step) + " solve " + std::to_string(i + 1);
      if (!answer(solve_envelope(step, history::kHistoryStepDays / c.solves_per_step, elements, nodes))) return o;
    }
  o.kind = o.cutbacks > 0 ? "cut-back" : "converged";
  return o;
}

// The cell, and for a converged one the same cell to 1e-12: a converged answer must agree.
Outcome classify(const Cell& c) {
  Outcome o = drive(c);
  if (o.kind != "converged" && o.kind != "cut-back") return o;
  Cell tight = c;
  tight.residual_tolerance = 1e-12;
  tight.displacement_tolerance = 1e-10;
  const Outcome ref = drive(tight);
  if (ref.kind != "converged" && ref.kind != "cut-back") {
    o.detail = "the 1e-12 reference did not converge (" + ref.detail + ")";
    return o;
  }
  const double rel = std::abs(o.eyy - ref.eyy) / std::max(std::abs(ref.eyy), 1e-300);
  if (rel > 1e-6) {
    o.kind = "WRONG";
    o.detail = "eyy differs from the 1e-12 solve by " + std::to_string(rel) + " (relative)";
  }
  return o;
}

struct Row {
  std::string map, x_name, y_name, series;
  double x, y;
  Outcome o;
};

std::string csv_text(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stability_map: where the mechanics solve fails and how the service answers"};
  std::string csv_path = "stability_map.csv", maps_arg = "load_step,tau,newton,poisson";
  app.add_option("--csv", csv_path, "output table");
  app.add_option("--maps", maps_arg, "comma-separated maps: load_step, tau, newton, poisson");
  CLI11_PARSE(app, argc, argv);
  auto wanted = [&](const std::string& m) { return ("," + maps_arg + ",").find("," + m + ",") != std::string::npos; };

  std::vector<Row> rows;
  auto run = [&](const std::string& map, const std::string& series, const std::string& xn, double x,
                 const std::string& yn, double y, const Cell& c) {
    rows.push_back({map, xn, yn, series, x, y, classify(c)});
    const Row& r = rows.back();
    std::printf("%-9s %-28s %s=%-8g %s=%-8g %-9s eyy=%-12.6g its=%-4d cutbacks=%-3d %s\n", map.c_str(),
                series.c_str(), xn.c_str(), x, yn.c_str(), y, r.o.kind.c_str(), r.o.eyy, r.o.iterations,
                r.o.cutbacks, r.o.detail.substr(0, 90).c_str());
    std::fflush(stdout);
  };
  const std::vector<double> loads{1, 3, 10, 30, 100};
  if (wanted("load_step"))
    for (auto scheme : {v1::PHYSICAL, v1::PUBLISHED})
      for (int k : {1, 2, 4, 8})
        for (double a : loads) {
          Cell c;
          c.scheme = scheme;
          c.load = a;
          c.solves_per_step = k;
          run("load_step", scheme == v1::PHYSICAL ? "physical" : "published", "load", a, "solves_per_step", k, c);
        }
  if (wanted("tau"))
    for (double r : {1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0})
      for (double a : {1.0, 10.0, 100.0}) {
        Cell c;
        c.tau_over_dt = r;
        c.load = a;
        run("tau", "physical, 1 solve per step", "load", a, "tau_over_dt", r, c);
      }
  if (wanted("newton"))
    for (int variant = 0; variant < 5; ++variant)
      for (double a : loads) {
        Cell c;
        c.line_search = variant < 2 || variant == 4;
        c.max_cutbacks = variant % 2 == 0 ? 5 : 0;
        c.strict_active_stress = variant == 4;
        c.load = a;
        std::string s = std::string(c.line_search ? "line search" : "no line search") +
                        (c.max_cutbacks ? ", cut-back" : ", no cut-back") + (c.strict_active_stress ? ", strict σ_A" : "");
        run("newton", s, "load", a, "variant", variant, c);
      }
  if (wanted("poisson"))
    for (int refine : {1, 2})
      for (double nu : {0.0, 0.3, 0.45, 0.49, 0.499}) {
        Cell c;
        c.poisson = nu;
        c.refine = refine;
        run("poisson", "mesh " + std::to_string(7 * refine) + "x" + std::to_string(2 * refine) + "x" +
                           std::to_string(refine), "nu", nu, "refine", refine, c);
      }

  std::ofstream out(csv_path);
  out << "map,series,x_name,x,y_name,y,outcome,eyy,newton_iterations,cutbacks,min_jacobian,detail\n";
  int wrong = 0;
  for (const Row& r : rows) {
    char nums[160];
    std::snprintf(nums, sizeof nums, "%.17g,%s,%.17g,%s,%.12g,%d,%d,%.6g", r.x, r.y_name.c_str(), r.y,
                  r.o.kind.c_str(), r.o.eyy, r.o.iterations, r.o.cutbacks, r.o.min_jacobian);
    out << r.map << "," << csv_text(r.series) << "," << r.x_name << "," << nums << "," << csv_text(r.o.detail) << "\n";
    wrong += r.o.kind == "WRONG";
  }
  std::printf("%zu cells, %d WRONG (a converged answer that is not right); table: %s\n", rows.size(), wrong,
              csv_path.c_str());
  return wrong == 0 ? 0 : 1;
}
