#pragma once
// Shared set-ups for the FE tests: parameter sets, boxes with named faces, sprout clouds.
#include <algorithm>
#include <cmath>
#include <random>

#include "geometry/probes.hpp"
#include "mechanics_service/backend/finite_strain_backend.hpp"
#include "direct_sum_source.hpp"

namespace angio::mechanics::testing {

// Purely hyperelastic neo-Hookean (no fibres, no viscoelasticity), tight tolerances.
inline MechanicsParameters elastic_parameters(double e, double nu) {
  MechanicsParameters p;
  p.passive.matrix = {e, nu};
  p.passive.vessel = {100 * e, nu};
  p.passive.fibres.modulus = 0;
  p.viscoelastic.enabled = false;
  p.active.time_ramp = false;
  // Tight, yet above the roundoff floor of small-strain residuals (~1e-12 of the first one).
  p.solver.newton.residual_tolerance = 1e-10;
  p.solver.newton.displacement_tolerance = 1e-9;
  p.solver.threads = 2;
  return p;
}

// The model's gel material (model.md §5) with the published dashpot ratio.
inline MechanicsParameters gel_parameters() {
  MechanicsParameters p;
  p.viscoelastic = {true, 1.08, 0.0, 1.0};
  p.solver.threads = 2;
  return p;
}

inline constexpr double kPublishedDt = 1.08e4;  // s: τ/Δt = 1e-4

inline std::vector<FaceCondition> faces(std::initializer_list<std::pair<const char*, FaceConstraint>> list) {
  std::vector<FaceCondition> f;
  for (const auto& [name, kind] : list) f.push_back({name, kind});
  return f;
}

// The box's exx, eyy, ezz (model.md §1) of a solve, as angio-run's probes read them.
struct BoxContraction {
  double exx, eyy, ezz;
};
inline BoxContraction contraction(const MechanicsSetup& s, const MechanicsResult& r) {
  const auto c = geometry::box_contraction(s.mesh, r.displacement);
  return {c[0], c[1], c[2]};
}

// LAC 1/8 model (model.md §1): symmetry at the max faces, x_min clamped.
inline MechanicsSetup lac_setup(std::array<int, 3> divisions) {
  MechanicsSetup s;
  s.mesh = geometry::make_box_mesh({0, 0, 0}, {10250, 2750, 1500}, divisions);
  s.faces = faces({{"x_max", FaceConstraint::symmetry},
                   {"y_max", FaceConstraint::symmetry},
                   {"z_max", FaceConstraint::symmetry},
                   {"x_min", FaceConstraint::fixed}});
  s.mirror_planes = {{0, 10250}, {1, 2750}, {2, 1500}};
  return s;
}

// n sprouts uniformly in the box, random directions (seeded).
inline std::vector<Sprout> random_sprouts(std::size_t n, const Vec3& lo, const Vec3& hi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g;
  std::vector<Sprout> s(n);
  for (auto& sp : s) {
    for (int d = 0; d < 3; ++d) sp.position(d) = lo(d) + (hi(d) - lo(d)) * u(rng);
    sp.direction = Vec3(g(rng), g(rng), g(rng)).normalized();
  }
  return s;
}

// max |a − b| over max |b|: how far two displacement fields are apart, relative to the reference b.
inline double max_relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(b[i]));
  }
  return worst / scale;
}

}  // namespace angio::mechanics::testing
