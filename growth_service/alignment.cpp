#include "growth_service/alignment.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace angio::growth {

namespace {
int bin_count(double w) {
  if (!(w > 0) || !(w <= 90)) throw std::invalid_argument("alignment: bin width must be in (0, 90] degrees");
  return std::max(1, int(std::ceil(90 / w - 1e-9)));
}

// Parameter range of p + t d inside the box (slab clipping); empty when t0 >= t1.
std::array<double, 2> clip(const Vec3& p, const Vec3& d, const Vec3& lo, const Vec3& hi) {
  double t0 = 0, t1 = 1;
  for (int k = 0; k < 3; ++k) {
    if (d(k) == 0) {
      if (p(k) < lo(k) || p(k) > hi(k)) return {1, 0};
      continue;
    }
    double a = (lo(k) - p(k)) / d(k), b = (hi(k) - p(k)) / d(k);
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return {t0, t1};
}
}  // namespace

double angle_to_x_deg(const Vec3& d) {
  const double n = d.norm();
  if (!(n > 0)) return 0;
  return std::acos(std::clamp(std::abs(d(0)) / n, 0.0, 1.0)) * 180 / std::numbers::pi;
}

std::vector<double> alignment_histogram(const std::vector<Vec3>& points,
                                        const std::vector<std::array<std::uint32_t, 2>>& segments,
                                        const Vec3& lo, const Vec3& hi, double w) {
  const int bins = bin_count(w);
  std::vector<double> h(bins, 0.0);
  double total = 0;
  for (const auto& s : segments) {
    const Vec3 p = points[s[0]], d = points[s[1]] - points[s[0]];
    const auto [t0, t1] = clip(p, d, lo, hi);
    if (!(t1 > t0)) continue;
    const double len = (t1 - t0) * d.norm();
    const int b = std::min(bins - 1, int(angle_to_x_deg(d) / w));
    h[b] += len;
    total += len;
  }
  if (total > 0)
    for (double& v : h) v /= total;
  return h;
}

std::vector<double> isotropic_alignment(double w) {
  const int bins = bin_count(w);
  std::vector<double> h(bins);
  for (int b = 0; b < bins; ++b) {
    const double a = b * w * std::numbers::pi / 180, c = std::min(90.0, (b + 1) * w) * std::numbers::pi / 180;
    h[b] = std::cos(a) - std::cos(c);
  }
  return h;
}

}  // namespace angio::growth
