#include "mechanics_service/fe/element_tangent_kernel.hpp"

// CMake compiles this file with -ffp-contract=off: a fused multiply-add in the AVX2/AVX-512
// clones but not in the SSE2 one would make the clones' tangents differ in the last bit.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define ANGIO_FE_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ANGIO_FE_CLONES
#endif

namespace angio::mechanics {

ANGIO_FE_CLONES void add_point_tangent(const geometry::Hex8Gradient& g, const geometry::Hex8Shape& n,
                                       const Mat9& a_tangent, const Mat93& d_tangent, double w,
                                       ElementTangentSum& k) {
  double gb[3][8], nb[8];  // G_bL and N_b by column, for unit-stride loops over b
  for (int b = 0; b < 8; ++b) {
    for (int l = 0; l < 3; ++l) gb[l][b] = g(b, l);
    nb[b] = n(b);
  }
  for (int a = 0; a < 8; ++a) {
    double t[3][9], d[3][3];  // t(i, 3k+L) = Σ_J G_aJ A(3i+J, 3k+L); d(i, k) = Σ_J G_aJ D(3i+J, k)
    for (int i = 0; i < 3; ++i) {
      for (int c = 0; c < 9; ++c)
        t[i][c] = g(a, 0) * a_tangent(3 * i, c) + g(a, 1) * a_tangent(3 * i + 1, c) + g(a, 2) * a_tangent(3 * i + 2, c);
      for (int c = 0; c < 3; ++c)
        d[i][c] = g(a, 0) * d_tangent(3 * i, c) + g(a, 1) * d_tangent(3 * i + 1, c) + g(a, 2) * d_tangent(3 * i + 2, c);
    }
    for (int i = 0; i < 3; ++i)
      for (int kk = 0; kk < 3; ++kk) {
        double* row = &k[tangent_sum_index(a, i, kk, 0)];
        const double t0 = t[i][3 * kk], t1 = t[i][3 * kk + 1], t2 = t[i][3 * kk + 2], dk = d[i][kk];
        for (int b = 0; b < 8; ++b) row[b] += w * (t0 * gb[0][b] + t1 * gb[1][b] + t2 * gb[2][b] + dk * nb[b]);
      }
  }
}

}  // namespace angio::mechanics
