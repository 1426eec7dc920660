#include "mechanics_service/fe/element_tangent_kernel.hpp"

// CMake compiles this file with -ffp-contract=off: a fused multiply-add in the AVX2/AVX-512
// clones but not in the SSE2 one would make the clones' tangents differ in the last bit.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define ANGIO_FE_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ANGIO_FE_CLONES
#endif

// The Lanes helpers below are always inlined, so the vector ABI that GCC warns about never
// applies to a call.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace angio::mechanics {

namespace {
// Eight doubles, one per node: GCC's vector extension lowers it to one AVX-512 register, two
// AVX2 ones or four SSE2 ones, each lane doing the scalar code's operations in the scalar code's
// order (no contraction here), so every clone gives the same bits as the scalar loops did.
typedef double Lanes __attribute__((vector_size(64), aligned(8)));
[[gnu::always_inline]] inline Lanes load(const double* p) {
  Lanes v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store(double* p, Lanes v) { __builtin_memcpy(p, &v, sizeof v); }
}  // namespace

ANGIO_FE_CLONES void add_point_tangent(const geometry::Hex8Gradient& g, const geometry::Hex8Shape& n,
                                       const Mat9& a_tangent, const Mat93& d_tangent, double w,
                                       ElementTangentSum& k) {
  // G and N by column: g.col(J) holds G_aJ of the 8 nodes a in order (column-major 8×3).
  const Lanes g0 = load(g.data()), g1 = load(g.data() + 8), g2 = load(g.data() + 16), nb = load(n.data());
  // t(i, 3k+L)[a] = Σ_J G_aJ A(3i+J, 3k+L) and d(i, k)[a] = Σ_J G_aJ D(3i+J, k), for all a at once.
  double t[3][9][8], d[3][3][8];
  for (int i = 0; i < 3; ++i) {
    for (int c = 0; c < 9; ++c)
      store(t[i][c], g0 * a_tangent(3 * i, c) + g1 * a_tangent(3 * i + 1, c) + g2 * a_tangent(3 * i + 2, c));
    for (int c = 0; c < 3; ++c)
      store(d[i][c], g0 * d_tangent(3 * i, c) + g1 * d_tangent(3 * i + 1, c) + g2 * d_tangent(3 * i + 2, c));
  }
  // K_(ai)(bk) += w (Σ_L t(i, 3k+L) G_bL + d(i, k) N_b), vectorised over b.
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i)
      for (int kk = 0; kk < 3; ++kk) {
        double* row = &k[tangent_sum_index(a, i, kk, 0)];
        const double t0 = t[i][3 * kk][a], t1 = t[i][3 * kk + 1][a], t2 = t[i][3 * kk + 2][a], dk = d[i][kk][a];
        store(row, load(row) + w * (t0 * g0 + t1 * g1 + t2 * g2 + dk * nb));
      }
}

}  // namespace angio::mechanics
