#pragma once
// Collagen-density scale s_ρ (model.md §3, after Edgar et al. 2014): both services evaluate it,
// growth for segment length and branching, mechanics for the sprout stress magnitude, so it has
// one definition here. Pure functions of plain data.

namespace angio::model {

struct DensityScaleParameters {
  double c0 = -0.016;   // f(ρ) = c0 + c1 exp(-c2 ρ), clipped at >= 0
  double c1 = 5.1605;
  double c2 = 0.5112;
  double reference_density = 3.0;  // mg/ml; s_ρ(ρ_ref) = 1
  bool released_code = false;      // true: s_ρ = 1 only at exactly ρ_ref, f(ρ) elsewhere
  bool operator==(const DensityScaleParameters&) const = default;
};

double density_factor(double rho, const DensityScaleParameters& p);  // f(ρ)
double density_scale(double rho, const DensityScaleParameters& p);   // s_ρ(ρ)
// ds_ρ/dρ (0 where f is clipped; the released-code mode has no derivative at ρ_ref: 0 there).
double density_scale_derivative(double rho, const DensityScaleParameters& p);

}  // namespace angio::model
