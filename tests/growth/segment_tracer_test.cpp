// The segment tracer on a deformed mesh whose elements are not affine: every piece must end on a
// face of its element, as the bisection's contract says (inside at its end, outside a few
// tolerances further on), the pieces must tile the segment, and each piece's midpoint must lie in
// its element by an independent point location. The tracer narrows the bisection to a bracket
// around an estimated exit (growth.md, "The bisection's bracket"); a bracket placed wrongly
// would end pieces off the faces.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/hex_mesh.hpp"
#include "geometry/point_locator.hpp"
#include "growth_service/segment_tracer.hpp"

using namespace angio;
using geometry::Vec3;

TEST(SegmentTracer, PiecesEndOnTheFacesOfNonAffineElements) {
  const geometry::HexMesh mesh = geometry::make_box_mesh(Vec3::Zero(), Vec3(1200, 900, 600), {4, 3, 2});
  // A smooth, strongly non-affine displacement (bilinear terms of 5–10 % of the element size).
  std::vector<double> u(3 * mesh.node_count());
  for (std::size_t n = 0; n < mesh.node_count(); ++n) {
    const Vec3& x = mesh.nodes[n];
    u[3 * n] = 2e-4 * x(1) * x(2) / 10;
    u[3 * n + 1] = 60 * std::sin(x(0) / 400) * std::cos(x(2) / 300);
    u[3 * n + 2] = 1e-4 * x(0) * x(1) / 10;
  }
  const geometry::PointLocator locator(mesh, u);
  const growth::SegmentTracer tracer(locator, growth::classify_faces(mesh, {}));
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> uniform(0, 1);
  auto random_point = [&] {  // inside the deformed mesh: the image of a reference point
    const auto loc = geometry::PointLocator(mesh).locate(
        Vec3(1200 * (0.05 + 0.9 * uniform(rng)), 900 * (0.05 + 0.9 * uniform(rng)), 600 * (0.05 + 0.9 * uniform(rng))));
    return geometry::hex8_map(locator.element_coordinates(loc->element), loc->xi);
  };
  int crossings = 0;
  for (int k = 0; k < 200; ++k) {
    const Vec3 p = random_point(), q = random_point();
    const auto start = locator.locate(p);
    ASSERT_TRUE(start);
    const growth::TraceResult r = tracer.trace(p, *start, q);
    const Vec3 v = q - p;
    const double tol = 1e-11 / v.norm();
    ASSERT_FALSE(r.pieces.empty());
    EXPECT_EQ(r.pieces.front().t0, 0.0);
    ASSERT_FALSE(r.exits) << k;  // both ends are in the mesh, which this deformation keeps convex
    EXPECT_EQ(r.pieces.back().t1, 1.0) << k;
    for (std::size_t i = 0; i < r.pieces.size(); ++i) {
      const auto& piece = r.pieces[i];
      const auto mid = locator.natural_coordinates(piece.element, p + 0.5 * (piece.t0 + piece.t1) * v);
      ASSERT_TRUE(mid) << k;
      EXPECT_LE(mid->cwiseAbs().maxCoeff(), 1 + 1e-9) << "segment " << k << " piece " << i;
      if (i + 1 == r.pieces.size()) continue;
      ++crossings;
      EXPECT_EQ(r.pieces[i + 1].t0, piece.t1);
      const auto end = locator.natural_coordinates(piece.element, p + piece.t1 * v);
      const auto beyond = locator.natural_coordinates(piece.element, p + (piece.t1 + 4 * tol) * v);
      ASSERT_TRUE(end && beyond) << k;
      // 1e-12 (about 15 tolerances along the segment here): this Newton solve starts from ξ = 0,
      // the tracer's from its last answer, and each stops at a residual of 1e-13 of the size.
      EXPECT_LE(end->cwiseAbs().maxCoeff(), 1 + 1e-12) << "segment " << k << " piece " << i;
      EXPECT_GT(beyond->cwiseAbs().maxCoeff(), 1) << "segment " << k << " piece " << i;
    }
  }
  EXPECT_GT(crossings, 300);  // the segments do cross many faces
}
