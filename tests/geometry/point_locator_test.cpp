// Point location on distorted and deformed hex8 meshes: every inside point is found at the right
// natural coordinates, every outside point is not, and linear fields interpolate exactly.
#include "geometry/point_locator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace angio::geometry {
namespace {

// A box mesh whose interior nodes are moved by up to 25% of a cell: non-affine elements, but the
// outer boundary stays the box (so "outside" has a closed form).
HexMesh distorted_box(std::mt19937_64& rng) {
  HexMesh m = make_box_mesh(Vec3(0, 0, 0), Vec3(400, 300, 200), {4, 3, 2});
  std::uniform_real_distribution<double> u(-25, 25);
  for (auto& x : m.nodes) {
    const bool interior = x(0) > 0 && x(0) < 400 && x(1) > 0 && x(1) < 300 && x(2) > 0 && x(2) < 200;
    if (interior) x += Vec3(u(rng), u(rng), u(rng));
  }
  validate(m);
  return m;
}

Mat3 test_deformation() {
  Mat3 f;
  f << 1.2, 0.1, -0.05, 0.05, 0.85, 0.1, 0.0, -0.08, 1.1;
  return f;
}

// Homogeneous F on every node plus a non-affine wobble of the interior nodes.
std::vector<double> deformed_displacement(const HexMesh& m, std::mt19937_64& rng) {
  const Mat3 f = test_deformation();
  std::uniform_real_distribution<double> u(-10, 10);
  std::vector<double> d(3 * m.node_count());
  for (std::size_t j = 0; j < m.node_count(); ++j) {
    const Vec3& x = m.nodes[j];
    const bool interior = x(0) > 0 && x(0) < 400 && x(1) > 0 && x(1) < 300 && x(2) > 0 && x(2) < 200;
    Vec3 uj = (f - Mat3::Identity()) * x;
    if (interior) uj += Vec3(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) d[3 * j + k] = uj(k);
  }
  return d;
}

void check_inside_points_found(const PointLocator& loc, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const auto ne = loc.mesh().element_count();
  for (int i = 0; i < 4000; ++i) {
    const auto e = std::uint32_t(rng() % ne);
    // Include points on faces, edges and corners.
    Vec3 xi(u(rng), u(rng), u(rng));
    if (i % 4 == 1) xi(i % 3) = 1;
    if (i % 8 == 3) xi = Vec3(-1, 1, -1);
    const Vec3 x = loc.position(e, xi);
    const auto found = loc.locate(x);
    ASSERT_TRUE(found) << "point " << i << " inside element " << e << " not found";
    EXPECT_LE(found->xi.cwiseAbs().maxCoeff(), 1 + 1e-9);
    EXPECT_LT((loc.position(found->element, found->xi) - x).norm(), 1e-9);
    if (xi.cwiseAbs().maxCoeff() < 0.999) {  // strictly inside: the very element and ξ
      EXPECT_EQ(found->element, e);
      EXPECT_LT((found->xi - xi).norm(), 1e-10);
    }
  }
}

void check_linear_field_exact(const PointLocator& loc, const std::vector<double>& disp, std::mt19937_64& rng) {
  const HexMesh& m = loc.mesh();
  const Vec3 g(0.3, -1.7, 2.2);
  const double c = 5.0;
  std::vector<double> f(m.node_count());
  for (std::size_t j = 0; j < m.node_count(); ++j)
    f[j] = c + g.dot(m.nodes[j] + Vec3(disp[3 * j], disp[3 * j + 1], disp[3 * j + 2]));
  const Vec3 lo = loc.lower(), hi = loc.upper();
  std::uniform_real_distribution<double> u(0, 1);
  int found_count = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec3 x = lo + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo);
    const auto p = loc.locate(x);
    if (!p) continue;
    ++found_count;
    const Hex8Shape n = hex8_shape(p->xi);
    double v = 0;
    for (int a = 0; a < 8; ++a) v += n(a) * f[m.elements[p->element][a]];
    EXPECT_NEAR(v, c + g.dot(x), 1e-9 * (1 + std::abs(c + g.dot(x))));
  }
  EXPECT_GT(found_count, 1000);
}

TEST(PointLocator, BoxMeshNaturalCoordinatesAreExact) {
  const HexMesh m = make_box_mesh(Vec3(0, 0, 0), Vec3(10250, 2750, 1500), {28, 7, 4});
  const PointLocator loc(m);
  const auto p = loc.locate(Vec3(10250.0 / 56, 2750.0 / 14, 1500.0 / 8));  // centre of element 0
  ASSERT_TRUE(p);
  EXPECT_EQ(p->element, 0u);
  EXPECT_LT(p->xi.norm(), 1e-12);
  EXPECT_TRUE(loc.locate(Vec3(10250, 2750, 1500)));  // the symmetry corner
  EXPECT_FALSE(loc.locate(Vec3(10250 + 1e-3, 100, 100)));
  EXPECT_FALSE(loc.locate(Vec3(-1e-3, 100, 100)));
  EXPECT_FALSE(loc.locate(Vec3(std::nan(""), 0, 0)));
}

TEST(PointLocator, DistortedMeshFindsEveryInsidePointAndLinearFieldsExactly) {
  std::mt19937_64 rng(7);
  const HexMesh m = distorted_box(rng);
  const PointLocator loc(m);
  check_inside_points_found(loc, rng);
  check_linear_field_exact(loc, std::vector<double>(3 * m.node_count(), 0.0), rng);
}

TEST(PointLocator, DeformedMeshFindsEveryInsidePointAndLinearFieldsExactly) {
  std::mt19937_64 rng(11);
  const HexMesh m = distorted_box(rng);
  const auto disp = deformed_displacement(m, rng);
  PointLocator loc(m);
  loc.update(disp);
  check_inside_points_found(loc, rng);
  check_linear_field_exact(loc, disp, rng);
}

TEST(PointLocator, NewtonFromAStartGuessAgreesWithTheColdStart) {
  // A segment walk starts each solve from the last answer; the answer must not depend on it.
  std::mt19937_64 rng(5);
  const HexMesh m = distorted_box(rng);
  const auto disp = deformed_displacement(m, rng);
  const PointLocator loc(m, disp);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 500; ++i) {
    const auto e = std::uint32_t(rng() % m.element_count());
    const Vec3 xi(u(rng), u(rng), u(rng));
    const Vec3 x = loc.position(e, xi);  // by the shape functions: independent of the Newton map
    const auto cold = loc.natural_coordinates(e, x);
    const auto warm = loc.natural_coordinates(e, x, xi + 0.3 * Vec3(u(rng), u(rng), u(rng)));
    ASSERT_TRUE(cold && warm) << "point " << i;
    EXPECT_LT((*cold - xi).norm(), 1e-11);
    EXPECT_LT((*warm - xi).norm(), 1e-11);
    // A start Newton cannot work from (here not even finite) is retried from the centre.
    const auto rescued = loc.natural_coordinates(e, x, Vec3::Constant(std::nan("")));
    ASSERT_TRUE(rescued) << "point " << i;
    EXPECT_LT((*rescued - xi).norm(), 1e-11);
  }
}

TEST(PointLocator, OutsidePointsAreNotFound) {
  std::mt19937_64 rng(13);
  const HexMesh m = distorted_box(rng);
  const auto disp = deformed_displacement(m, rng);
  const PointLocator ref(m), cur(m, disp);
  const Mat3 f = test_deformation();
  std::uniform_real_distribution<double> u(-100, 500);
  int outside = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 x(u(rng), u(rng) * 0.75, u(rng) * 0.5);
    // Distance to the box [0,400]x[0,300]x[0,200] in the reference configuration.
    const Vec3 d = (Vec3(0, 0, 0) - x).cwiseMax(x - Vec3(400, 300, 200)).cwiseMax(0);
    const bool out = d.norm() > 1e-6;
    const bool in = (x.array() > 1e-6).all() && (x.array() < Vec3(400, 300, 200).array() - 1e-6).all();
    if (out) {
      ++outside;
      EXPECT_FALSE(ref.locate(x)) << x.transpose();
      EXPECT_FALSE(cur.locate(f * x)) << x.transpose();  // the boundary moved affinely
    } else if (in) {
      EXPECT_TRUE(ref.locate(x)) << x.transpose();
      EXPECT_TRUE(cur.locate(f * x)) << x.transpose();
    }
  }
  EXPECT_GT(outside, 5000);
}

TEST(PointLocator, RejectsWrongDisplacementSize) {
  const HexMesh m = make_box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1), {1, 1, 1});
  PointLocator loc(m);
  EXPECT_THROW(loc.update(std::vector<double>(5, 0.0)), std::invalid_argument);
}

}  // namespace
}  // namespace angio::geometry
