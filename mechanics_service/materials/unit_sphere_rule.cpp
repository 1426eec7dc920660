#include "mechanics_service/materials/unit_sphere_rule.hpp"

#include "model/unit_sphere_sizes.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace angio::mechanics {

using Eigen::Vector3d;

void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  if (n < 1) throw std::invalid_argument("gauss_legendre: n must be >= 1");
  nodes.assign(n, 0.0);
  weights.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    // Newton on P_n from the Chebyshev-like first guess; converges in a handful of steps.
    double x = -std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double dp = 1;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1) p0 = 1, p1 = x;
      dp = n * (x * p1 - p0) / (x * x - 1);
      const double step = p1 / dp;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    nodes[i] = x;
    weights[i] = 2 / ((1 - x * x) * dp * dp);
  }
}

void UnitSphereRule::fold(const std::vector<Vector3d>& pts, const std::vector<double>& w) {
  // Keep the upper hemisphere (ties broken by y then x); the rule is checked to be symmetric.
  for (std::size_t q = 0; q < pts.size(); ++q) {
    const Vector3d& n = pts[q];
    const double eps = 1e-12;
    const bool upper = n.z() > eps || (std::abs(n.z()) <= eps && (n.y() > eps ||
                                                                 (std::abs(n.y()) <= eps && n.x() > 0)));
    if (upper) {
      directions_.push_back(n);
      weights_.push_back(2 * w[q]);
    }
  }
  if (2 * directions_.size() != pts.size())
    throw std::logic_error("UnitSphereRule: rule is not antipodally symmetric");
}

UnitSphereRule UnitSphereRule::icosahedral(int k) {
  if (k < 1) throw std::invalid_argument("UnitSphereRule::icosahedral: subdivisions must be >= 1");
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vector3d> v;
  for (int s1 : {-1, 1})
    for (int s2 : {-1, 1}) {
      v.emplace_back(0, s1, s2 * g);
      v.emplace_back(s1, s2 * g, 0);
      v.emplace_back(s2 * g, 0, s1);
    }
  std::vector<std::array<int, 3>> faces;
  auto adjacent = [&](int a, int b) { return std::abs((v[a] - v[b]).squaredNorm() - 4) < 1e-9; };
  for (int a = 0; a < 12; ++a)
    for (int b = a + 1; b < 12; ++b)
      for (int c = b + 1; c < 12; ++c)
        if (adjacent(a, b) && adjacent(b, c) && adjacent(a, c)) faces.push_back({a, b, c});
  std::vector<Vector3d> pts;
  std::vector<double> w;
  auto add = [&](const Vector3d& p, const Vector3d& q, const Vector3d& r) {
    const Vector3d a = p.normalized(), b = q.normalized(), c = r.normalized();
    // Van Oosterom–Strackee: the exact solid angle of the spherical triangle.
    const double area = 2 * std::atan2(std::abs(a.dot(b.cross(c))), 1 + a.dot(b) + b.dot(c) + c.dot(a));
    pts.push_back((a + b + c).normalized());
    w.push_back(area);
  };
  for (const auto& f : faces) {
    const Vector3d A = v[f[0]], B = v[f[1]], C = v[f[2]];
    auto at = [&](int i, int j) { return Vector3d(A + (B - A) * i / double(k) + (C - A) * j / double(k)); };
    for (int i = 0; i < k; ++i)
      for (int j = 0; i + j < k; ++j) {
        add(at(i, j), at(i + 1, j), at(i, j + 1));
        if (i + j <= k - 2) add(at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
      }
  }
  UnitSphereRule r;
  r.fold(pts, w);
  return r;
}

UnitSphereRule UnitSphereRule::mirrored_icosahedral(int k) {
  const UnitSphereRule one = icosahedral(k);
  UnitSphereRule r;
  for (std::size_t q = 0; q < one.directions_.size(); ++q) {
    const Vector3d& n = one.directions_[q];
    for (const Vector3d& d : {n, Vector3d(n.y(), n.x(), n.z())}) {
      r.directions_.push_back(d);
      r.weights_.push_back(0.5 * one.weights_[q]);
    }
  }
  return r;
}

UnitSphereRule UnitSphereRule::gauss_product(int m) {
  if (m < 1) throw std::invalid_argument("UnitSphereRule::gauss_product: polar points must be >= 1");
  std::vector<double> z, wz;
  gauss_legendre(m, z, wz);
  std::vector<Vector3d> pts;
  std::vector<double> w;
  const int nphi = 2 * m;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < nphi; ++j) {
      const double phi = 2 * std::numbers::pi * (j + 0.5) / nphi;
      const double s = std::sqrt(std::max(0.0, 1 - z[i] * z[i]));
      pts.emplace_back(s * std::cos(phi), s * std::sin(phi), z[i]);
      w.push_back(wz[i] * 2 * std::numbers::pi / nphi);
    }
  UnitSphereRule r;
  r.fold(pts, w);
  return r;
}

UnitSphereRule UnitSphereRule::with_size(std::size_t n) {
  if (const int k = model::icosahedral_refinement(n)) return icosahedral(k);
  if (const int k = model::mirrored_icosahedral_refinement(n)) return mirrored_icosahedral(k);
  if (const int m = model::gauss_product_order(n)) return gauss_product(m);
  throw std::invalid_argument("unit-sphere rule: " + std::to_string(n) + " points: " + model::kUnitSphereRuleSizes);
}

}  // namespace angio::mechanics
