// Coupling updates from a prescribed homogeneous deformation F (Eqs. 21-23, φ), the alignment
// histogram against the isotropic expectation, the anastomosis index against brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <cstdio>
#include <random>

#include "growth_service/alignment.hpp"
#include "growth_service/growth_model.hpp"
#include "growth_service/segment_index.hpp"
#include "growth_test_util.hpp"

namespace angio::growth {
namespace {

Mat3 homogeneous_f() {
  Mat3 f;
  f << 1.1, 0.05, 0.0, 0.0, 0.9, 0.02, 0.03, 0.0, 0.95;
  return f;
}

Kinematics homogeneous_kinematics(const geometry::HexMesh& mesh, const Mat3& f, const Mat3& f_previous) {
  Kinematics k;
  const std::size_t nn = mesh.node_count();
  for (std::size_t j = 0; j < nn; ++j) {
    const Vec3 x = mesh.nodes[j];
    const Vec3 u = (f - Mat3::Identity()) * x, du = (f - f_previous) * x;
    for (int d = 0; d < 3; ++d) {
      k.displacement.push_back(u(d));
      k.displacement_increment.push_back(du(d));
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) k.deformation_gradient.push_back(f(r, c));
    k.jacobian.push_back(f.determinant());
  }
  return k;
}

// Length of [a, b] inside the axis-aligned box [lo, hi]: slab clipping (independent of the model).
double clipped_fraction(const Vec3& a, const Vec3& b, const Vec3& lo, const Vec3& hi) {
  double t0 = 0, t1 = 1;
  const Vec3 d = b - a;
  for (int k = 0; k < 3; ++k) {
    if (d(k) == 0) {  // lying in a face: cut exit points may sit 1e-13 µm beyond the plane
      if (a(k) < lo(k) - 1e-9 || a(k) > hi(k) + 1e-9) return 0;
      continue;
    }
    double s0 = (lo(k) - a(k)) / d(k), s1 = (hi(k) - a(k)) / d(k);
    if (s0 > s1) std::swap(s0, s1);
    t0 = std::max(t0, s0), t1 = std::min(t1, s1);
  }
  return std::max(0.0, t1 - t0);
}

TEST(Coupling, HomogeneousDeformationMovesVesselsThetaRhoAndPhi) {
  const geometry::HexMesh mesh = geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(1000, 800, 600), {4, 3, 3});
  GrowthParameters p = test::default_parameters();
  p.fragment_count = 40;
  GrowthModel m(mesh, test::all_faces(BoundaryKind::Construct), p, 5);
  m.initialise();
  m.grow(0, 0.8);
  m.grow(0.8, 1.3);
  const auto reference = m.network();
  const auto theta0 = m.ecm().fibrils();
  const auto rho0 = m.ecm().density();
  const Mat3 f = homogeneous_f();
  m.apply_kinematics(homogeneous_kinematics(mesh, f, Mat3::Identity()));

  const auto& net = m.network();
  for (std::size_t i = 0; i < net.points.size(); ++i)
    ASSERT_LT((net.points[i] - f * reference.points[i]).norm(), 1e-9) << "point " << i;
  for (std::size_t j = 0; j < mesh.node_count(); ++j) {
    EXPECT_LT((m.ecm().fibrils()[j] - (f * theta0[j]).normalized()).norm(), 1e-14);
    EXPECT_NEAR(m.ecm().density()[j], rho0[j] / f.determinant(), 1e-14);
  }
  // φ_e = π r² Σ |F d| (fraction inside e) / (det F V_e), the fractions from reference clipping.
  const auto phi = m.phi();
  const double area = std::numbers::pi * 3.5 * 3.5;
  const double ve = 250.0 * (800.0 / 3) * 200.0;
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    const Vec3 lo = mesh.nodes[mesh.elements[e][0]], hi = mesh.nodes[mesh.elements[e][6]];
    double length = 0;
    for (std::size_t s = 0; s < reference.segments.size(); ++s) {
      const Vec3 a = reference.points[reference.segments[s][0]], b = reference.points[reference.segments[s][1]];
      length += clipped_fraction(a, b, lo, hi) * (f * (b - a)).norm();
    }
    const double expected = area * length / (f.determinant() * ve);
    EXPECT_NEAR(phi[e], expected, 1e-9 * expected + 1e-15) << "element " << e;
    EXPECT_NEAR(m.element_volumes()[e], f.determinant() * ve, 1e-8 * ve);
  }
  // A second solve: increments compound to the new total, θ and ρ follow the total F.
  Mat3 f2 = f;
  f2(0, 0) = 1.15;
  m.apply_kinematics(homogeneous_kinematics(mesh, f2, f));
  for (std::size_t i = 0; i < net.points.size(); ++i)
    ASSERT_LT((m.network().points[i] - f2 * reference.points[i]).norm(), 1e-9);
  EXPECT_NEAR(m.ecm().density()[3], rho0[3] / f2.determinant(), 1e-14);
  // Growth goes on in the deformed mesh.
  EXPECT_NO_THROW(m.grow(1.3, 1.6));
  for (const auto& x : m.network().points) EXPECT_TRUE(m.locator().locate(x)) << x.transpose();
}

TEST(EcmField, InterpolatesLinearDensityExactlyAndNormalisesFibrils) {
  std::mt19937_64 rng(2);
  geometry::HexMesh mesh = geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(300, 200, 100), {3, 2, 2});
  std::uniform_real_distribution<double> jitter(-15, 15);
  for (auto& x : mesh.nodes)
    if (x(0) > 0 && x(0) < 300 && x(1) > 0 && x(1) < 200 && x(2) > 0 && x(2) < 100) x += Vec3(jitter(rng), jitter(rng), jitter(rng));
  EcmField ecm(mesh.node_count(), 3.0);
  std::vector<double> rho;
  for (const auto& x : mesh.nodes) rho.push_back(2.0 + 0.004 * x(0) - 0.003 * x(1) + 0.002 * x(2));
  ecm.set_density(rho);
  Random r(1);
  ecm.seed_random_fibrils(r);
  const geometry::PointLocator loc(mesh);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 500; ++i) {
    const Vec3 x(300 * u(rng), 200 * u(rng), 100 * u(rng));
    const auto p = loc.locate(x);
    ASSERT_TRUE(p);
    const auto n = geometry::hex8_shape(p->xi);
    EXPECT_NEAR(ecm.density_at(mesh.elements[p->element], n), 2.0 + 0.004 * x(0) - 0.003 * x(1) + 0.002 * x(2), 1e-12);
    Vec3 sum = Vec3::Zero();  // Eq. (1) by hand
    for (int a = 0; a < 8; ++a) sum += n(a) * ecm.fibrils()[mesh.elements[p->element][a]];
    EXPECT_LT((ecm.fibril_at(mesh.elements[p->element], n) - sum.normalized()).norm(), 1e-14);
  }
}

TEST(EcmField, CompoundingWithTrueIncrementsEqualsTotalDeformation) {
  EcmField total(4, 3.0), compounding(4, 3.0);
  Random r(8);
  total.seed_random_fibrils(r);
  compounding.set_fibrils(total.fibrils());
  Mat3 f1 = homogeneous_f(), f2 = f1;
  f2(1, 1) = 0.8;
  for (const Mat3& f : {f1, f2}) {
    std::vector<double> fv, jv;
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 9; ++k) fv.push_back(f(k / 3, k % 3));
      jv.push_back(f.determinant());
    }
    total.deform(fv, jv, FibrilUpdate::TotalDeformation);
    compounding.deform(fv, jv, FibrilUpdate::Compounding);
  }
  for (int j = 0; j < 4; ++j) {
    EXPECT_LT((total.fibrils()[j] - compounding.fibrils()[j]).norm(), 1e-14);
    EXPECT_NEAR(total.density()[j], compounding.density()[j], 1e-14);
  }
  EXPECT_THROW(total.deform(std::vector<double>(36, 0.0), std::vector<double>(4, 0.0), FibrilUpdate::TotalDeformation),
               std::invalid_argument);
}

TEST(Coupling, BadKinematicsAreRejectedAndLeaveTheModelUnchanged) {
  const geometry::HexMesh mesh = geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(100, 100, 100), {2, 2, 2});
  GrowthParameters p = test::default_parameters();
  p.fragment_count = 3;
  GrowthModel m(mesh, {}, p, 5);
  m.initialise();
  const std::string before = m.checkpoint();
  Kinematics k;
  k.displacement.assign(5, 0.0);
  EXPECT_THROW(m.apply_kinematics(k), std::invalid_argument);
  Kinematics inverted = homogeneous_kinematics(mesh, -Mat3::Identity(), Mat3::Identity());
  EXPECT_THROW(m.apply_kinematics(inverted), std::invalid_argument);
  EXPECT_EQ(m.checkpoint(), before);
  EXPECT_THROW(m.grow(1.0, 2.0), std::invalid_argument);  // not the model's time
  EXPECT_THROW(m.grow(0.0, -1.0), std::invalid_argument);
}

double chi_square(const std::vector<double>& observed_fraction, const std::vector<double>& expected_fraction, double n) {
  double chi2 = 0;
  for (std::size_t b = 0; b < observed_fraction.size(); ++b) {
    const double e = n * expected_fraction[b], o = n * observed_fraction[b];
    chi2 += (o - e) * (o - e) / e;
  }
  return chi2;
}
// χ²(8 dof) at the 99.9% level: the nine 10° bins.
constexpr double kChi2_8_999 = 26.124;

TEST(Alignment, IsotropicSegmentsMatchCosineDifferences) {
  std::mt19937_64 rng(3);
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 2>> segs;
  Random r(9);
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Vec3 c(500 + 100 * r.uniform(), 500 + 100 * r.uniform(), 500 + 100 * r.uniform());
    const Vec3 d = 5 * r.unit_vector();
    points.push_back(c - d);
    points.push_back(c + d);
    segs.push_back({std::uint32_t(2 * i), std::uint32_t(2 * i + 1)});
  }
  const auto h = alignment_histogram(points, segs, Vec3(0, 0, 0), Vec3(1000, 1000, 1000), 10);
  const auto iso = isotropic_alignment(10);
  ASSERT_EQ(h.size(), 9u);
  const double chi2 = chi_square(h, iso, n);
  std::printf("isotropic segments: chi2 = %.2f (8 dof, 99.9%% critical %.2f)\n", chi2, kChi2_8_999);
  EXPECT_LT(chi2, kChi2_8_999);
  // Sensitivity: a network biased towards x fails the same test.
  for (auto& s : segs) points[s[1]] = points[s[0]] + 1.3 * (points[s[1]](0) - points[s[0]](0)) * Vec3::UnitX() +
                                      (points[s[1]] - points[s[0]]).cwiseProduct(Vec3(0, 1, 1));
  EXPECT_GT(chi_square(alignment_histogram(points, segs, Vec3(0, 0, 0), Vec3(1000, 1000, 1000), 10), iso, n),
            kChi2_8_999);
}

TEST(Alignment, ClipsToTheRegionAndWeightsByLength) {
  std::vector<Vec3> pts{Vec3(-10, 0, 0), Vec3(10, 0, 0), Vec3(0, 0, 0), Vec3(0, 30, 0)};
  std::vector<std::array<std::uint32_t, 2>> segs{{0, 1}, {2, 3}};
  const auto h = alignment_histogram(pts, segs, Vec3(0, -1, -1), Vec3(100, 100, 1), 30);
  ASSERT_EQ(h.size(), 3u);
  EXPECT_NEAR(h[0], 10.0 / 40, 1e-15);  // half of the x segment lies in the box
  EXPECT_NEAR(h[2], 30.0 / 40, 1e-15);
  EXPECT_EQ(isotropic_alignment(25).size(), 4u);  // 0-25, 25-50, 50-75, 75-90
  EXPECT_NEAR(isotropic_alignment(25).back(), std::cos(75 * std::numbers::pi / 180), 1e-15);
  EXPECT_THROW(isotropic_alignment(0), std::invalid_argument);
}

TEST(Alignment, SeededNetworkInARandomFibrilFieldIsIsotropic) {
  // Fibrils uniform on the sphere, no deformation: fragments follow θ(x), whose direction is
  // isotropic by symmetry. A fine mesh keeps fragments in different elements nearly independent.
  GrowthParameters p = test::default_parameters();
  p.fragment_count = 900;
  p.alignment_region = {0, 0, 0, 3000, 3000, 3000};
  GrowthModel m(geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(3000, 3000, 3000), {30, 30, 30}), {}, p, 21);
  m.initialise();
  const auto s = m.statistics();
  const double chi2 = chi_square(s.alignment_histogram, isotropic_alignment(10), 900);
  std::printf("seeded network: chi2 = %.2f (8 dof, 99.9%% critical %.2f)\n", chi2, kChi2_8_999);
  EXPECT_LT(chi2, kChi2_8_999);
}

TEST(SegmentIndex, SameFusionsAsBruteForceOnTenThousandSegments) {
  Random r(17);
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 2>> segs;
  std::vector<std::uint32_t> vessel;
  // Random walks: 500 vessels of 20 segments in a 1500 µm box, segment length 5-60 µm.
  for (std::uint32_t v = 0; v < 500; ++v) {
    Vec3 x(1500 * r.uniform(), 1500 * r.uniform(), 1500 * r.uniform());
    points.push_back(x);
    for (int k = 0; k < 20; ++k) {
      x += (5 + 55 * r.uniform()) * r.unit_vector();
      points.push_back(x);
      segs.push_back({std::uint32_t(points.size() - 2), std::uint32_t(points.size() - 1)});
      vessel.push_back(v);
    }
  }
  ASSERT_EQ(segs.size(), 10000u);
  SegmentIndex index(Vec3(0, 0, 0), Vec3(1500, 1500, 1500), 25);  // walks leave the box: clamping
  for (std::uint32_t s = 0; s < segs.size(); ++s) index.insert(s, vessel[s], points[segs[s][0]], points[segs[s][1]]);
  const SegmentView view{&points, &segs, &vessel};
  int fusions = 0;
  for (int q = 0; q < 2000; ++q) {
    const Vec3 p(-100 + 1700 * r.uniform(), -100 + 1700 * r.uniform(), -100 + 1700 * r.uniform());
    const auto v = std::uint32_t(r.uniform() * 500);
    const auto a = index.closest(p, 25, v, view), b = closest_brute_force(p, 25, v, view);
    ASSERT_EQ(bool(a), bool(b)) << "query " << q;
    if (!a) continue;
    ++fusions;
    EXPECT_EQ(a->segment, b->segment);
    EXPECT_EQ(a->distance, b->distance);
    EXPECT_NE(vessel[a->segment], v);
  }
  std::printf("index vs brute force: %d of 2000 tips fuse, all identical\n", fusions);
  EXPECT_GT(fusions, 120);
}

}  // namespace
}  // namespace angio::growth
