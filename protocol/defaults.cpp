#include "protocol/defaults.hpp"


namespace angio::protocol {

// Values and sources: ../shared/model.md (§3 growth, §4 active stress, §5 passive matrix).

v1::GrowthCurve default_growth_curve() {
  v1::GrowthCurve g;
  g.set_amplitude(1900.0);
  g.set_width(1.4549);
  g.set_midpoint(4.9474);
  g.set_offset(-19.1278);
  return g;
}

v1::DensityScale default_density_scale() {
  v1::DensityScale d;
  d.set_c0(-0.016);
  d.set_c1(5.1605);
  d.set_c2(0.5112);
  d.set_reference_density(3.0);
  d.set_mode(v1::CONTINUOUS);
  return d;
}

v1::GrowthConfig default_growth_config() {
  v1::GrowthConfig g;
  g.set_initial_density(3.0);
  g.set_fragment_count(0);
  g.set_seeding_density_per_ml(50000.0);
  g.set_fragment_length(42.20);
  *g.mutable_growth_curve() = default_growth_curve();
  g.set_length_scale(0.6);
  *g.mutable_density_scale() = default_density_scale();
  g.set_fibril_weight(10.0);
  g.set_parent_weight(100.0);
  g.set_fibril_sign_follows_parent(true);
  g.set_branch_rate(0.1);
  g.set_initial_branch_probability(0.2697);
  g.set_anastomosis_distance(25.0);
  g.set_vessel_radius(3.5);
  g.set_wall_stopped_tips_keep_stress(true);
  g.set_fibril_update(v1::TOTAL_DEFORMATION);
  // Imaged centre region: 2548 × 2548 × 300 µm of the full gel = 1274 × 1274 × 150 µm at the
  // symmetry corner of the 1/8 model.
  for (double v : {10250.0 - 1274, 2750.0 - 1274, 1500.0 - 150, 10250.0, 2750.0, 1500.0})
    g.add_alignment_region(v);
  g.set_alignment_bin_width_deg(10.0);
  return g;
}

v1::MechanicsConfig default_mechanics_config() {
  v1::MechanicsConfig m;
  m.set_backend("finite_strain");
  m.mutable_matrix()->set_youngs_modulus(3.452e-5);
  m.mutable_matrix()->set_poisson_ratio(0.0);
  m.mutable_vessel()->set_youngs_modulus(3.452e-3);
  m.mutable_vessel()->set_poisson_ratio(0.0);
  m.mutable_fibres()->set_modulus(3.452e-4);
  m.mutable_fibres()->set_exponent(2.5);
  m.mutable_fibres()->set_quadrature_points(320);
  auto* ve = m.mutable_viscoelastic();
  ve->set_enabled(true);
  ve->set_relaxation_time(1.08);       // s
  ve->set_solve_time_step(10800.0);    // s: τ/Δt = 1e-4 as in the published runs
  ve->set_g0(0.0);
  ve->set_g1(1.0);
  auto* a = m.mutable_active_stress();
  a->set_magnitude(3.72e-12);
  a->set_decay(0.004);
  a->set_angular_exponent(2.0);
  a->set_time_ramp(true);
  for (double r : {-0.004, 1.0081, 3.0, 0.5436}) a->add_ramp(r);
  // No cutoff: with the far-field approximation on (exact_sum = false) summing everything is both
  // cheaper and ~4× more accurate than a 2800 µm cutoff (docs/active_stress.md, docs/mechanics.md).
  a->set_cutoff_radius(0.0);
  a->set_exact_sum(false);
  a->set_symmetry_images(true);
  *a->mutable_density_scale() = default_density_scale();
  auto* s = m.mutable_solver();
  s->set_max_newton_iterations(25);
  s->set_residual_tolerance(1e-8);
  s->set_displacement_tolerance(1e-6);
  s->set_energy_tolerance(0.0);
  s->set_line_search(true);
  s->set_max_cutbacks(5);
  s->set_linear_solver(v1::AUTO);
  s->set_active_stress_tolerance(1e-5);
  s->set_threads(0);
  m.set_solves_per_step(1);
  return m;
}

}  // namespace angio::protocol
