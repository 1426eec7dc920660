#pragma once
// Test truth for the active stress: Eq. (8) summed directly over every sprout and its mirror
// images (Eq. 9 as true reflections), written from model.md §4 independently of the
// SproutStressField. The gradient is a central difference (h = 1e-3 µm), accurate to ~1e-9
// relative at the distances the tests use.
#include <cmath>

#include "mechanics_service/fe/active_stress_source.hpp"

namespace angio::mechanics::testing {

inline std::vector<Sprout> with_images(const std::vector<Sprout>& sprouts, const std::vector<MirrorPlane>& planes) {
  std::vector<Sprout> all;
  const int k = int(planes.size());
  for (const auto& s : sprouts)
    for (int mask = 0; mask < (1 << k); ++mask) {
      Sprout m = s;
      for (int p = 0; p < k; ++p)
        if (mask & (1 << p)) {
          const int a = planes[p].axis;
          const Vec3 n = a >= 0 ? Vec3::Unit(a) : planes[p].normal;  // a tilted plane: x − 2 (n·x − c) n
          m.position -= 2 * (n.dot(m.position) - planes[p].coordinate) * n;
          m.direction -= 2 * n.dot(m.direction) * n;
        }
      all.push_back(m);
    }
  return all;
}

inline Mat3 eq8_stress(const std::vector<Sprout>& sources, const SproutStressParameters& p, const Vec3& x) {
  Mat3 s = Mat3::Zero();
  for (const auto& src : sources) {
    const Vec3 r = src.position - x;
    const double d = r.norm();
    if (p.cutoff_radius > 0 && d > p.cutoff_radius) continue;
    const Vec3 rh = r / d;
    const double half_cos2 = 0.5 * (1 + src.direction.normalized().dot(rh));  // cos²(ψ/2)
    s += p.magnitude * std::exp(-p.decay * d) * std::pow(half_cos2, 0.5 * p.angular_exponent) * rh * rh.transpose();
  }
  return s;
}

class DirectSumSource final : public ActiveStressSource {
 public:
  DirectSumSource(const std::vector<Sprout>& s, const SproutStressParameters& p)
      : sources_(with_images(s, p.mirror_planes)), p_(p) {}
  void evaluate(const std::vector<Vec3>& points, bool with_gradient, std::vector<StressSample>& out) const override {
    out.assign(points.size(), StressSample{});
    for (std::size_t i = 0; i < points.size(); ++i) {
      out[i].stress = eq8_stress(sources_, p_, points[i]);
      out[i].pairs = sources_.size();
      if (!with_gradient) continue;
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-3;
        Vec3 a = points[i], b = points[i];
        a(k) += h;
        b(k) -= h;
        out[i].gradient[k] = (eq8_stress(sources_, p_, a) - eq8_stress(sources_, p_, b)) / (2 * h);
      }
    }
  }

 private:
  std::vector<Sprout> sources_;
  SproutStressParameters p_;
};

inline ActiveStressFactory direct_sum_factory() {
  return [](const std::vector<Sprout>& s, const SproutStressParameters& p) -> std::unique_ptr<ActiveStressSource> {
    return std::make_unique<DirectSumSource>(s, p);
  };
}

}  // namespace angio::mechanics::testing
