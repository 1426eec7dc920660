// Probes against closed forms: under an affine displacement u = G X (which the hex8 interpolant
// reproduces exactly, so the tolerances are roundoff), a displacement probe reads G X anywhere,
// a strain probe along d reads dᵀ G d, a distance probe |(I + G)(X_b − X_a)|; a face set reads
// its nodes' mean. The box's default probes are the contraction of model.md §1, bit for bit.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/probes.hpp"

using namespace angio::geometry;

namespace {

// A box with its nodes moved off the grid (a non-affine element map), so the hex8 interpolant
// is tested, not only its corner values.
HexMesh skewed_box() {
  HexMesh m = make_box_mesh({0, 0, 0}, {3, 2, 1}, {3, 2, 2});
  for (auto& x : m.nodes) x += Vec3(0.1 * std::sin(3 * x(1) + x(2)), 0.05 * x(0) * x(2), 0.02 * x(0) * x(1));
  return m;
}

const Mat3 kG = (Mat3() << 0.01, -0.02, 0.005, 0.003, -0.015, 0.0, 0.007, 0.002, 0.02).finished();

std::vector<double> affine(const HexMesh& m, const Mat3& g) {
  std::vector<double> u;
  for (const Vec3& x : m.nodes) {
    const Vec3 v = g * x;
    u.insert(u.end(), {v(0), v(1), v(2)});
  }
  return u;
}

}  // namespace

TEST(Probes, ReadAnAffineFieldExactlyAnywhere) {
  const HexMesh m = skewed_box();
  const Vec3 a(1.3, 0.7, 0.45), b(2.6, 1.55, 0.2), d = Vec3(1, 2, -0.5).normalized();
  const ProbeSet probes(m, {{"p", ProbeKind::Displacement, {a, ""}, {}, {}},
                            {"gap", ProbeKind::Distance, {a, ""}, {b, ""}, {}},
                            {"s", ProbeKind::Strain, {a, ""}, {b, ""}, d},
                            {"c", ProbeKind::Contraction, {a, ""}, {b, ""}, {}}});
  ASSERT_EQ(probes.columns().size(), 6u);
  EXPECT_EQ(probes.columns()[0].name, "p_ux");
  EXPECT_EQ(probes.columns()[3].name, "gap");
  EXPECT_EQ(probes.columns()[3].unit, "µm");
  EXPECT_EQ(probes.columns()[4].unit, "1");
  const auto v = probes.evaluate(affine(m, kG));
  const Vec3 ua = kG * a, ab = b - a;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(v[i], ua(i), 1e-14);
  EXPECT_NEAR(v[3], ((Mat3::Identity() + kG) * ab).norm(), 1e-14);
  EXPECT_NEAR(v[4], (kG * ab).dot(d) / ab.dot(d), 1e-14);
  const Vec3 e = ab.normalized();
  EXPECT_NEAR(v[5], -e.dot(kG * e), 1e-14);  // contraction along the line a → b: −eᵀ G e
}

TEST(Probes, AFaceSetReadsTheMeanOfItsNodes) {
  const HexMesh m = make_box_mesh({0, 0, 0}, {3, 2, 1}, {3, 2, 2});
  const ProbeSet probes(m, {{"top", ProbeKind::Displacement, {Vec3::Zero(), "z_max"}, {}, {}},
                            {"height", ProbeKind::Strain, {Vec3::Zero(), "z_min"}, {Vec3::Zero(), "z_max"}, {}}});
  std::vector<double> u(3 * m.node_count(), 0.0);
  for (std::size_t n = 0; n < m.node_count(); ++n) u[3 * n + 2] = 0.1 * m.nodes[n](2) + 0.01 * m.nodes[n](0);
  const auto v = probes.evaluate(u);
  EXPECT_NEAR(v[2], 0.1 + 0.01 * 1.5, 1e-15);  // the mean x of the top face is 1.5
  EXPECT_NEAR(v[3], 0.1, 1e-15);               // Δu_z / Δz between the faces' centroids
}

TEST(Probes, TheBoxProbesAreTheContractionOfTheCorners) {
  const HexMesh m = make_box_mesh({0, 0, 0}, {10250, 2750, 1500}, {28, 7, 4});
  const auto specs = box_probes(m);
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[1].name, "eyy");
  // Any field: the probe divides the corner node's u by the box's edge, as the paper's ε does.
  std::vector<double> u(3 * m.node_count());
  for (std::size_t i = 0; i < u.size(); ++i) u[i] = std::sin(0.37 * double(i)) * 17.0;
  const std::size_t nx = 29, ny = 8, corner = nx * ny * 5 - 1;  // (x_max, y_max, z_max)
  for (int a = 0; a < 3; ++a) u[3 * corner + a] = 0;          // on all three symmetry planes
  const std::size_t bx = corner - 28, by = corner - 7 * nx, bz = corner - 4 * nx * ny;
  const auto c = box_contraction(m, u);
  EXPECT_EQ(c[0], u[3 * bx] / 10250.0);
  EXPECT_EQ(c[1], u[3 * by + 1] / 2750.0);
  EXPECT_EQ(c[2], u[3 * bz + 2] / 1500.0);
  EXPECT_FALSE(std::signbit(box_contraction(m, std::vector<double>(u.size(), 0.0))[0]));  // 0, not −0
}

TEST(Probes, RefusalsNameTheProbeAndTheReason) {
  const HexMesh m = make_box_mesh({0, 0, 0}, {3, 2, 1}, {3, 2, 2});
  auto refusal = [&](std::vector<ProbeSpec> specs) -> std::pair<std::string, std::string> {
    try {
      ProbeSet(m, std::move(specs));
    } catch (const ProbeError& e) {
      return {e.probe, e.what()};
    }
    return {"", "accepted"};
  };
  const ProbeSpec inside{"ok", ProbeKind::Displacement, {Vec3(1, 1, 0.5), ""}, {}, {}};
  auto r = refusal({inside, {"far", ProbeKind::Displacement, {Vec3(4, 1, 0.5), ""}, {}, {}}});
  EXPECT_EQ(r.first, "far");
  EXPECT_EQ(r.second, "the point (4, 1, 0.5) is outside the mesh");
  r = refusal({{"rim", ProbeKind::Displacement, {Vec3::Zero(), "rim"}, {}, {}}});
  EXPECT_EQ(r.second, "the mesh has no face set or node set 'rim'");
  r = refusal({{"same", ProbeKind::Strain, {Vec3(1, 1, 0.5), ""}, {Vec3(1, 1, 0.5), ""}, {}}});
  EXPECT_NE(r.second.find("the direction is zero"), std::string::npos) << r.second;
  r = refusal({{"across", ProbeKind::Strain, {Vec3(1, 1, 0.5), ""}, {Vec3(2, 1, 0.5), ""}, Vec3(0, 1, 0)}});
  EXPECT_NE(r.second.find("do not differ along the direction"), std::string::npos) << r.second;
  r = refusal({inside, inside});
  EXPECT_EQ(r.second, "the name is used twice");
  EXPECT_THROW(ProbeSet(m, {inside}).evaluate({1.0, 2.0}), std::invalid_argument);
}
