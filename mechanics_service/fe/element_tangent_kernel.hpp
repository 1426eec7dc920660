#pragma once
// The element stiffness's inner product at one Gauss point, the most arithmetic of an assembly
// (about 3,000 multiply-adds per point): a pure function of plain arrays, compiled in its own
// file without contraction into fused multiply-adds and with AVX-512 / AVX2 clones chosen at
// load time. Each entry is summed in the same order on every vector unit and as before the
// clones, so the tangent, and every result, is the same to the bit on any x86-64 machine.
#include <array>

#include "geometry/hex8.hpp"
#include "mechanics_service/materials/first_piola.hpp"

namespace angio::mechanics {

// K_(ai)(bk) of one element, laid out [a][i][k][b] so that the innermost loop runs over the 8
// nodes b with unit stride (the vectorised direction).
using ElementTangentSum = std::array<double, 8 * 3 * 3 * 8>;
inline std::size_t tangent_sum_index(int a, int i, int k, int b) { return ((a * 3 + i) * 3 + k) * 8 + b; }

// Adds one point's K_(ai)(bk) += w (Σ_JL G_aJ A_(iJ)(kL) G_bL + Σ_J G_aJ D_(iJ)k N_b), with A = ∂P/∂F
// and D = ∂P/∂x (the active stress's dependence on position).
void add_point_tangent(const geometry::Hex8Gradient& g, const geometry::Hex8Shape& n, const Mat9& a_tangent,
                       const Mat93& d_tangent, double w, ElementTangentSum& k);

}  // namespace angio::mechanics
