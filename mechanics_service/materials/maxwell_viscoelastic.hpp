#pragma once
// Maxwell-type viscoelastic wrapper on the passive stress (Eqs. 19-20), one history per
// integration point:
//   H_n = e^(−Δt/τ) H_{n−1} + γ (S_e,n − S_e,n−1),   γ = (1 − e^(−Δt/τ)) / (Δt/τ)
//   S_n = g0 S_e,n + g1 H_n,   ∂S_n/∂E = (g0 + g1 γ) C_e.
// Call order per solve: the caller holds the committed ViscoelasticHistory of the last converged
// solve, calls response() as often as Newton needs (it does not change the history), and after
// convergence replaces the history by advance(). S_e,n−1 is passed in (not stored here) so that the
// caller decides what it is; the FE backend re-evaluates it from the committed deformation with the
// current φ (docs/mechanics.md, "Viscoelastic reference").
#include "mechanics_service/materials/voigt.hpp"

namespace angio::mechanics {

struct ViscoelasticParameters {
  bool enabled = true;
  double relaxation_time = 1.08;   // τ, s
  double g0 = 0.0;
  double g1 = 1.0;
  // How each solve's Δt is chosen (the service uses these; the material takes Δt per call):
  double solve_time_step = 0;  // s, the published scheme's fixed Δt per solve
  bool physical_time = false;  // true: Δt = the growth time the solve covers
  bool operator==(const ViscoelasticParameters&) const = default;
};

struct ViscoelasticHistory {
  Vec6 h = Vec6::Zero();  // H_{n−1}
};

class MaxwellViscoelastic {
 public:
  // Throws std::invalid_argument for τ ≤ 0 or negative g0, g1 (when enabled).
  explicit MaxwellViscoelastic(const ViscoelasticParameters& p);
  // Δt > 0 (seconds) of the solve being made.
  MaterialPoint response(const MaterialPoint& elastic, const Vec6& elastic_stress_previous,
                         const ViscoelasticHistory& history, double dt, bool with_tangent) const;
  ViscoelasticHistory advance(const Vec6& elastic_stress, const Vec6& elastic_stress_previous,
                              const ViscoelasticHistory& history, double dt) const;
  // γ for this Δt: the fraction of an elastic increment the wrapper passes on.
  double increment_factor(double dt) const;
  bool enabled() const { return p_.enabled; }

 private:
  ViscoelasticParameters p_;
};

}  // namespace angio::mechanics
