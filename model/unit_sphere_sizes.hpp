#pragma once
// Which sizes of unit-sphere quadrature rule exist (the fibre integral of Eq. 17): the
// orchestrator validates a config with this before any service starts, and the mechanics
// library builds the rule from the same arithmetic.
#include <cstddef>

namespace angio::model {

inline constexpr const char* kUnitSphereRuleSizes =
    "supported sizes are 20k² (icosahedral: 20, 80, 180, 320, 500, ...), 40k² (icosahedral with its x <-> y "
    "mirror image: 40, 160, 360, 640, ...) or 2m² (Gauss product: 32, 50, 72, 98, 128, 200, 288, ...)";

// k with 20k² = n (icosahedral rule), or 0.
inline int icosahedral_refinement(std::size_t n) {
  for (int k = 1; std::size_t(20 * k * k) <= n; ++k)
    if (std::size_t(20 * k * k) == n) return k;
  return 0;
}
// k with 40k² = n (icosahedral rule joined with its x <-> y mirror image), or 0.
inline int mirrored_icosahedral_refinement(std::size_t n) { return n % 2 ? 0 : icosahedral_refinement(n / 2); }
// m with 2m² = n (Gauss product rule), or 0.
inline int gauss_product_order(std::size_t n) {
  for (int m = 1; std::size_t(2 * m * m) <= n; ++m)
    if (std::size_t(2 * m * m) == n) return m;
  return 0;
}
inline bool unit_sphere_rule_size_supported(std::size_t n) {
  return icosahedral_refinement(n) > 0 || mirrored_icosahedral_refinement(n) > 0 || gauss_product_order(n) > 0;
}

}  // namespace angio::model
