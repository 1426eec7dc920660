#pragma once
// The benchmarks' scaling fits: the least-squares slope p of log t against log n, t ∝ n^p.
#include <cmath>
#include <utility>
#include <vector>

namespace angio::bench {

inline double fitted_exponent(const std::vector<std::pair<double, double>>& nt) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [n, t] : nt) {
    const double x = std::log(n), y = std::log(t);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double k = double(nt.size());
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

}  // namespace angio::bench
