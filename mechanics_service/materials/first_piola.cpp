#include "mechanics_service/materials/first_piola.hpp"

namespace angio::mechanics {

namespace {
inline int voigt_index(int i, int j) {
  static constexpr int map[3][3] = {{0, 3, 5}, {3, 1, 4}, {5, 4, 2}};
  return map[i][j];
}
}  // namespace

void add_passive_first_piola(const Mat3& f, const MaterialPoint& m, bool with_tangent, FirstPiolaPoint& out) {
  const Mat3 s = from_voigt(m.stress);
  out.stress += f * s;
  if (!with_tangent) return;
  // F C Fᵀ-type push of the material tangent: first contract C with F on the second pair, then
  // on the first pair (two 3-index sweeps instead of one 6-index one).
  double cf[3][3][3][3];  // cf[I][J][k][L] = Σ_K C_IJKL F_kK
  for (int I = 0; I < 3; ++I)
    for (int J = 0; J < 3; ++J) {
      const int p = voigt_index(I, J);
      for (int k = 0; k < 3; ++k)
        for (int L = 0; L < 3; ++L) {
          double sum = 0;
          for (int K = 0; K < 3; ++K) sum += m.tangent(p, voigt_index(K, L)) * f(k, K);
          cf[I][J][k][L] = sum;
        }
    }
  for (int i = 0; i < 3; ++i)
    for (int J = 0; J < 3; ++J)
      for (int k = 0; k < 3; ++k)
        for (int L = 0; L < 3; ++L) {
          double sum = i == k ? s(J, L) : 0.0;
          for (int I = 0; I < 3; ++I) sum += f(i, I) * cf[I][J][k][L];
          out.tangent(3 * i + J, 3 * k + L) += sum;
        }
}

void add_active_first_piola(const Mat3& f, const Mat3& sigma, const std::array<Mat3, 3>& gradient,
                            bool with_tangent, FirstPiolaPoint& out) {
  const double j = f.determinant();
  const Mat3 finv = f.inverse();
  const Mat3 p = j * sigma * finv.transpose();
  out.stress += p;
  if (!with_tangent) return;
  for (int i = 0; i < 3; ++i)
    for (int J = 0; J < 3; ++J)
      for (int k = 0; k < 3; ++k)
        for (int L = 0; L < 3; ++L)
          out.tangent(3 * i + J, 3 * k + L) += p(i, J) * finv(L, k) - p(i, L) * finv(J, k);
  for (int k = 0; k < 3; ++k) {
    const Mat3 dp = j * gradient[k] * finv.transpose();
    for (int i = 0; i < 3; ++i)
      for (int J = 0; J < 3; ++J) out.position_tangent(3 * i + J, k) += dp(i, J);
  }
}

}  // namespace angio::mechanics
