#include "mechanics_service/materials/maxwell_viscoelastic.hpp"

#include <cmath>
#include <stdexcept>

namespace angio::mechanics {

MaxwellViscoelastic::MaxwellViscoelastic(const ViscoelasticParameters& p) : p_(p) {
  if (!p.enabled) return;
  if (!(p.relaxation_time > 0) || !std::isfinite(p.relaxation_time))
    throw std::invalid_argument("viscoelastic: relaxation time τ must be > 0");
  if (!(p.g0 >= 0) || !(p.g1 >= 0) || !(p.g0 + p.g1 > 0))
    throw std::invalid_argument("viscoelastic: g0, g1 must be >= 0 and not both 0");
}

double MaxwellViscoelastic::increment_factor(double dt) const {
  if (!(dt >= 0) || !std::isfinite(dt)) throw std::invalid_argument("viscoelastic: solve time step Δt must be >= 0");
  const double x = dt / p_.relaxation_time;
  // Δt = 0 (a solve that covers no time, e.g. the initial no-load one of the physical scheme) is
  // the instantaneous limit γ → 1. expm1 keeps γ accurate for Δt ≪ τ, where 1 − e^(−x) cancels.
  if (x < 1e-300) return 1.0;
  return -std::expm1(-x) / x;
}

MaterialPoint MaxwellViscoelastic::response(const MaterialPoint& e, const Vec6& se_prev,
                                            const ViscoelasticHistory& hist, double dt,
                                            bool with_tangent) const {
  if (!p_.enabled) return e;
  const double gamma = increment_factor(dt);
  const double decay = std::exp(-dt / p_.relaxation_time);
  MaterialPoint out;
  const Vec6 h = decay * hist.h + gamma * (e.stress - se_prev);  // Eq. (19)
  out.stress = p_.g0 * e.stress + p_.g1 * h;                    // Eq. (20)
  // S_e,n − S_e,n−1 cancels: with τ ≪ Δt (γ ≈ τ/Δt) or Δt = 0 the stress is a small difference of
  // large elastic stresses, whose rounding (of both, S_e,n−1 being of the same size) sets the scale.
  out.scale = p_.g0 * e.scale + p_.g1 * (decay * hist.h.cwiseAbs() + 2 * gamma * e.scale);
  if (with_tangent) out.tangent = (p_.g0 + p_.g1 * gamma) * e.tangent;
  return out;
}

ViscoelasticHistory MaxwellViscoelastic::advance(const Vec6& se, const Vec6& se_prev,
                                                 const ViscoelasticHistory& hist, double dt) const {
  if (!p_.enabled) return hist;
  ViscoelasticHistory next;
  next.h = std::exp(-dt / p_.relaxation_time) * hist.h + increment_factor(dt) * (se - se_prev);
  return next;
}

}  // namespace angio::mechanics
