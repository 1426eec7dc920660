// The sprouts' active stress field: sources (sprouts and images) in a uniform grid, an exact
// near-field sum over contiguous runs of cells, an optional smooth cutoff and an optional far-field
// cell aggregate. Design notes and measured accuracy/speed: docs/active_stress.md.
#include "mechanics_service/active_stress/sprout_stress_field.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace angio::mechanics {
namespace {

// Symmetric index pairs of a 3×3 tensor: the near-field sums keep 6 components, not 9.
constexpr int kSym[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

// The far field's angular weight: at most degree 8 (165 direction moments per cell), so for
// N/2 up to 8; a narrower fan (larger N) is summed exactly.
constexpr int kMaxFarDegree = 8;
constexpr double kMaxFarHalfExponent = 8.0;

// e^x, branch free so the loops vectorise (std::exp does not without -ffast-math). Cody–Waite
// reduction x = k ln2 + r, |r| ≤ ln2/2, degree-12 Taylor polynomial (truncation < 2e-16
// relative), 2^k assembled in the exponent bits. x is clamped to [−708, 708]: below, e^−708 ≈
// 3e-308 instead of a subnormal, irrelevant next to any other term of a sum; above cannot occur.
[[gnu::always_inline]] inline double exp_clamped(double x) {
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kShift = 6755399441055744.0;  // 1.5·2^52: adding it rounds to an integer
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  x = x < -708.0 ? -708.0 : (x > 708.0 ? 708.0 : x);
  const double t = x * kLog2e + kShift;
  const double k = t - kShift;
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  double p = 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  const std::uint64_t scale =
      (std::bit_cast<std::uint64_t>(t) - std::bit_cast<std::uint64_t>(kShift) + 1023u) << 52;
  return p * std::bit_cast<double>(scale);
}

// The radial factor a·e^(−bρ)·T(ρ) with its ρ-derivative. T is the C¹ cubic taper of the cutoff;
// the constants are chosen so one branch-free formula covers no cutoff (inv_width = 0, taper_start
// huge: s = 0), a hard cut (inv_width huge: s ∈ {0, 1}) and a taper.
struct RadialLaw {
  double a = 0, b = 0;
  double taper_start = 1e300;
  double inv_width = 0;
  double cutoff = 0;  // 0 = none (only for cell pruning)

  void taper(double rho, double& T, double& dT) const {
    double s = (rho - taper_start) * inv_width;
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
    T = 1.0 - s * s * (3.0 - 2.0 * s);
    dT = -6.0 * s * (1.0 - s) * inv_width;
  }
};

// w(c) = ((1 + c)/2)^(N/2) and dw/dc, c = v̂·r̂ = cos ψ; cos^N(ψ/2) by the half-angle identity.
template <int M>
struct IntegerLaw {
  static void eval(double c, double& w, double& dw) {
    const double base = 0.5 * (1.0 + c);
    double lower = 1.0;  // base^(M−1)
    for (int i = 1; i < M; ++i) lower *= base;
    w = M == 0 ? 1.0 : lower * base;
    dw = M == 0 ? 0.0 : 0.5 * M * lower;
  }
};

// ln x for x in [1e-300, 1], branch free like exp_clamped (std::log does not vectorise).
// x = 2^e·f with f in [√½, √2); ln f = 2 atanh(s), s = (f − 1)/(f + 1), |s| ≤ 0.172, by its odd
// series to s^21 (truncation < 1e-17); e ln 2 in two parts; the integer e becomes a double by the
// shift trick of exp_clamped. The kept check is the exact sum against brute force with std::pow
// at N = 3.5 (ActiveStressIndex, 1e-12); a one-off comparison when it was written gave ≤ 4.8e-16
// relative against std::log over 1e7 points of [1e-300, 1] and ≤ 1e-15 for the power (x > 1e-10).
[[gnu::always_inline]] inline double log_unit(double x) {
  constexpr double kShift = 6755399441055744.0;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  constexpr std::uint64_t kMantissa = (std::uint64_t{1} << 52) - 1;
  constexpr std::uint64_t kOne = std::uint64_t{1023} << 52;
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  double f = std::bit_cast<double>((bits & kMantissa) | kOne);  // [1, 2)
  std::uint64_t biased = bits >> 52;
  const bool high = f > 1.4142135623730951;
  f = high ? 0.5 * f : f;
  biased = high ? biased + 1 : biased;
  const double e = std::bit_cast<double>(std::bit_cast<std::uint64_t>(kShift) + biased) - kShift - 1023.0;
  const double s = (f - 1.0) / (f + 1.0);
  const double z = s * s;
  double p = 1.0 / 21;
  p = p * z + 1.0 / 19;
  p = p * z + 1.0 / 17;
  p = p * z + 1.0 / 15;
  p = p * z + 1.0 / 13;
  p = p * z + 1.0 / 11;
  p = p * z + 1.0 / 9;
  p = p * z + 1.0 / 7;
  p = p * z + 1.0 / 5;
  p = p * z + 1.0 / 3;
  p = p * z + 1.0;
  return e * kLn2Hi + (2.0 * s * p + e * kLn2Lo);
}

struct PowLaw {
  double m;
  void eval(double c, double& w, double& dw) const {
    double base = 0.5 * (1.0 + c);
    base = base < 0.0 ? 0.0 : (base > 1.0 ? 1.0 : base);
    // base^m = e^(m ln base); the clamp keeps ln finite, the select gives 0^m = 0 (m > 0 here).
    const double safe = base < 1e-300 ? 1e-300 : base;
    w = base > 0.0 ? exp_clamped(m * log_unit(safe)) : 0.0;
    dw = base > 0.0 ? 0.5 * m * w / base : 0.0;  // infinite for N < 2 at base 0: decision, 0
  }
};

// Near-field partial sums: σ_ij = Σ f w u_i u_j, and the R-gradient ∂σ_ij/∂R_k = G_ijk + δ_ik H_j +
// δ_jk H_i, so 6 + 18 + 3 accumulators instead of 27 + 27.
struct NearSums {
  double s[6] = {0, 0, 0, 0, 0, 0};
  double g[18] = {};  // g[3·sym + k]
  double h[3] = {0, 0, 0};
};

struct SourceArrays {
  std::vector<double> px, py, pz, vx, vy, vz;
};
// Its six fields, for the loops that treat them alike.
constexpr std::array<std::vector<double> SourceArrays::*, 6> kSourceFields{
    &SourceArrays::px, &SourceArrays::py, &SourceArrays::pz, &SourceArrays::vx, &SourceArrays::vy, &SourceArrays::vz};

// The loops below run over whole vectors of kLanes entries from a run's start, the lanes past
// the run's end counting zero. A run is short (a row's far cells, or the sources of a few
// cells), and GCC 12 finishes a vectorised loop with a scalar tail: perf put half of the far
// loop's time in it. The arrays carry kLanes zero entries past their end, so the last run's
// lanes stay in bounds. 8 doubles: the AVX-512 clone's width (a multiple of the others').
constexpr std::size_t kLanes = 8;
inline std::size_t whole_lanes_end(std::size_t begin, std::size_t end) {
  return begin + (end - begin + kLanes - 1) / kLanes * kLanes;
}

// Per-cell blend weights of one row of cells, indexed by the cell's x index: α (the exact sum's
// share; 1 − α is the aggregate's) and ∂α/∂x. Cells outside the blend shell have α ∈ {0, 1}
// and ∇α = 0. See Impl::blended_row. The same per source of the row's exact run (sa, sgx, ...,
// indexed from the run's first source): the exact loop then loads them in order instead of
// gathering them through each source's cell, which GCC does with scalar loads.
struct RowBlend {
  std::vector<double> alpha, gx, gy, gz;
  std::vector<double> sa, sgx, sgy, sgz;
};

// A run's pair terms, one entry per source (or far cell) from the run's start, padded to whole
// vectors: û, the stress weight G (σ_ij = Σ G u_i u_j) and the R-gradient's A and B
// (∂σ_ij/∂R_k = Σ u_i u_j A_k + δ_ik B u_j + δ_jk B u_i, i.e. NearSums' g and h). The terms and
// their sums are two loops: in one, the 27 accumulators and the terms' temporaries need more
// vector registers than AVX-512 has, and the spills took a third of the loop's time (perf).
// Each term and each accumulator's sequence of additions is the same as in one loop.
class PairTerms {
 public:
  enum Field { kUx, kUy, kUz, kG, kA0, kA1, kA2, kB, kFields };
  std::size_t fill = 0;  // terms waiting to be summed, a whole number of vectors

  // Where a run writes its `lanes` terms, each field's first slot.
  struct Slots {
    double *ux, *uy, *uz, *G, *A0, *A1, *A2, *B;
  };
  Slots append(std::size_t lanes) {
    reserve_more(lanes);
    const Slots slots{field(kUx) + fill, field(kUy) + fill, field(kUz) + fill, field(kG) + fill,
                      field(kA0) + fill, field(kA1) + fill, field(kA2) + fill, field(kB) + fill};
    fill += lanes;
    return slots;
  }

  double* field(Field f) { return base_ + f * capacity_; }
  // Room for `lanes` more terms past fill; the waiting ones are kept.
  void reserve_more(std::size_t lanes) {
    if (fill + lanes <= capacity_) return;
    const std::size_t cap = (std::max(2 * capacity_, fill + lanes) + kLanes - 1) / kLanes * kLanes;
    std::vector<double> storage(kFields * cap + kLanes);
    // 64-byte aligned fields: a vector of terms never straddles two cache lines.
    const std::size_t skew = reinterpret_cast<std::uintptr_t>(storage.data()) / sizeof(double) % kLanes;
    double* base = storage.data() + (kLanes - skew) % kLanes;
    for (int f = 0; f < kFields; ++f)
      std::copy(field(Field(f)), field(Field(f)) + fill, base + f * cap);
    storage_.swap(storage);
    base_ = base;
    capacity_ = cap;
  }

 private:
  std::vector<double> storage_;
  double* base_ = nullptr;
  std::size_t capacity_ = 0;
};

// A point's terms are summed once this many are waiting (8 fields × 512 doubles: 32 kB, in the
// L1 cache), not after each run: the 27 sums of a run's vectors into scalars cost about as much
// as the terms of a far run of two vectors. The chunks follow from the point's runs alone, so the
// order of the additions does not depend on threads.
constexpr std::size_t kTermChunk = 512;

inline PairTerms& thread_terms() {
  thread_local PairTerms terms;
  return terms;
}

// The sums of the terms [from, fill) into out, in the order of the terms; fill goes back to from.
template <bool Grad>
[[gnu::always_inline]] inline void reduce_terms(PairTerms& t, std::size_t from, NearSums& out) {
  const std::size_t lanes = t.fill - from;
  const double* tux = t.field(PairTerms::kUx) + from;
  const double* tuy = t.field(PairTerms::kUy) + from;
  const double* tuz = t.field(PairTerms::kUz) + from;
  const double* tG = t.field(PairTerms::kG) + from;
  const double* tA0 = t.field(PairTerms::kA0) + from;
  const double* tA1 = t.field(PairTerms::kA1) + from;
  const double* tA2 = t.field(PairTerms::kA2) + from;
  const double* tB = t.field(PairTerms::kB) + from;
  t.fill = from;
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0;
  double g00 = 0, g01 = 0, g02 = 0, g10 = 0, g11 = 0, g12 = 0, g20 = 0, g21 = 0, g22 = 0;
  double g30 = 0, g31 = 0, g32 = 0, g40 = 0, g41 = 0, g42 = 0, g50 = 0, g51 = 0, g52 = 0;
  double h0 = 0, h1 = 0, h2 = 0;
#pragma omp simd reduction(+ : s0, s1, s2, s3, s4, s5, g00, g01, g02, g10, g11, g12, g20, g21, \
                               g22, g30, g31, g32, g40, g41, g42, g50, g51, g52, h0, h1, h2)
  for (std::size_t k = 0; k < lanes; ++k) {
    const double ux = tux[k], uy = tuy[k], uz = tuz[k], G = tG[k];
    const double xx = ux * ux, yy = uy * uy, zz = uz * uz, xy = ux * uy, xz = ux * uz, yz = uy * uz;
    s0 += G * xx;
    s1 += G * yy;
    s2 += G * zz;
    s3 += G * xy;
    s4 += G * xz;
    s5 += G * yz;
    if constexpr (Grad) {
      const double A0 = tA0[k], A1 = tA1[k], A2 = tA2[k], B = tB[k];
      g00 += xx * A0; g01 += xx * A1; g02 += xx * A2;
      g10 += yy * A0; g11 += yy * A1; g12 += yy * A2;
      g20 += zz * A0; g21 += zz * A1; g22 += zz * A2;
      g30 += xy * A0; g31 += xy * A1; g32 += xy * A2;
      g40 += xz * A0; g41 += xz * A1; g42 += xz * A2;
      g50 += yz * A0; g51 += yz * A1; g52 += yz * A2;
      h0 += B * ux;
      h1 += B * uy;
      h2 += B * uz;
    }
  }
  const double sums[6] = {s0, s1, s2, s3, s4, s5};
  for (int i = 0; i < 6; ++i) out.s[i] += sums[i];
  if constexpr (Grad) {
    const double g[18] = {g00, g01, g02, g10, g11, g12, g20, g21, g22,
                          g30, g31, g32, g40, g41, g42, g50, g51, g52};
    for (int i = 0; i < 18; ++i) out.g[i] += g[i];
    out.h[0] += h0;
    out.h[1] += h1;
    out.h[2] += h2;
  }
}

// Exact sum over sources [begin, end): the hot loop. Written as plain scalar code so the
// compiler vectorises it; the order of the additions is fixed by the binary, so a point's result
// does not depend on threads.
// With Weighted, each source counts with its cell's blend weight α (RowBlend): σ += α K, and
// in the R-gradient ∂(αK)/∂R = α ∂K/∂R − K ∇α (∂α/∂R = −∇α as R = x_s − x). That sums a row's
// exact and blended cells in one run instead of one run per blended cell.
template <bool Grad, bool Weighted, class Law>
[[gnu::always_inline]] inline void near_run(const SourceArrays& src, std::size_t begin, std::size_t end, const Vec3& x,
              const RadialLaw& rad, const Law& law, const RowBlend* wb, PairTerms& t) {
  const double x0 = x[0], x1 = x[1], x2 = x[2];
  const double* px = src.px.data() + begin;
  const double* py = src.py.data() + begin;
  const double* pz = src.pz.data() + begin;
  const double* vx = src.vx.data() + begin;
  const double* vy = src.vy.data() + begin;
  const double* vz = src.vz.data() + begin;
  const double* sa = Weighted ? wb->sa.data() : nullptr;
  const double* sgx = Weighted ? wb->sgx.data() : nullptr;
  const double* sgy = Weighted ? wb->sgy.data() : nullptr;
  const double* sgz = Weighted ? wb->sgz.data() : nullptr;
  const double a = rad.a, b = rad.b;
  constexpr double eps = SproutStressField::kCoincidentRadius;
  const std::size_t count = end - begin;
  const std::size_t lanes = whole_lanes_end(begin, end) - begin;
  const PairTerms::Slots o = t.append(lanes);
#pragma omp simd
  for (std::size_t k = 0; k < lanes; ++k) {
    // Eq. (7): r = x_s − x, the difference taken in double (positions are ~1e4 µm).
    const double rx = px[k] - x0, ry = py[k] - x1, rz = pz[k] - x2;
    const double dx = vx[k], dy = vy[k], dz = vz[k];
    const double wj = Weighted ? sa[k] : 1.0;
    const double rho = std::sqrt(rx * rx + ry * ry + rz * rz);
    const bool live = rho > eps && k < count;  // a lane past the run adds exact zeros
    const double inv = live ? 1.0 / rho : 0.0;
    const double ux = rx * inv, uy = ry * inv, uz = rz * inv;
    const double c = dx * ux + dy * uy + dz * uz;
    double w, dw;
    law.eval(c, w, dw);
    const double e = exp_clamped(-b * rho);
    double T, dT;
    rad.taper(rho, T, dT);
    const double f = live ? a * e * T : 0.0;  // Eq. (8) radial factor with the taper
    const double fw = f * w;
    const double fwa = Weighted ? fw * wj : fw;
    o.ux[k] = ux, o.uy[k] = uy, o.uz[k] = uz, o.G[k] = fwa;
    if constexpr (Grad) {
      const double fp = live ? a * e * (dT - b * T) : 0.0;  // d(a e^(−bρ) T)/dρ
      double cu = fp * w - 2.0 * fw * inv - f * dw * c * inv;
      double cv = f * dw * inv;
      if constexpr (Weighted) cu *= wj, cv *= wj;
      double A0 = cu * ux + cv * dx, A1 = cu * uy + cv * dy, A2 = cu * uz + cv * dz;
      if constexpr (Weighted) {
        A0 -= fw * sgx[k];
        A1 -= fw * sgy[k];
        A2 -= fw * sgz[k];
      }
      o.A0[k] = A0, o.A1[k] = A1, o.A2[k] = A2, o.B[k] = fwa * inv;
    }
  }
}

// The law is a template parameter so the loop is specialised and vectorised per N. The x86-64
// build also gets AVX-512 and AVX2/FMA clones chosen at load time (AVX2 2× faster than SSE2;
// AVX-512 another 1.7× on the exact sum here); each point's sum is then the same on every
// thread, so results stay independent of the thread count (they may differ in the last bits
// between machines with different vector units).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define ANGIO_KERNEL_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ANGIO_KERNEL_CLONES
#endif

template <bool Grad>
ANGIO_KERNEL_CLONES void near_dispatch(const SourceArrays& src, std::size_t begin, std::size_t end,
                                       const Vec3& x, const RadialLaw& rad, int integer_m,
                                       double pow_m, PairTerms& t) {
  switch (integer_m) {
    case 0: return near_run<Grad, false>(src, begin, end, x, rad, IntegerLaw<0>{}, nullptr, t);
    case 1: return near_run<Grad, false>(src, begin, end, x, rad, IntegerLaw<1>{}, nullptr, t);
    case 2: return near_run<Grad, false>(src, begin, end, x, rad, IntegerLaw<2>{}, nullptr, t);
    case 3: return near_run<Grad, false>(src, begin, end, x, rad, IntegerLaw<3>{}, nullptr, t);
    case 4: return near_run<Grad, false>(src, begin, end, x, rad, IntegerLaw<4>{}, nullptr, t);
    default: return near_run<Grad, false>(src, begin, end, x, rad, PowLaw{pow_m}, nullptr, t);
  }
}

// The same with the row's blend weights (Impl::blended_row).
template <bool Grad>
ANGIO_KERNEL_CLONES void weighted_dispatch(const SourceArrays& src, std::size_t begin, std::size_t end,
                                           const Vec3& x, const RadialLaw& rad, int integer_m,
                                           double pow_m, const RowBlend& wb, PairTerms& t) {
  switch (integer_m) {
    case 0: return near_run<Grad, true>(src, begin, end, x, rad, IntegerLaw<0>{}, &wb, t);
    case 1: return near_run<Grad, true>(src, begin, end, x, rad, IntegerLaw<1>{}, &wb, t);
    case 2: return near_run<Grad, true>(src, begin, end, x, rad, IntegerLaw<2>{}, &wb, t);
    case 3: return near_run<Grad, true>(src, begin, end, x, rad, IntegerLaw<3>{}, &wb, t);
    case 4: return near_run<Grad, true>(src, begin, end, x, rad, IntegerLaw<4>{}, &wb, t);
    default: return near_run<Grad, true>(src, begin, end, x, rad, PowLaw{pow_m}, &wb, t);
  }
}

// Far-field cell aggregates for a weight linear in û (N = 0 and N = 2), one array per field so
// the far loop vectorises like the near one: W(û) = w0 + s·û (N = 2: w0 = n/2, s = Σv̂/2;
// N = 0: w0 = n, s = 0), Ĉ the position covariance, t = tr Ĉ.
struct LinearCells {
  std::vector<double> cx, cy, cz, w0, sx, sy, sz, c00, c11, c22, c01, c02, c12, tr;
  void resize(std::size_t n) {
    for (auto* v : {&cx, &cy, &cz, &w0, &sx, &sy, &sz, &c00, &c11, &c22, &c01, &c02, &c12, &tr})
      v->assign(n, 0.0);
  }
};

// Cells [begin, end) by their aggregates (see far_cell below for the formula); the result goes
// into NearSums' R-gradient form so near and far share the conversion. Empty cells have w0 =
// s = 0 and add exact zeros.
// With Blend, cell j (x index j − row) counts with weight β = 1 − α of the row's blend, and
// ∂(βσ)/∂R = β ∂σ/∂R + σ ∇α (∂β/∂R = +∇α as R = c − x).
template <bool Grad, bool Blend>
[[gnu::always_inline]] inline void far_run(const LinearCells& fc, std::size_t begin,
                                           std::size_t end, const Vec3& x, const RadialLaw& rad,
                                           const RowBlend* wb, std::size_t row, PairTerms& t) {
  const double x0 = x[0], x1 = x[1], x2 = x[2];
  const double a = rad.a, b = rad.b;
  constexpr double eps = SproutStressField::kCoincidentRadius;
  const std::size_t count = end - begin;
  const std::size_t lanes = whole_lanes_end(begin, end) - begin;
  const PairTerms::Slots o = t.append(lanes);
  const double* fcx = fc.cx.data() + begin;
  const double* fcy = fc.cy.data() + begin;
  const double* fcz = fc.cz.data() + begin;
  const double* fw0 = fc.w0.data() + begin;
  const double* fsx = fc.sx.data() + begin;
  const double* fsy = fc.sy.data() + begin;
  const double* fsz = fc.sz.data() + begin;
  const double* f00 = fc.c00.data() + begin;
  const double* f11 = fc.c11.data() + begin;
  const double* f22 = fc.c22.data() + begin;
  const double* f01 = fc.c01.data() + begin;
  const double* f02 = fc.c02.data() + begin;
  const double* f12 = fc.c12.data() + begin;
  const double* ftr = fc.tr.data() + begin;
  const std::size_t off = begin - row;  // the blend weights are indexed by the row's x index
#pragma omp simd
  for (std::size_t k = 0; k < lanes; ++k) {
    const double rx = fcx[k] - x0, ry = fcy[k] - x1, rz = fcz[k] - x2;
    const double w0 = fw0[k], sx = fsx[k], sy = fsy[k], sz = fsz[k];
    const double c00 = f00[k], c11 = f11[k], c22 = f22[k];
    const double c01 = f01[k], c02 = f02[k], c12 = f12[k];
    const double rho = std::sqrt(rx * rx + ry * ry + rz * rz);
    const bool live = rho > eps && k < count;  // a lane past the run adds exact zeros
    const double inv = live ? 1.0 / rho : 0.0;
    const double ux = rx * inv, uy = ry * inv, uz = rz * inv;
    const double W = w0 + sx * ux + sy * uy + sz * uz;
    const double Cx = c00 * ux + c01 * uy + c02 * uz;
    const double Cy = c01 * ux + c11 * uy + c12 * uz;
    const double Cz = c02 * ux + c12 * uy + c22 * uz;
    const double q = ux * Cx + uy * Cy + uz * Cz;
    const double tq = ftr[k] - q;
    const double eE = exp_clamped(-b * rho + 0.5 * b * b * q - 0.5 * b * inv * tq);
    double T, dT;
    rad.taper(rho, T, dT);
    const double G0 = live ? a * T * W * eE : 0.0;
    const double beta = Blend ? 1.0 - wb->alpha[off + k] : 1.0;
    const double G = beta * G0;
    o.ux[k] = ux, o.uy[k] = uy, o.uz[k] = uz, o.G[k] = G;
    if constexpr (Grad) {
      // dG/dR = a e^E [dT W û + T W dE + T P∇W/ρ], dE = −b û + (b²/2 + b/2ρ) dq + b (t−q)/(2ρ²) û,
      // dq = 2 (Ĉû − q û)/ρ, ∇W = s. Then ∂σ_ij/∂R_k = u_i u_j (dG_k − 2G u_k/ρ) + G/ρ (δ_ik u_j + δ_jk u_i).
      const double ae = live ? beta * a * eE : 0.0;
      const double kq = (b * b + b * inv) * inv;  // (b²/2 + b/2ρ)·2/ρ
      const double su = sx * ux + sy * uy + sz * uz;
      const double cu = ae * (dT * W - b * T * W + 0.5 * b * tq * inv * inv * T * W -
                         T * W * kq * q - T * su * inv) -
                   2.0 * G * inv;
      const double cc = ae * T * W * kq;
      const double cs = ae * T * inv;
      double A0 = cu * ux + cc * Cx + cs * sx;
      double A1 = cu * uy + cc * Cy + cs * sy;
      double A2 = cu * uz + cc * Cz + cs * sz;
      if constexpr (Blend) {
        A0 += G0 * wb->gx[off + k];
        A1 += G0 * wb->gy[off + k];
        A2 += G0 * wb->gz[off + k];
      }
      o.A0[k] = A0, o.A1[k] = A1, o.A2[k] = A2, o.B[k] = G * inv;
    }
  }
}

template <bool Grad>
ANGIO_KERNEL_CLONES void far_dispatch(const LinearCells& fc, std::size_t begin, std::size_t end,
                                      const Vec3& x, const RadialLaw& rad, PairTerms& t) {
  far_run<Grad, false>(fc, begin, end, x, rad, nullptr, 0, t);
}

template <bool Grad>
ANGIO_KERNEL_CLONES void blended_far_dispatch(const LinearCells& fc, std::size_t begin, std::size_t end,
                                              const Vec3& x, const RadialLaw& rad, const RowBlend& wb,
                                              std::size_t row, PairTerms& t) {
  far_run<Grad, true>(fc, begin, end, x, rad, &wb, row, t);
}

// The waiting terms [from, fill) summed into out (reduce_terms).
template <bool Grad>
ANGIO_KERNEL_CLONES void reduce_dispatch(PairTerms& t, std::size_t from, NearSums& out) {
  reduce_terms<Grad>(t, from, out);
}

inline void reduce(PairTerms& t, std::size_t from, NearSums& out, bool with_gradient) {
  with_gradient ? reduce_dispatch<true>(t, from, out) : reduce_dispatch<false>(t, from, out);
}

// per_cell[ix] of cells ix ∈ [e0, e1] copied to their sources' slots [start[ix] − b,
// start[ix + 1] − b), a whole vector at a time: a cell's last vector runs on into the next cell's
// slots, which that cell then overwrites (the cells go in order), and the last cell's into
// padding. (A fill per cell ran as 2-lane scalar-width stores: 15 % of evaluate_point, perf.)
ANGIO_KERNEL_CLONES void spread_per_cell(const double* per_cell, const std::size_t* start,
                                         std::size_t b, int e0, int e1, double* per_source) {
  for (int ix = e0; ix <= e1; ++ix) {
    const double v = per_cell[ix];
    for (std::size_t k = start[ix] - b; k < start[ix + 1] - b; k += kLanes)
      for (std::size_t l = 0; l < kLanes; ++l) per_source[k + l] = v;
  }
}

// A point's waiting terms and the sums they go to: every run appends its terms, settle() sums
// them once a chunk is waiting, finish() the rest.
struct PointSums {
  PairTerms& terms;
  bool with_gradient;
  NearSums sums;
  void settle() {
    if (terms.fill >= kTermChunk) reduce(terms, 0, sums, with_gradient);
  }
  const NearSums& finish() {
    reduce(terms, 0, sums, with_gradient);
    return sums;
  }
};

// σ and ∂σ/∂x in their final form; far-field and blended cells add here.
struct Accum {
  Mat3 stress = Mat3::Zero();
  std::array<Mat3, 3> grad{Mat3::Zero(), Mat3::Zero(), Mat3::Zero()};

  void add(const NearSums& n, double weight, bool with_gradient) {
    for (int q = 0; q < 6; ++q) {
      const int i = kSym[q][0], j = kSym[q][1];
      stress(i, j) += weight * n.s[q];
      if (i != j) stress(j, i) += weight * n.s[q];
    }
    if (!with_gradient) return;
    for (int k = 0; k < 3; ++k)
      for (int q = 0; q < 6; ++q) {
        const int i = kSym[q][0], j = kSym[q][1];
        // ∂/∂x = −∂/∂R because R = x_s − x.
        double d = n.g[3 * q + k];
        if (i == k) d += n.h[j];
        if (j == k) d += n.h[i];
        grad[k](i, j) -= weight * d;
        if (i != j) grad[k](j, i) -= weight * d;
      }
  }
};

// The angular weight as a polynomial in t = v̂·û, w(t) = Σ_k c_k t^k ≈ ((1 + t)/2)^(N/2).
// For an even integer N it is the binomial expansion, exact; otherwise the degree-K Chebyshev
// interpolant on [−1, 1] (near-minimax), converted to the monomial basis (well conditioned for
// K ≤ 8). t is uniform on [−1, 1] for isotropic directions, so the interpolant's error is what a
// far cell's W(û) carries; docs/active_stress.md tables it per N.
std::vector<double> binomial_weight(int m) {
  std::vector<double> c(m + 1);
  double binom = 1;  // C(m, k), exact in double for m ≤ 8
  for (int k = 0; k <= m; ++k) {
    c[k] = std::ldexp(binom, -m);
    binom = binom * (m - k) / (k + 1);
  }
  return c;
}

std::vector<double> chebyshev_weight(double half_n, int degree) {
  const int count = degree + 1;
  std::vector<double> value(count), node(count);
  for (int j = 0; j < count; ++j) {
    node[j] = std::cos(M_PI * (j + 0.5) / count);
    value[j] = std::pow(0.5 * (1.0 + node[j]), half_n);
  }
  // Monomial coefficients of T_n by the recurrence T_{n+1} = 2t T_n − T_{n−1}.
  std::vector<std::vector<double>> T(count, std::vector<double>(count, 0.0));
  T[0][0] = 1;
  if (count > 1) T[1][1] = 1;
  for (int n = 1; n + 1 < count; ++n)
    for (int k = 0; k < count; ++k)
      T[n + 1][k] = (k > 0 ? 2 * T[n][k - 1] : 0.0) - T[n - 1][k];
  std::vector<double> c(count, 0.0);
  for (int n = 0; n < count; ++n) {
    double a = 0;  // Chebyshev coefficient from the discrete orthogonality at the nodes
    for (int j = 0; j < count; ++j) a += value[j] * std::cos(n * M_PI * (j + 0.5) / count);
    a *= (n == 0 ? 1.0 : 2.0) / count;
    for (int k = 0; k < count; ++k) c[k] += a * T[n][k];
  }
  return c;
}

// The direction moments Σ_s v̂^α of a cell, |α| ≤ K, and the coefficients that turn them into
// Σ_s w(v̂_s·û) = Σ_α coef_α M_α û^α: coef_α = c_|α| · |α|!/(α_x! α_y! α_z!) (multinomial).
struct Monomial {
  int p, q, r;
  double coef;
};

std::vector<Monomial> angular_monomials(const std::vector<double>& weight) {
  auto fact = [](int n) {
    double f = 1;
    for (int i = 2; i <= n; ++i) f *= i;
    return f;
  };
  std::vector<Monomial> out;
  for (int k = 0; k < static_cast<int>(weight.size()); ++k)
    for (int p = k; p >= 0; --p)
      for (int q = k - p; q >= 0; --q) {
        const int r = k - p - q;
        const double multi = fact(k) / (fact(p) * fact(q) * fact(r));
        out.push_back({p, q, r, weight[k] * multi});
      }
  return out;
}

struct CellAggregate {
  double count = 0;
  Vec3 centroid = Vec3::Zero();
  Mat3 covariance = Mat3::Zero();  // (1/n) Σ δδᵀ, δ = x_s − centroid
  std::vector<double> moments;     // coef_α Σ_s v̂^α, per angular_monomials()
};

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SproutStressField: " + what);
}

bool finite(const Vec3& v) { return v.allFinite(); }

}  // namespace

void MirrorPlane::reflect(Vec3& x, Vec3& v) const {
  if (axis >= 0) {  // the axis plane's arithmetic, exact: 2 S − x, −v
    x[axis] = 2.0 * coordinate - x[axis];
    v[axis] = -v[axis];
    return;
  }
  x -= 2.0 * (normal.dot(x) - coordinate) * normal;
  v -= 2.0 * normal.dot(v) * normal;
}

struct SproutStressField::Impl {
  SproutStressParameters params;
  RadialLaw radial;
  SourceArrays src;  // sorted by cell, stable in (sprout, image) order
  std::size_t sources = 0;
  Vec3 lo = Vec3::Zero();
  double h = 1;
  std::array<int, 3> n{1, 1, 1};
  std::vector<std::size_t> cell_start;  // size cells + 1
  bool far = false;
  double cutoff = 0;                   // µm, r_c or the far field's reach if nearer; 0 = none
  int far_m = 0;                       // degree of the angular weight polynomial
  std::vector<double> angular_weight;  // its coefficients c_0..c_far_m
  std::vector<Monomial> monomials;
  std::vector<CellAggregate> cells;  // far field, N/2 ≥ 2 (scalar path)
  LinearCells lin;                   // far field, N ∈ {0, 2} (vectorised path)
  std::vector<std::uint32_t> nonempty_before;  // per cell: non-empty cells before it (pair count)

  int integer_m = -1;  // N/2 when N/2 is an integer 0..4 (fast laws)
  double pow_m = 0;

  std::size_t linear(int ix, int iy, int iz) const {
    return static_cast<std::size_t>(ix) +
           static_cast<std::size_t>(n[0]) * (static_cast<std::size_t>(iy) +
                                             static_cast<std::size_t>(n[1]) * iz);
  }
  Vec3 cell_centre(int ix, int iy, int iz) const {
    return lo + h * Vec3(ix + 0.5, iy + 0.5, iz + 0.5);
  }

  void build(const std::vector<Sprout>& sprouts);
  void choose_grid(const Vec3& hi);  // lo and sources already set
  void build_aggregates();
  StressSample evaluate_point(const Vec3& x, bool with_gradient) const;
  template <class Row>
  void visit_rows(const Vec3& x, double radius, Row&& row) const;
  // The exact, cut-off sum at `count` neighbouring points from one shared run of candidates.
  bool clusters() const { return !far && cutoff > 0; }
  void evaluate_cluster(const Vec3* x, std::size_t count, bool with_gradient, StressSample* out) const;

  // Appends the terms of sources [begin, end) to `terms`.
  template <bool Grad>
  void near(std::size_t begin, std::size_t end, const Vec3& x, PairTerms& terms) const;
  void far_cell(const CellAggregate& cell, const Vec3& x, bool with_gradient, Accum& out) const;
  // Cells [c0, c1) of one row by their aggregates.
  void far_cells(std::size_t c0, std::size_t c1, const Vec3& x, bool with_gradient,
                 PointSums& sums, Accum& acc) const;
  bool axis_range(int axis, double centre, double radius, int& i0, int& i1) const;
  // One row of cells [x0, x1] with the linear aggregates; [t0, t1] the cells that may be within
  // the exact zone or its blend shell.
  void blended_row(const Vec3& x, bool with_gradient, std::size_t row, int x0, int x1, int t0,
                   int t1, int iy, int iz, std::uint64_t& pairs, PointSums& sums) const;
  void spread_weights(RowBlend& wb, std::size_t b, std::size_t e, std::size_t row, int e0, int e1,
                      bool with_gradient) const;
};

template <bool Grad>
void SproutStressField::Impl::near(std::size_t begin, std::size_t end, const Vec3& x,
                                   PairTerms& terms) const {
  near_dispatch<Grad>(src, begin, end, x, radial, integer_m, pow_m, terms);
}

void SproutStressField::Impl::build(const std::vector<Sprout>& sprouts) {
  const auto& p = params;
  require(std::isfinite(p.magnitude), "magnitude a must be finite");
  require(std::isfinite(p.decay) && p.decay >= 0, "decay b must be finite and >= 0");
  require(std::isfinite(p.angular_exponent) && p.angular_exponent >= 0,
          "angular exponent N must be finite and >= 0");
  require(std::isfinite(p.cutoff_radius) && p.cutoff_radius >= 0,
          "cutoff radius must be finite and >= 0 (0 = none)");
  require(std::isfinite(p.cutoff_taper) && p.cutoff_taper >= 0 && p.cutoff_taper < 1,
          "cutoff taper must be in [0, 1)");
  require(std::isfinite(p.far_field_opening) && p.far_field_opening >= 1.5,
          "far-field opening must be >= 1.5 cell sizes");
  require(std::isfinite(p.cell_size) && p.cell_size >= 0, "cell size must be finite and >= 0");
  require(std::isfinite(p.far_field_reach) && p.far_field_reach >= 0,
          "far-field reach must be finite and >= 0 decay lengths (0 = none)");
  require(std::isfinite(p.far_field_blend) && p.far_field_blend > 0 && p.far_field_blend <= 1,
          "far-field blend width must be in (0, 1] cell sizes");
  require(p.mirror_planes.size() <= 3, "at most 3 mirror planes");
  for (std::size_t i = 0; i < p.mirror_planes.size(); ++i) {
    const auto& m = p.mirror_planes[i];
    require(m.axis >= -1 && m.axis <= 2, "mirror plane axis must be 0, 1, 2 or -1 (a normal)");
    require(m.axis >= 0 || (finite(m.normal) && std::abs(m.normal.norm() - 1) <= 1e-9),
            "a mirror plane's normal must be a finite unit vector");
    require(std::isfinite(m.coordinate), "mirror plane coordinate must be finite");
    // Reflections in orthogonal planes commute: the 2^k subsets are the whole image group. At
    // other angles the group is larger (or infinite), and a subset's order would matter.
    for (std::size_t j = 0; j < i; ++j)
      require(std::abs(m.unit_normal().dot(p.mirror_planes[j].unit_normal())) <= 1e-9,
              "two mirror planes on the same axis, or planes that are not mutually orthogonal");
  }

  const double half_n = 0.5 * p.angular_exponent;
  const bool even_integer = half_n == std::floor(half_n);
  integer_m = even_integer && half_n <= 4 ? static_cast<int>(half_n) : -1;
  pow_m = half_n;
  // The far field's angular weight: exact for an even integer N ≤ 8, a Chebyshev interpolant
  // of degree clamp(⌈N/2⌉, 4, 8) for any other N ≤ 16 (exact to rounding for even N ≤ 16);
  // beyond N = 16 the fan is too narrow for degree 8 and every cell is summed exactly.
  const bool exact_weight = integer_m >= 0;  // the polynomial is cos^N(ψ/2) itself
  far = p.far_field && half_n <= kMaxFarHalfExponent;
  far_m = !far ? 0 : exact_weight ? integer_m
                   : std::clamp(static_cast<int>(std::ceil(half_n)), 4, kMaxFarDegree);
  if (far) angular_weight = exact_weight ? binomial_weight(far_m) : chebyshev_weight(half_n, far_m);

  // The far field's reach truncates the approximation, not the physics: the exact sum keeps
  // every source.
  cutoff = p.cutoff_radius;
  if (far && p.far_field_reach > 0 && p.decay > 0) {
    const double reach = p.far_field_reach / p.decay;
    cutoff = cutoff > 0 ? std::min(cutoff, reach) : reach;
  }
  radial.a = p.magnitude;
  radial.b = p.decay;
  radial.cutoff = cutoff;
  if (cutoff > 0) {
    radial.taper_start = cutoff * (1.0 - p.cutoff_taper);
    radial.inv_width = p.cutoff_taper > 0 ? 1.0 / (cutoff * p.cutoff_taper) : 1e300;
  }

  // Sources: each sprout, then its reflections across every non-empty subset of the planes
  // (model.md §4, Eq. 9 as a true reflection: x'_i = 2 S_i − x_i, v'_i = −v_i). They are
  // generated on the fly twice (bounds and cell counts, then the fill) rather than stored
  // twice: construction is once per solve and its cost is mostly first-touch of memory.
  const std::size_t images = std::size_t{1} << p.mirror_planes.size();
  for (std::size_t s = 0; s < sprouts.size(); ++s) {
    require(finite(sprouts[s].position), "sprout " + std::to_string(s) + " has a non-finite position");
    require(finite(sprouts[s].direction) && sprouts[s].direction.norm() > 0,
            "sprout " + std::to_string(s) + " has a zero or non-finite direction");
  }
  auto source = [&](std::size_t s, std::size_t mask, Vec3& xi, Vec3& vi) {
    xi = sprouts[s].position;
    vi = sprouts[s].direction / sprouts[s].direction.norm();
    for (std::size_t k = 0; k < p.mirror_planes.size(); ++k)
      if (mask & (std::size_t{1} << k)) p.mirror_planes[k].reflect(xi, vi);
  };
  sources = sprouts.size() * images;
  if (sources == 0) return;
  Vec3 hi, xi, vi;
  source(0, 0, lo, vi);
  hi = lo;
  for (std::size_t s = 0; s < sprouts.size(); ++s)
    for (std::size_t mask = 0; mask < images; ++mask) {
      source(s, mask, xi, vi);
      lo = lo.cwiseMin(xi);
      hi = hi.cwiseMax(xi);
    }
  choose_grid(hi);

  // Counting sort by cell keeps the (sprout, image) order inside a cell: deterministic layout.
  auto cell_index = [&](const Vec3& x) {
    int idx[3];
    for (int a = 0; a < 3; ++a) {
      const double t = std::floor((x[a] - lo[a]) / h);
      idx[a] = static_cast<int>(std::clamp(t, 0.0, static_cast<double>(n[a] - 1)));
    }
    return linear(idx[0], idx[1], idx[2]);
  };
  const std::size_t cell_count = static_cast<std::size_t>(n[0]) * n[1] * n[2];
  cell_start.assign(cell_count + 1, 0);
  for (std::size_t s = 0; s < sprouts.size(); ++s)
    for (std::size_t mask = 0; mask < images; ++mask) {
      source(s, mask, xi, vi);
      ++cell_start[cell_index(xi) + 1];
    }
  for (std::size_t c = 0; c < cell_count; ++c) cell_start[c + 1] += cell_start[c];
  std::vector<std::size_t> fill(cell_start.begin(), cell_start.end() - 1);
  for (auto field : kSourceFields) (src.*field).assign(sources + kLanes, 0.0);
  for (std::size_t s = 0; s < sprouts.size(); ++s)
    for (std::size_t mask = 0; mask < images; ++mask) {
      source(s, mask, xi, vi);
      const std::size_t at = fill[cell_index(xi)]++;
      src.px[at] = xi[0];
      src.py[at] = xi[1];
      src.pz[at] = xi[2];
      src.vx[at] = vi[0];
      src.vy[at] = vi[1];
      src.vz[at] = vi[2];
    }
  if (far) build_aggregates();
}

void SproutStressField::Impl::choose_grid(const Vec3& hi) {
  const double extent = (hi - lo).maxCoeff();
  require(std::isfinite(extent), "sprout positions (with images) span more than the double range");
  // Automatic: with the far field 2/b, where the second-order cumulant correction of the
  // aggregates still leaves < 1e-3 per cell and a cell holds many sources; without it 1/b, which
  // only sets the granularity of the cutoff pruning.
  h = params.cell_size > 0 ? params.cell_size
      : params.decay > 0   ? (far ? 2.0 : 1.0) / params.decay
                           : std::max(extent / 16.0, 1.0);
  h = std::max(h, 1e-6 * std::max(extent, 1.0));  // no degenerate cells
  // Keep the grid proportionate to the sources: empty cells cost memory and loop overhead.
  const double cap = std::max(4096.0, 4.0 * static_cast<double>(sources));
  for (;;) {  // counted in double: widely spread sprouts must not overflow an int
    double cells = 1;
    for (int a = 0; a < 3; ++a) cells *= std::max(1.0, std::ceil((hi[a] - lo[a]) / h));
    if (cells <= cap) break;
    h *= std::max(1.01, std::cbrt(cells / cap));
  }
  // The grid starts a quarter cell below the lowest source. Sources often sit exactly on faces
  // (tips stopped at a wall, sprouts on a symmetry plane, whose images span the plane evenly),
  // and from the lowest one the faces are often whole multiples of h away: a cell boundary on a
  // face would make each such source's cell, and so the far field's aggregates, hinge on its
  // last bits (the x ↔ y mirror check of the square gel saw it as 1e-5 in u).
  for (int a = 0; a < 3; ++a) {
    lo[a] -= 0.25 * h;
    n[a] = static_cast<int>(std::max(1.0, std::ceil((hi[a] - lo[a]) / h)));
  }
}

void SproutStressField::Impl::build_aggregates() {
  monomials = angular_monomials(angular_weight);
  cells.assign(cell_start.size() - 1, CellAggregate{});
  for (std::size_t c = 0; c + 1 < cell_start.size(); ++c) {
    const std::size_t b = cell_start[c], e = cell_start[c + 1];
    if (b == e) continue;
    CellAggregate& agg = cells[c];
    agg.count = static_cast<double>(e - b);
    for (std::size_t j = b; j < e; ++j) agg.centroid += Vec3(src.px[j], src.py[j], src.pz[j]);
    agg.centroid /= agg.count;
    agg.moments.assign(monomials.size(), 0.0);
    for (std::size_t j = b; j < e; ++j) {
      const Vec3 d = Vec3(src.px[j], src.py[j], src.pz[j]) - agg.centroid;
      agg.covariance += d * d.transpose();
      for (std::size_t q = 0; q < monomials.size(); ++q) {
        const auto& mo = monomials[q];
        double m = 1;
        for (int i = 0; i < mo.p; ++i) m *= src.vx[j];
        for (int i = 0; i < mo.q; ++i) m *= src.vy[j];
        for (int i = 0; i < mo.r; ++i) m *= src.vz[j];
        agg.moments[q] += m;
      }
    }
    agg.covariance /= agg.count;
    for (std::size_t q = 0; q < monomials.size(); ++q) agg.moments[q] *= monomials[q].coef;
  }
  nonempty_before.assign(cells.size() + 1, 0);
  for (std::size_t c = 0; c < cells.size(); ++c)
    nonempty_before[c + 1] = nonempty_before[c] + (cells[c].count > 0 ? 1u : 0u);
  if (far_m > 1) return;
  lin.resize(cells.size() + kLanes);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const CellAggregate& agg = cells[c];
    if (agg.count == 0) continue;
    lin.cx[c] = agg.centroid[0];
    lin.cy[c] = agg.centroid[1];
    lin.cz[c] = agg.centroid[2];
    // W(û) = Σ_α coef_α M_α û^α, degree ≤ 1: constant term, then the x, y, z terms.
    lin.w0[c] = agg.moments[0];
    if (far_m == 1) {
      lin.sx[c] = agg.moments[1];
      lin.sy[c] = agg.moments[2];
      lin.sz[c] = agg.moments[3];
    }
    lin.c00[c] = agg.covariance(0, 0);
    lin.c11[c] = agg.covariance(1, 1);
    lin.c22[c] = agg.covariance(2, 2);
    lin.c01[c] = agg.covariance(0, 1);
    lin.c02[c] = agg.covariance(0, 2);
    lin.c12[c] = agg.covariance(1, 2);
    lin.tr[c] = agg.covariance.trace();
  }
  cells.clear();  // the vectorised path needs only the arrays
}

void SproutStressField::Impl::far_cells(std::size_t c0, std::size_t c1, const Vec3& x,
                                        bool with_gradient, PointSums& sums, Accum& acc) const {
  if (far_m <= 1) {
    with_gradient ? far_dispatch<true>(lin, c0, c1, x, radial, sums.terms)
                  : far_dispatch<false>(lin, c0, c1, x, radial, sums.terms);
    sums.settle();
    return;
  }
  for (std::size_t c = c0; c < c1; ++c)
    if (cells[c].count > 0) far_cell(cells[c], x, with_gradient, acc);
}

// One cell replaced by its aggregate at the centroid c, R = c − x, û = R/ρ:
//   σ ≈ a T(ρ) e^E W(û) û⊗û,  W(û) = Σ_s ((1 + v̂_s·û)/2)^m (exact in the directions),
//   E = −bρ + (b²/2) ûᵀĈû − (b/2ρ)(tr Ĉ − ûᵀĈû)
// E is the second-order cumulant of −b‖x_s − x‖ over the cell: the first term corrects the
// convexity of e^(−b r) along û (an O((bh)²) bias, 4 % for h = 1/b without it), the second the
// lateral spread. ∂σ/∂x is the exact derivative of this expression.
void SproutStressField::Impl::far_cell(const CellAggregate& cell, const Vec3& x,
                                       bool with_gradient, Accum& out) const {
  const Vec3 R = cell.centroid - x;
  const double rho = R.norm();
  if (!(rho > SproutStressField::kCoincidentRadius)) return;
  const Vec3 u = R / rho;
  double T, dT;
  radial.taper(rho, T, dT);
  if (T == 0.0 && dT == 0.0) return;
  const double b = radial.b;

  // W(û) and its (unprojected) gradient from the direction moments.
  double pw[3][kMaxFarDegree + 1];
  for (int a = 0; a < 3; ++a) {
    pw[a][0] = 1;
    for (int k = 1; k <= far_m; ++k) pw[a][k] = pw[a][k - 1] * u[a];
  }
  double W = 0;
  Vec3 dW = Vec3::Zero();
  for (std::size_t q = 0; q < monomials.size(); ++q) {
    const auto& mo = monomials[q];
    const double cm = cell.moments[q];
    W += cm * pw[0][mo.p] * pw[1][mo.q] * pw[2][mo.r];
    if (mo.p > 0) dW[0] += cm * mo.p * pw[0][mo.p - 1] * pw[1][mo.q] * pw[2][mo.r];
    if (mo.q > 0) dW[1] += cm * mo.q * pw[0][mo.p] * pw[1][mo.q - 1] * pw[2][mo.r];
    if (mo.r > 0) dW[2] += cm * mo.r * pw[0][mo.p] * pw[1][mo.q] * pw[2][mo.r - 1];
  }
  const Vec3 Cu = cell.covariance * u;
  const double q = u.dot(Cu);
  const double t = cell.covariance.trace();
  const double E = -b * rho + 0.5 * b * b * q - 0.5 * b / rho * (t - q);
  const double eE = std::exp(E);
  const double G = radial.a * T * W * eE;
  out.stress += G * u * u.transpose();  // Eq. (8) for the aggregate
  if (!with_gradient) return;

  const Mat3 P = Mat3::Identity() - u * u.transpose();
  const Vec3 dq = 2.0 * P * Cu / rho;
  const Vec3 dE = -b * u + (0.5 * b * b + 0.5 * b / rho) * dq + (0.5 * b * (t - q) / (rho * rho)) * u;
  const Vec3 dG = radial.a * eE * (dT * W * u + T * W * dE + T * (P * dW) / rho);
  for (int k = 0; k < 3; ++k) {
    // ∂(û_i û_j)/∂R_k = (P_ik û_j + û_i P_jk)/ρ; ∂/∂x = −∂/∂R.
    const Mat3 duu = (P.col(k) * u.transpose() + u * P.row(k)) / rho;
    out.grad[k] -= dG[k] * u * u.transpose() + G * duu;
  }
}

// Cells [i0, i1] along one axis whose slabs meet [centre − radius, centre + radius].
bool SproutStressField::Impl::axis_range(int axis, double centre, double radius, int& i0,
                                         int& i1) const {
  const double top = lo[axis] + h * n[axis];
  if (centre + radius < lo[axis] || centre - radius > top) return false;
  const double a = std::floor((centre - radius - lo[axis]) / h);
  const double b = std::floor((centre + radius - lo[axis]) / h);
  i0 = static_cast<int>(std::clamp(a, 0.0, static_cast<double>(n[axis] - 1)));
  i1 = static_cast<int>(std::clamp(b, 0.0, static_cast<double>(n[axis] - 1)));
  return true;
}

// Along the row the distance to the cell centres is convex, so α (1 in the exact zone, the C¹
// smoothstep of the distance over the blend shell, 0 beyond) rises and falls once: the row is
// far [x0, e0), blended [e0, m0), exact [m0, m1], blended (m1, e1], far (e1, x1]. The exact sum
// runs once over the sources of [e0, e1] with each cell's α; the aggregates over the rest with
// 1 − α. Same blend as the per-cell form (α·exact + (1 − α)·aggregate, ∇α (exact − aggregate)
// in the gradient), summed per row.
void SproutStressField::Impl::blended_row(const Vec3& x, bool with_gradient, std::size_t row, int x0,
                                          int x1, int t0, int t1, int iy, int iz,
                                          std::uint64_t& pairs, PointSums& sums) const {
  const double open = params.far_field_opening * h;
  const double blend = params.far_field_blend * h;
  thread_local RowBlend wb;
  if (wb.alpha.size() < static_cast<std::size_t>(n[0]) + kLanes)
    for (auto* v : {&wb.alpha, &wb.gx, &wb.gy, &wb.gz}) v->assign(n[0] + kLanes, 0.0);
  PairTerms& terms = sums.terms;
  int e0 = t1 + 1, e1 = t0 - 1, m0 = t1 + 1, m1 = t0 - 1;
  // x minus the cell centre, in scalars: the y and z parts are the row's. (As an Eigen vector
  // built per cell, its halves went through the stack and stalled the loads: 14 % of the loop.)
  const double oy = x[1] - (lo[1] + h * (iy + 0.5)), oz = x[2] - (lo[2] + h * (iz + 0.5));
  const double dyz2 = oy * oy + oz * oz;
  for (int ix = t0; ix <= t1; ++ix) {
    const double ox = x[0] - (lo[0] + h * (ix + 0.5));
    const double d2 = ox * ox + dyz2;
    double alpha = 0, gx = 0, gy = 0, gz = 0;
    if (d2 <= open * open) {
      alpha = 1;
      m0 = std::min(m0, ix), m1 = std::max(m1, ix);
    } else if (d2 < (open + blend) * (open + blend)) {
      const double d = std::sqrt(d2);
      const double sb = (d - open) / blend;
      alpha = 1.0 - sb * sb * (3.0 - 2.0 * sb);
      const double slope = -6.0 * sb * (1.0 - sb) / blend / d;  // dα/dd / d: ∂d/∂x = offset/d
      gx = slope * ox, gy = slope * oy, gz = slope * oz;
    }
    wb.alpha[ix] = alpha, wb.gx[ix] = gx, wb.gy[ix] = gy, wb.gz[ix] = gz;
    if (alpha > 0) e0 = std::min(e0, ix), e1 = std::max(e1, ix);
  }
  auto far_run_cells = [&](int b, int e, bool weighted) {  // cells [b, e) of the row
    if (e <= b) return;
    pairs += nonempty_before[row + e] - nonempty_before[row + b];
    if (!weighted) {
      with_gradient ? far_dispatch<true>(lin, row + b, row + e, x, radial, terms)
                    : far_dispatch<false>(lin, row + b, row + e, x, radial, terms);
    } else {
      with_gradient ? blended_far_dispatch<true>(lin, row + b, row + e, x, radial, wb, row, terms)
                    : blended_far_dispatch<false>(lin, row + b, row + e, x, radial, wb, row, terms);
    }
    sums.settle();
  };
  if (e1 < e0) return far_run_cells(x0, x1 + 1, false);  // the row passes outside the shell
  // The far cells beside the shell go into the shell's weighted runs with α = 0 (weight 1): two
  // runs, or one without an exact zone, instead of four or three, each padded to whole vectors.
  std::fill(wb.alpha.begin() + x0, wb.alpha.begin() + t0, 0.0);
  std::fill(wb.alpha.begin() + t1 + 1, wb.alpha.begin() + x1 + 1, 0.0);
  if (with_gradient)
    for (auto* g : {&wb.gx, &wb.gy, &wb.gz}) {
      std::fill(g->begin() + x0, g->begin() + t0, 0.0);
      std::fill(g->begin() + t1 + 1, g->begin() + x1 + 1, 0.0);
    }
  if (m1 < m0) {
    far_run_cells(x0, x1 + 1, true);
  } else {
    far_run_cells(x0, m0, true);
    far_run_cells(m1 + 1, x1 + 1, true);
  }
  const std::size_t b = cell_start[row + e0], e = cell_start[row + e1 + 1];
  if (b == e) return;
  pairs += e - b;
  spread_weights(wb, b, e, row, e0, e1, with_gradient);
  with_gradient ? weighted_dispatch<true>(src, b, e, x, radial, integer_m, pow_m, wb, terms)
                : weighted_dispatch<false>(src, b, e, x, radial, integer_m, pow_m, wb, terms);
  sums.settle();
}

// The cells' blend weights of cells [e0, e1] copied to each of their sources [b, e).
void SproutStressField::Impl::spread_weights(RowBlend& wb, std::size_t b, std::size_t e,
                                             std::size_t row, int e0, int e1,
                                             bool with_gradient) const {
  const std::size_t lanes = whole_lanes_end(b, e) - b;
  if (wb.sa.size() < lanes + kLanes)  // spread_per_cell's last vector may pass the lanes
    for (auto* v : {&wb.sa, &wb.sgx, &wb.sgy, &wb.sgz}) v->resize(lanes + kLanes);
  const std::size_t* start = cell_start.data() + row;
  spread_per_cell(wb.alpha.data(), start, b, e0, e1, wb.sa.data());
  if (with_gradient) {
    spread_per_cell(wb.gx.data(), start, b, e0, e1, wb.sgx.data());
    spread_per_cell(wb.gy.data(), start, b, e0, e1, wb.sgy.data());
    spread_per_cell(wb.gz.data(), start, b, e0, e1, wb.sgz.data());
  }
  // The lanes past the run count zero whatever their weights; keep them finite.
  for (std::size_t k = e - b; k < lanes; ++k) wb.sa[k] = wb.sgx[k] = wb.sgy[k] = wb.sgz[k] = 0.0;
}

// Rows of cells [x0, x1] × {iy} × {iz} whose cells come within `radius` of x (radius 0: every
// cell of the grid), pruned slab by slab; the slack keeps a cell a rounding away from the
// radius.
template <class Row>
void SproutStressField::Impl::visit_rows(const Vec3& x, double radius, Row&& row) const {
  const bool cut = radius > 0;
  const double big = 1e300;
  const double slack = cut ? 1e-9 * radius : 0.0;
  auto slab_distance = [&](int axis, int i) {
    const double s0 = lo[axis] + h * i, s1 = s0 + h;
    return std::max({0.0, s0 - x[axis], x[axis] - s1});
  };
  int z0, z1;
  if (!axis_range(2, x[2], cut ? radius + slack : big, z0, z1)) return;
  for (int iz = z0; iz <= z1; ++iz) {
    const double dz = slab_distance(2, iz);
    const double ry = cut ? std::sqrt(std::max(0.0, radius * radius - dz * dz)) + slack : big;
    int y0, y1;
    if (!axis_range(1, x[1], ry, y0, y1)) continue;
    for (int iy = y0; iy <= y1; ++iy) {
      const double dy = slab_distance(1, iy);
      const double rx = cut ? std::sqrt(std::max(0.0, radius * radius - dz * dz - dy * dy)) + slack : big;
      int x0, x1;
      if (axis_range(0, x[0], rx, x0, x1)) row(x0, x1, iy, iz);
    }
  }
}

StressSample SproutStressField::Impl::evaluate_point(const Vec3& x, bool with_gradient) const {
  StressSample result;
  if (sources == 0) return result;
  const double open = params.far_field_opening * h;
  const double blend = params.far_field_blend * h;  // width of the transition shell

  PointSums sums{thread_terms(), with_gradient, {}};
  sums.terms.fill = 0;
  Accum acc;
  std::uint64_t pairs = 0;
  auto append = [&](std::size_t b, std::size_t e) {
    pairs += e - b;
    with_gradient ? near<true>(b, e, x, sums.terms) : near<false>(b, e, x, sums.terms);
  };
  auto run = [&](std::size_t b, std::size_t e) {
    if (b == e) return;
    append(b, e);
    sums.settle();
  };
  visit_rows(x, cutoff, [&](int x0, int x1, int iy, int iz) {
    if (!far) {  // one contiguous run of sources for the whole row
      run(cell_start[linear(x0, iy, iz)], cell_start[linear(x1, iy, iz) + 1]);
      return;
    }
    // Along a row the distance to the cell centres is convex, so the cells fall into runs:
    // far, transition, exact, transition, far. Runs are summed in row order.
    const std::size_t row = linear(0, iy, iz);
    auto far_run_cells = [&](int b, int e) {  // cells [b, e) of this row, all far
      if (e <= b) return;
      pairs += nonempty_before[row + e] - nonempty_before[row + b];
      far_cells(row + b, row + e, x, with_gradient, sums, acc);
    };
    // Cells whose centre is within open + blend: |x − c_x| ≤ sqrt((open + blend)² − d_yz²). Everything
    // outside that interval is far, without a per-cell test.
    const double cy = lo[1] + h * (iy + 0.5), cz = lo[2] + h * (iz + 0.5);
    const double dyz2 = (x[1] - cy) * (x[1] - cy) + (x[2] - cz) * (x[2] - cz);
    const double reach2 = (open + blend) * (open + blend) - dyz2;
    int t0 = x1 + 1, t1 = x1;  // empty unless the row comes that close
    if (reach2 > 0) {
      const double reach = std::sqrt(reach2);
      const double f0 = std::floor((x[0] - reach - lo[0]) / h - 0.5);
      const double f1 = std::ceil((x[0] + reach - lo[0]) / h - 0.5);
      t0 = static_cast<int>(std::clamp(f0, static_cast<double>(x0), static_cast<double>(x1 + 1)));
      t1 = static_cast<int>(std::clamp(f1, static_cast<double>(x0 - 1), static_cast<double>(x1)));
      if (t1 < t0) t0 = x1 + 1, t1 = x1;
    }
    if (far_m <= 1) {  // the vectorised aggregates: the whole row in at most three runs
      blended_row(x, with_gradient, row, x0, x1, t0, t1, iy, iz, pairs, sums);
      return;
    }
    far_run_cells(x0, std::min(t0, x1 + 1));
    std::size_t run_begin = 0, run_end = 0;
    for (int ix = t0; ix <= t1; ++ix) {
      const std::size_t c = row + ix;
      const Vec3 offset = x - cell_centre(ix, iy, iz);
      const double d2 = offset.squaredNorm();
      if (d2 >= (open + blend) * (open + blend)) {  // the interval is padded by a cell: still far
        run(run_begin, run_end);
        run_begin = run_end = 0;
        far_run_cells(ix, ix + 1);
        continue;
      }
      if (d2 <= open * open) {  // exact: extend the current run
        if (run_end == run_begin) run_begin = cell_start[c];
        run_end = cell_start[c + 1];
        continue;
      }
      run(run_begin, run_end);
      run_begin = run_end = 0;
      if (cell_start[c] == cell_start[c + 1]) continue;
      ++pairs;
      const double d = std::sqrt(d2);
      // Transition shell [open, open + blend]: α·exact + (1 − α)·aggregate, α a C¹ smoothstep of
      // the distance to the cell centre, so σ_A stays C¹ as x moves across the shell.
      const double s = (d - open) / blend;
      const double alpha = 1.0 - s * s * (3.0 - 2.0 * s);
      const double dalpha = -6.0 * s * (1.0 - s) / blend;  // dα/dd
      NearSums exact;
      Accum e, f;
      const std::size_t from = sums.terms.fill;  // this cell's terms, summed on their own
      append(cell_start[c], cell_start[c + 1]);
      reduce(sums.terms, from, exact, with_gradient);
      e.add(exact, 1.0, with_gradient);
      far_cells(c, c + 1, x, with_gradient, sums, f);  // N/2 ≥ 2: the scalar aggregate, into f
      acc.stress += alpha * e.stress + (1.0 - alpha) * f.stress;
      if (with_gradient) {
        const Vec3 grad_alpha = dalpha * offset / d;
        const Mat3 diff = e.stress - f.stress;
        for (int k = 0; k < 3; ++k)
          acc.grad[k] += alpha * e.grad[k] + (1.0 - alpha) * f.grad[k] + grad_alpha[k] * diff;
      }
    }
    run(run_begin, run_end);
    far_run_cells(std::max(t1 + 1, x0), x1 + 1);
  });
  Accum total;
  total.add(sums.finish(), 1.0, with_gradient);
  result.stress = total.stress + acc.stress;
  if (with_gradient)
    for (int k = 0; k < 3; ++k) result.gradient[k] = total.grad[k] + acc.grad[k];
  result.pairs = pairs;
  return result;
}

// A cluster of neighbouring points (an element's Gauss points) shares its candidate sources:
// every source within r_c + R of the cluster's centre, R the cluster's radius, copied once into
// one contiguous run. Each point then sums that run in whole vectors; the candidates beyond its
// own r_c add exact zeros (the taper is 0 there, and so is its slope). Per point this replaces
// ~20 short row runs, each with its call, padding and pruning, by one long run: the near part of
// the split σ_A, evaluated at every residual, went from ~2 µs to ~1 µs per point
// (docs/active_stress.md, "Clusters of Gauss points").
constexpr std::size_t kClusterPoints = 8;
// Points farther apart than this share of r_c are summed one by one: the shared run would hold
// more candidates than the per-point rows save.
constexpr double kClusterRadiusShare = 0.5;
// The shared run is summed in pieces of this many candidates, so the terms stay in the L1 cache.
constexpr std::size_t kClusterPiece = 256;

void SproutStressField::Impl::evaluate_cluster(const Vec3* x, std::size_t count, bool with_gradient,
                                               StressSample* out) const {
  Vec3 low = x[0], high = x[0];
  for (std::size_t i = 1; i < count; ++i) low = low.cwiseMin(x[i]), high = high.cwiseMax(x[i]);
  const Vec3 centre = 0.5 * (low + high);
  double radius = 0;
  for (std::size_t i = 0; i < count; ++i) radius = std::max(radius, (x[i] - centre).norm());
  if (sources == 0 || radius > kClusterRadiusShare * cutoff) {
    for (std::size_t i = 0; i < count; ++i) out[i] = evaluate_point(x[i], with_gradient);
    return;
  }
  thread_local SourceArrays shared;
  std::size_t m = 0;
  visit_rows(centre, cutoff + radius, [&](int x0, int x1, int iy, int iz) {
    const std::size_t b = cell_start[linear(x0, iy, iz)], e = cell_start[linear(x1, iy, iz) + 1];
    for (auto field : kSourceFields) {
      std::vector<double>& to = shared.*field;
      if (to.size() < m + (e - b) + kLanes) to.resize(2 * (m + (e - b)) + kLanes);
      std::copy((src.*field).begin() + b, (src.*field).begin() + e, to.begin() + m);
    }
    m += e - b;
  });
  // The lanes past the run read these: finite, and counted as zeros by the kernel.
  for (auto field : kSourceFields) {
    std::vector<double>& to = shared.*field;
    if (to.size() < m + kLanes) to.resize(m + kLanes);
    std::fill(to.begin() + m, to.begin() + m + kLanes, 0.0);
  }
  for (std::size_t i = 0; i < count; ++i) {
    PointSums sums{thread_terms(), with_gradient, {}};
    sums.terms.fill = 0;
    for (std::size_t b = 0; b < m; b += kClusterPiece) {
      const std::size_t e = std::min(m, b + kClusterPiece);
      with_gradient ? near_dispatch<true>(shared, b, e, x[i], radial, integer_m, pow_m, sums.terms)
                    : near_dispatch<false>(shared, b, e, x[i], radial, integer_m, pow_m, sums.terms);
      sums.settle();
    }
    Accum total;
    total.add(sums.finish(), 1.0, with_gradient);
    out[i] = StressSample{};
    out[i].stress = total.stress;
    if (with_gradient) out[i].gradient = total.grad;
    out[i].pairs = m;
  }
}

SproutStressField::SproutStressField(const std::vector<Sprout>& sprouts,
                                     const SproutStressParameters& parameters)
    : impl_(std::make_unique<Impl>()) {
  impl_->params = parameters;
  impl_->build(sprouts);
}

SproutStressField::~SproutStressField() = default;
SproutStressField::SproutStressField(SproutStressField&&) noexcept = default;
SproutStressField& SproutStressField::operator=(SproutStressField&&) noexcept = default;

StressSample SproutStressField::evaluate(const Vec3& x, bool with_gradient) const {
  require(finite(x), "evaluation point is not finite");
  return impl_->evaluate_point(x, with_gradient);
}

void SproutStressField::evaluate(const std::vector<Vec3>& points, bool with_gradient,
                                 std::vector<StressSample>& out) const {
  for (std::size_t i = 0; i < points.size(); ++i)
    require(finite(points[i]), "evaluation point " + std::to_string(i) + " is not finite");
  out.resize(points.size());
  const long count = static_cast<long>(points.size());
  const Impl& impl = *impl_;
  // Each point's sum runs in a fixed order inside one thread, and the clusters are fixed runs of
  // the points: results do not depend on threads.
  if (impl.clusters()) {
    const long k = static_cast<long>(kClusterPoints), clusters = (count + k - 1) / k;
#pragma omp parallel for schedule(dynamic, 2)
    for (long c = 0; c < clusters; ++c)
      impl.evaluate_cluster(points.data() + c * k, static_cast<std::size_t>(std::min(k, count - c * k)),
                            with_gradient, out.data() + c * k);
    return;
  }
#pragma omp parallel for schedule(dynamic, 16)
  for (long i = 0; i < count; ++i) out[i] = impl.evaluate_point(points[i], with_gradient);
}

std::size_t SproutStressField::source_count() const { return impl_->sources; }
double SproutStressField::cell_size() const { return impl_->h; }
bool SproutStressField::far_field_active() const { return impl_->far; }

double active_stress_ramp(double t_days, const std::array<double, 4>& r) {
  if (!(std::isfinite(r[3]) && r[3] != 0.0))
    throw std::invalid_argument("active_stress_ramp: the width r3 must be finite and non-zero");
  return r[0] + r[1] / (1.0 + std::exp(-(t_days - r[2]) / r[3]));
}

}  // namespace angio::mechanics
