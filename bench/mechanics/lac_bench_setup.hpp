#pragma once
// The gel the mechanics benchmarks share: the LAC 1/8 model (x_min clamped, symmetry at the max
// faces, the sprout images in them) and sprouts uniform in it with random directions (seeded).
#include <random>
#include <vector>

#include "mechanics_service/backend/mechanics_backend.hpp"

namespace angio::mechanics::bench {

inline MechanicsSetup lac(std::array<int, 3> n) {
  MechanicsSetup s;
  s.mesh = angio::geometry::make_box_mesh({0, 0, 0}, {10250, 2750, 1500}, n);
  s.faces = {{"x_max", FaceConstraint::symmetry}, {"y_max", FaceConstraint::symmetry},
             {"z_max", FaceConstraint::symmetry}, {"x_min", FaceConstraint::fixed}};
  s.mirror_planes = {{0, 10250}, {1, 2750}, {2, 1500}};
  return s;
}

inline std::vector<Sprout> sprouts(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g;
  std::vector<Sprout> s(n);
  for (auto& sp : s) {
    sp.position = Vec3(10250 * u(rng), 2750 * u(rng), 1500 * u(rng));
    sp.direction = Vec3(g(rng), g(rng), g(rng)).normalized();
  }
  return s;
}

}  // namespace angio::mechanics::bench
