// Growth rules of model.md §3 against closed forms: direction, length, branching frequencies,
// anastomosis, and the two boundary kinds (Eqs. 4-6).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <cstdio>

#include "growth_service/growth_model.hpp"
#include "growth_test_util.hpp"

namespace angio::growth {
namespace {

using test::boltzmann;

geometry::HexMesh big_box() { return geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(4000, 4000, 4000), {9, 8, 7}); }

TEST(GrowthTime, PublishedSequenceHas46StepsTo6Days) {
  const auto t = published_step_times(6.0);
  ASSERT_EQ(t.size(), 46u);
  EXPECT_DOUBLE_EQ(t.back(), 6.0);
  EXPECT_NEAR(t[0], 0.0637 * std::exp(9.0957 / 3.6073), 1e-15);
  EXPECT_NEAR(t[1] - t[0], 0.0637 * std::exp(9.0957 / 4.6073), 1e-14);
  const auto f = fixed_step_times(0.25, 6.0);
  ASSERT_EQ(f.size(), 24u);
  EXPECT_DOUBLE_EQ(f.back(), 6.0);
  EXPECT_THROW(fixed_step_times(0, 6), std::invalid_argument);
}

// A single tip in a uniform fibril field follows u = normalise(10 θ + 100 u_p), and its length
// over 6 days is λ [G(6) - G(0)] s_ρ.
void single_tip_run(double rho0) {
  GrowthParameters p = test::quiet_parameters();
  p.initial_density = rho0;
  GrowthModel m(big_box(), test::all_faces(BoundaryKind::Construct), p, 1);
  const Vec3 theta = Vec3(0.2, 1.0, -0.4).normalized();
  m.ecm().set_fibrils(test::uniform_fibrils(m.mesh().node_count(), theta));
  const Vec3 a(1900, 1700, 2100), b = a + 42.2 * Vec3(1, 0, 0);
  m.add_fragment(a, b, /*both_tips=*/false);
  Vec3 up(1, 0, 0);
  double t0 = 0;
  for (double t1 : published_step_times(6.0)) {
    m.grow(t0, t1);
    t0 = t1;
    const auto& net = m.network();
    const Tip& tip = net.tips[0];
    const Vec3 th = theta.dot(up) >= 0 ? theta : Vec3(-theta);
    const Vec3 expected = (10 * th + 100 * up).normalized();
    EXPECT_LT((net.direction(tip) - expected).norm(), 1e-12) << "step ending " << t1;
    up = expected;
  }
  const auto s = m.statistics();
  const double scale = model::density_scale(rho0, p.density_scale);
  const double expected_length = 0.6 * (boltzmann(6) - boltzmann(0)) * scale;
  EXPECT_NEAR(s.total_length - 42.2, expected_length, 1e-9 * expected_length);
  EXPECT_EQ(s.segments, 47u);
  EXPECT_EQ(s.active_tips, 1u);
  // φ integrates the whole length (π r_v² L / V over the mesh).
  EXPECT_NEAR(s.mean_phi, std::numbers::pi * 3.5 * 3.5 * s.total_length / (4000.0 * 4000 * 4000), 1e-12 * s.mean_phi);
}

TEST(GrowthRules, SingleTipDirectionAndLengthAtReferenceDensity) { single_tip_run(3.0); }
TEST(GrowthRules, SingleTipDirectionAndLengthAtLowerDensity) { single_tip_run(2.2); }

// 99.9% two-sided binomial interval (normal approximation; n p (1-p) >> 10 here).
void expect_binomial(std::uint64_t k, std::uint64_t n, double prob) {
  const double mean = n * prob, sd = std::sqrt(n * prob * (1 - prob));
  std::printf("binomial check: k = %llu of n = %llu, expected %.2f +- %.2f (99.9%%)\n", (unsigned long long)k,
              (unsigned long long)n, mean, 3.2905 * sd);
  EXPECT_LE(std::abs(double(k) - mean), 3.2905 * sd) << "k=" << k << " n=" << n << " p=" << prob;
}

GrowthModel* seeded(GrowthParameters p, std::uint64_t seed, std::unique_ptr<GrowthModel>& holder) {
  holder = std::make_unique<GrowthModel>(
      geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(3000, 3000, 3000), {6, 6, 6}),
      test::all_faces(BoundaryKind::Construct), p, seed);
  holder->initialise();
  return holder.get();
}

TEST(GrowthRules, BranchingFrequencyMatchesB0DtOverT) {
  GrowthParameters p = test::default_parameters();
  p.initial_branch_probability = 0;
  p.anastomosis_distance = 0;
  p.fragment_count = 1500;
  p.initial_density = 2.4;  // s_ρ != 1: the density scale multiplies the probability
  const auto times = published_step_times(6.0);
  std::uint64_t n = 0, k = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    std::unique_ptr<GrowthModel> h;
    GrowthModel* m = seeded(p, seed, h);
    m->grow(0, times[0]);
    m->grow(times[0], times[1]);
    const auto before = m->statistics();
    m->grow(times[1], times[2]);
    const auto after = m->statistics();
    n += before.segments;
    k += after.branch_points - before.branch_points;
  }
  const double prob = model::density_scale(2.4, p.density_scale) * 0.1 * (times[2] - times[1]) / times[2];
  expect_binomial(k, n, prob);
}

TEST(GrowthRules, InitialFragmentBranchingMatches0_2697) {
  GrowthParameters p = test::default_parameters();
  p.branch_rate = 0;
  p.anastomosis_distance = 0;
  p.fragment_count = 2500;
  std::uint64_t n = 0, k = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    std::unique_ptr<GrowthModel> h;
    GrowthModel* m = seeded(p, seed, h);
    m->grow(0, 0.79);
    m->grow(0.79, 1.25);  // no more branching after step 1
    n += m->statistics().fragments;
    k += m->statistics().branch_points;
  }
  expect_binomial(k, n, 0.2697);
}

TEST(GrowthRules, TwoTipsGrowingTowardsEachOtherFuse) {
  GrowthParameters p = test::quiet_parameters();
  p.anastomosis_distance = 25;
  GrowthModel m(big_box(), test::all_faces(BoundaryKind::Construct), p, 1);
  m.ecm().set_fibrils(test::uniform_fibrils(m.mesh().node_count(), Vec3(1, 0, 0)));
  const double t1 = 0.8;
  const double step = 0.6 * (boltzmann(t1) - boltzmann(0));
  // Tip A grows +x, tip B grows -x 10 µm above: 51 µm apart now, 10 µm after one step.
  const Vec3 a0(1000, 1000, 1000), a1 = a0 + Vec3(42.2, 0, 0);
  const Vec3 b1 = a1 + Vec3(2 * step, 0, 10), b0 = b1 + Vec3(42.2, 0, 0);
  m.add_fragment(a0, a1, false);
  m.add_fragment(b0, b1, false);
  m.grow(0, t1);
  const auto s = m.statistics();
  EXPECT_EQ(s.anastomoses, 1u);
  EXPECT_EQ(s.active_tips, 0u);
  EXPECT_EQ(s.stress_sprouts, 0u);  // anastomosed tips lose their sprout
  ASSERT_EQ(s.segments, 5u);        // 2 fragments, 2 new segments, 1 connection
  const auto& net = m.network();
  EXPECT_NEAR(net.length(4), 10.0, 1e-9);
  EXPECT_EQ(net.segments[4][0], net.tips[0].point);
  EXPECT_EQ(net.segments[4][1], net.tips[1].point);
  EXPECT_FALSE(net.can_branch[2]);
  EXPECT_FALSE(net.can_branch[3]);
}

TEST(GrowthRules, NoFusionBeyondDeltaOrWithinOneVessel) {
  GrowthParameters p = test::quiet_parameters();
  p.anastomosis_distance = 25;
  GrowthModel m(big_box(), test::all_faces(BoundaryKind::Construct), p, 1);
  m.ecm().set_fibrils(test::uniform_fibrils(m.mesh().node_count(), Vec3(1, 0, 0)));
  const double step = 0.6 * (boltzmann(0.8) - boltzmann(0));
  const Vec3 a0(1000, 1000, 1000), a1 = a0 + Vec3(42.2, 0, 0);
  const Vec3 b1 = a1 + Vec3(2 * step, 0, 25.5), b0 = b1 + Vec3(42.2, 0, 0);
  m.add_fragment(a0, a1);  // both tips: its own segments are always within δ of each tip
  m.add_fragment(b0, b1);
  m.grow(0, 0.8);
  EXPECT_EQ(m.statistics().anastomoses, 0u);
  EXPECT_EQ(m.statistics().active_tips, 4u);
}

struct BoundaryCase {
  GrowthModel model;
  Vec3 start, direction;
  double length;
  BoundaryCase(BoundaryKind x_max_kind, const Vec3& u)
      : model(geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(1000, 1000, 1000), {3, 3, 3}),
              [&] {
                auto k = test::all_faces(BoundaryKind::Construct);
                k["x_max"] = x_max_kind;
                return k;
              }(),
              test::quiet_parameters(), 1),
        direction(u.normalized()) {
    model.ecm().set_fibrils(test::uniform_fibrils(model.mesh().node_count(), direction));
    const Vec3 a(850, 400, 450);
    start = a + 42.2 * direction;
    model.add_fragment(a, start, false);
    model.grow(0, 3.0);
    length = 0.6 * (boltzmann(3.0) - boltzmann(0));
  }
};

TEST(GrowthBoundaries, MeshBoundaryCutsAndStopsExactlyOnTheFace) {
  BoundaryCase c(BoundaryKind::Mesh, Vec3(1, 0.3, 0.2));
  const auto& net = c.model.network();
  ASSERT_GT(c.length, 157);  // long enough to leave the mesh
  const Tip& tip = net.tips[0];
  EXPECT_EQ(tip.state, TipState::StoppedAtWall);
  const Vec3 x = net.points[tip.point];
  EXPECT_NEAR(x(0), 1000.0, 1e-9);
  const double inside = (1000.0 - c.start(0)) / c.direction(0);
  EXPECT_LT((x - (c.start + inside * c.direction)).norm(), 1e-9);
  EXPECT_EQ(c.model.statistics().segments, 2u);
  EXPECT_EQ(c.model.statistics().active_tips, 0u);
  EXPECT_EQ(c.model.statistics().stress_sprouts, 1u);  // wall-stopped tips keep their sprout
  EXPECT_EQ(c.model.sprouts().size(), 1u);
  // A stopped tip no longer grows.
  c.model.grow(3.0, 4.0);
  EXPECT_EQ(c.model.statistics().segments, 2u);
}

TEST(GrowthBoundaries, ConstructBoundaryContinuesInTheFacePlane) {
  BoundaryCase c(BoundaryKind::Construct, Vec3(1, 0.3, 0.2));
  const auto& net = c.model.network();
  const Tip& tip = net.tips[0];
  EXPECT_EQ(tip.state, TipState::Active);
  const double inside = (1000.0 - c.start(0)) / c.direction(0);
  const Vec3 exit = c.start + inside * c.direction;
  const Vec3 vo = (c.length - inside) * c.direction;
  const Vec3 vpar(0, vo(1), vo(2));  // Eq. (5) with n = e_x
  const Vec3 x = net.points[tip.point];
  EXPECT_NEAR(x(0), 1000.0, 1e-9);
  EXPECT_LT((x - (exit + vpar)).norm(), 1e-9);
  EXPECT_EQ(c.model.statistics().segments, 3u);
  EXPECT_NEAR(c.model.statistics().total_length, 42.2 + inside + vpar.norm(), 1e-9);
  // It keeps growing along the face (the fibril pulls outward, the face holds it).
  c.model.grow(3.0, 3.5);
  EXPECT_NEAR(c.model.network().points[c.model.network().tips[0].point](0), 1000.0, 1e-9);
  EXPECT_EQ(c.model.network().tips[0].state, TipState::Active);
}

TEST(GrowthBoundaries, MeshBoundaryOnADeformedMesh) {
  // Shear the mesh first: x_max becomes the tilted plane x - 0.2 z = 1000.
  GrowthModel m(geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(1000, 1000, 1000), {3, 3, 3}),
                [] {
                  auto k = test::all_faces(BoundaryKind::Construct);
                  k["x_max"] = BoundaryKind::Mesh;
                  return k;
                }(),
                test::quiet_parameters(), 1);
  const Vec3 u = Vec3(1, 0.3, 0.2).normalized();
  m.ecm().set_fibrils(test::uniform_fibrils(m.mesh().node_count(), u));
  m.add_fragment(Vec3(800, 400, 450), Vec3(800, 400, 450) + 42.2 * u, false);
  Kinematics k;
  const std::size_t nn = m.mesh().node_count();
  k.displacement_increment.resize(3 * nn);
  k.deformation_gradient.resize(9 * nn);
  k.jacobian.assign(nn, 1.0);
  for (std::size_t j = 0; j < nn; ++j) {
    k.displacement_increment[3 * j] = 0.2 * m.mesh().nodes[j](2);
    const double f[9] = {1, 0, 0.2, 0, 1, 0, 0, 0, 1};
    std::copy(f, f + 9, &k.deformation_gradient[9 * j]);
  }
  m.apply_kinematics(k);
  m.grow(0, 3.0);
  const auto& net = m.network();
  const Vec3 x = net.points[net.tips[0].point];
  EXPECT_EQ(net.tips[0].state, TipState::StoppedAtWall);
  EXPECT_NEAR(x(0) - 0.2 * x(2), 1000.0, 1e-9);
}

// The box of BoundaryCase with its reference geometry bent by `map` (a mesh file's tilted or
// curved face: the growth rules take the face normal from the mesh, not from an axis).
std::unique_ptr<GrowthModel> bent_box_model(BoundaryKind x_max_kind, const std::function<Vec3(const Vec3&)>& map,
                                            const Vec3& u) {
  geometry::HexMesh mesh = geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(1000, 1000, 1000), {3, 3, 3});
  for (Vec3& x : mesh.nodes) x = map(x);
  auto kinds = test::all_faces(BoundaryKind::Construct);
  kinds["x_max"] = x_max_kind;
  auto m = std::make_unique<GrowthModel>(mesh, kinds, test::quiet_parameters(), 1);
  m->ecm().set_fibrils(test::uniform_fibrils(m->mesh().node_count(), u));
  return m;
}

// On the x_max face of the bent box: located in the last element layer with ξ_x = +1.
void expect_on_x_max_face(const GrowthModel& m, const Vec3& x) {
  const auto at = m.locator().locate(x);
  ASSERT_TRUE(at.has_value()) << x.transpose();
  EXPECT_EQ(at->element % 3, 2u) << "in the last layer along x";
  EXPECT_NEAR(at->xi(0), 1.0, 1e-8) << x.transpose();
}

TEST(GrowthBoundaries, ConstructBoundaryOnATiltedReferenceFace) {
  // x_max is the plane x − 0.2 z = 1000 of the reference mesh: Eq. (5) with its own normal.
  const Vec3 u = Vec3(1, 0.3, 0.2).normalized();
  auto owner = bent_box_model(BoundaryKind::Construct, [](const Vec3& x) { return Vec3(x(0) + 0.2 * x(2), x(1), x(2)); }, u);
  GrowthModel& m = *owner;
  const Vec3 a(940, 400, 450), start = a + 42.2 * u;
  m.add_fragment(a, start, false);
  m.grow(0, 3.0);
  const double length = 0.6 * (boltzmann(3.0) - boltzmann(0));
  const Vec3 n = Vec3(1, 0, -0.2).normalized();
  const double inside = (1000.0 / Vec3(1, 0, -0.2).norm() - n.dot(start)) / n.dot(u);
  ASSERT_GT(inside, 0);
  ASSERT_LT(inside, length);
  const Vec3 vo = (length - inside) * u;
  const Vec3 expected = start + inside * u + (vo - vo.dot(n) * n);
  const Vec3 x = m.network().points[m.network().tips[0].point];
  EXPECT_EQ(m.network().tips[0].state, TipState::Active);
  EXPECT_NEAR(x(0) - 0.2 * x(2), 1000.0, 1e-9);
  EXPECT_LT((x - expected).norm(), 1e-9);
}

// x_max bulges out by up to 150 µm in y (a parabola, zero at y = 0 and 1000), interior nodes in
// proportion: a curved wall made of the elements' bilinear faces.
Vec3 bulge(const Vec3& x) {
  const double s = (x(1) - 500) / 500;
  return Vec3(x(0) * (1 + 0.15 * (1 - s * s)), x(1), x(2));
}

TEST(GrowthBoundaries, MeshBoundaryStopsOnACurvedFace) {
  const Vec3 u = Vec3(1, 0.3, 0.2).normalized();
  auto owner = bent_box_model(BoundaryKind::Mesh, bulge, u);
  GrowthModel& m = *owner;
  const Vec3 a(1000, 400, 450), start = a + 42.2 * u;
  m.add_fragment(a, start, false);
  m.grow(0, 3.0);
  const Tip& tip = m.network().tips[0];
  EXPECT_EQ(tip.state, TipState::StoppedAtWall);
  const Vec3 x = m.network().points[tip.point];
  expect_on_x_max_face(m, x);
  EXPECT_LT((x - start).cross(u).norm(), 1e-9 * (x - start).norm()) << "cut on the straight path";
  EXPECT_GT(x(0), 1000.0) << "beyond the flat box: on the bulge";
}

TEST(GrowthBoundaries, ConstructBoundaryFollowsACurvedFace) {
  const Vec3 u = Vec3(1, 0.3, 0.2).normalized();
  auto owner = bent_box_model(BoundaryKind::Construct, bulge, u);
  GrowthModel& m = *owner;
  const Vec3 a(1000, 400, 450);
  m.add_fragment(a, a + 42.2 * u, false);
  m.grow(0, 3.0);
  const Vec3 x1 = m.network().points[m.network().tips[0].point];
  EXPECT_EQ(m.network().tips[0].state, TipState::Active);
  expect_on_x_max_face(m, x1);
  m.grow(3.0, 3.5);  // keeps growing along the face, staying on it
  const Vec3 x2 = m.network().points[m.network().tips[0].point];
  EXPECT_EQ(m.network().tips[0].state, TipState::Active);
  EXPECT_GT((x2 - x1).norm(), 1.0);
  expect_on_x_max_face(m, x2);
}

}  // namespace
}  // namespace angio::growth
