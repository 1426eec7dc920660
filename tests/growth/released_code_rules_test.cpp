// The reference-code profile's growth options (configs/lac_angiofe2015.yaml): each one changes the
// behaviour it names, on a small constructed case, against its default (docs/growth.md, "The
// released code's rules").
#include <gtest/gtest.h>

#include <cmath>

#include "growth_service/ecm_field.hpp"
#include "growth_service/growth_model.hpp"
#include "growth_test_util.hpp"

namespace angio::growth {
namespace {

using test::boltzmann;

geometry::HexMesh box() { return geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(4000, 4000, 4000), {9, 8, 7}); }

// No growth (λ = 0), no branching: only the anastomosis test of step 1 acts.
GrowthParameters fusion_only(bool to_ends) {
  GrowthParameters p = test::quiet_parameters();
  p.length_scale = 0;
  p.anastomosis_distance = 5;
  p.anastomosis_to_segment_ends = to_ends;
  return p;
}

std::uint32_t fusions(const GrowthParameters& p, const std::vector<std::array<Vec3, 2>>& fragments) {
  GrowthModel m(box(), test::all_faces(BoundaryKind::Construct), p, 1);
  m.ecm().set_fibrils(test::uniform_fibrils(m.mesh().node_count(), Vec3(1, 0, 0)));
  for (const auto& f : fragments) m.add_fragment(f[0], f[1], false);
  m.grow(0, 0.8);
  return m.statistics().anastomoses;
}

TEST(ReleasedCodeRules, AnastomosisIsNodeToNodeWithinFiveMicrometres) {
  const Vec3 tip(1040, 1000, 1000);
  const std::array<Vec3, 2> a{Vec3(1000, 1000, 1000), tip};
  // Another vessel's END node 4.9 µm (fuses) or 5.1 µm (does not) from the tip.
  for (double d : {4.9, 5.1}) {
    const std::array<Vec3, 2> b{tip + Vec3(d + 40, 0, 0), tip + Vec3(d, 0, 0)};  // its tip faces a's
    EXPECT_EQ(fusions(fusion_only(true), {a, b}), d < 5 ? 1u : 0u) << d;
  }
  // A segment passing 2 µm from the tip, its end nodes 20 µm away: the closest-point rule fuses,
  // the node-to-node rule does not.
  const std::array<Vec3, 2> across{tip + Vec3(2, -20, 0), tip + Vec3(2, 20, 0)};
  EXPECT_EQ(fusions(fusion_only(false), {a, across}), 1u);
  EXPECT_EQ(fusions(fusion_only(true), {a, across}), 0u);
}

TEST(ReleasedCodeRules, AnastomosedSegmentsAreNoLongerTargets) {
  const Vec3 tip(1040, 1000, 1000);
  const std::array<Vec3, 2> a{Vec3(1000, 1000, 1000), tip};
  const std::array<Vec3, 2> b{tip + Vec3(44, 0, 0), tip + Vec3(4, 0, 0)};           // a's tip fuses here
  const std::array<Vec3, 2> c{tip + Vec3(4, 0, 45.7), tip + Vec3(4, 0, 3.5)};       // 3.5 µm from that node
  // Node to node: b's segment (and the link) are flagged after the first fusion, so c's tip, 3.5 µm
  // from b's end node and 5.3 µm from a's, finds no eligible node.
  EXPECT_EQ(fusions(fusion_only(true), {a, b, c}), 1u);
  GrowthParameters paper = fusion_only(false);
  EXPECT_EQ(fusions(paper, {a, b, c}), 2u);  // the closest-point rule has no such exclusion
}

// One fragment along +x in a uniform fibril field θ; one step of growth of both tips.
std::array<Vec3, 2> tip_directions(bool follows_parent, bool by_tip_end, const Vec3& theta) {
  GrowthParameters p = test::quiet_parameters();
  p.fibril_sign_follows_parent = follows_parent;
  p.fibril_sign_by_tip_end = by_tip_end;
  GrowthModel m(box(), test::all_faces(BoundaryKind::Construct), p, 1);
  m.ecm().set_fibrils(test::uniform_fibrils(m.mesh().node_count(), theta));
  m.add_fragment(Vec3(2000, 2000, 2000), Vec3(2042.2, 2000, 2000));
  m.grow(0, 0.8);
  const auto& net = m.network();
  return {net.direction(net.tips[0]), net.direction(net.tips[1])};
}

TEST(ReleasedCodeRules, FibrilSignFollowsTheTipsEnd) {
  const Vec3 theta = Vec3(0.2, 1.0, -0.4).normalized(), x(1, 0, 0);
  // The code: a +1 tip grows along u = normalise(10θ + 100u_p), a −1 tip along −u (u_p = +x).
  const Vec3 plus = (10 * theta + 100 * x).normalized(), minus = -plus;
  const auto code = tip_directions(false, true, theta);
  EXPECT_LT((code[0] - minus).norm(), 1e-12);  // tips[0] is the fragment's start end (−1)
  EXPECT_LT((code[1] - plus).norm(), 1e-12);
  const auto stored = tip_directions(false, false, theta);  // θ as stored for both ends
  EXPECT_LT((stored[0] - (10 * theta - 100 * x).normalized()).norm(), 1e-12);
  EXPECT_GT((stored[0] - minus).norm(), 0.05);
}

TEST(ReleasedCodeRules, BranchLeavesAnEndNodeAlongPlusOrMinusTheCodesUb) {
  const Vec3 theta = Vec3(0.3, 1.0, 0.2).normalized(), x(1, 0, 0);
  const Vec3 u = (10 * theta + 100 * x).normalized();
  const Vec3 ub = (theta - 0.5 * u.dot(theta) * u).normalized();
  int signs[2] = {0, 0};
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    GrowthParameters p = test::quiet_parameters();
    p.initial_branch_probability = 1;
    p.branch_as_released_code = true;
    GrowthModel m(box(), test::all_faces(BoundaryKind::Construct), p, seed);
    m.ecm().set_fibrils(test::uniform_fibrils(m.mesh().node_count(), theta));
    const Vec3 a(2000, 2000, 2000), b = a + 42.2 * x;
    m.add_fragment(a, b);
    m.grow(0, 0.8);
    const auto& net = m.network();
    ASSERT_EQ(net.tips.size(), 3u);
    const Tip& branch = net.tips[2];
    const auto& seg = net.segments[branch.segment];
    const Vec3 start = net.points[seg[0] == branch.point ? seg[1] : seg[0]];
    const int sign = net.sign(branch);
    ++signs[sign > 0];
    EXPECT_LT((start - (sign > 0 ? b : a)).norm(), 1e-12) << "node 1 for +1, node 0 for -1";
    EXPECT_LT((net.direction(branch) - sign * ub).norm(), 1e-12);
  }
  EXPECT_GT(signs[0], 0);
  EXPECT_GT(signs[1], 0);
}

TEST(ReleasedCodeRules, InitialBranchOrDrawBranchesAtMostOnce) {
  // Step 1 (dt = t): the draw succeeds with b0 = 0.5, the initial flag with 0.5. Independently
  // (default) 1.0 branches per fragment are expected; "flag OR draw" gives 1 − 0.25 = 0.75.
  for (bool or_rule : {false, true}) {
    GrowthParameters p = test::default_parameters();
    p.fragment_count = 2000;
    p.anastomosis_distance = 0;
    p.branch_rate = 0.5;
    p.initial_branch_probability = 0.5;
    p.initial_branch_or_draw = or_rule;
    GrowthModel m(geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(3000, 3000, 3000), {6, 6, 6}),
                  test::all_faces(BoundaryKind::Construct), p, 5);
    m.initialise();
    m.grow(0, 0.8);
    const double expected = (or_rule ? 0.75 : 1.0) * 2000, sd = std::sqrt(2000 * (or_rule ? 0.1875 : 0.5));
    EXPECT_LE(std::abs(double(m.statistics().branch_points) - expected), 3.2905 * sd) << or_rule;
  }
}

TEST(ReleasedCodeRules, SegmentsCutAtAWallMayNotBranch) {
  for (bool can : {true, false}) {
    GrowthParameters p = test::quiet_parameters();
    p.boundary_segments_can_branch = can;
    auto kinds = test::all_faces(BoundaryKind::Construct);
    kinds["x_max"] = BoundaryKind::Mesh;
    GrowthModel m(geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(1000, 1000, 1000), {3, 3, 3}), kinds, p, 1);
    m.ecm().set_fibrils(test::uniform_fibrils(m.mesh().node_count(), Vec3(1, 0, 0)));
    m.add_fragment(Vec3(900, 500, 500), Vec3(942.2, 500, 500), false);
    m.grow(0, 3.0);
    const auto& net = m.network();
    ASSERT_EQ(net.segments.size(), 2u);
    EXPECT_EQ(net.tips[0].state, TipState::StoppedAtWall);
    EXPECT_EQ(bool(net.can_branch[1]), can);
    EXPECT_TRUE(net.can_branch[0]);
  }
}

TEST(ReleasedCodeRules, AdjacentElementCountsOfABox) {
  const auto count = adjacent_element_counts(geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(2, 2, 2), {2, 2, 2}));
  ASSERT_EQ(count.size(), 27u);
  int histogram[9] = {};
  for (auto c : count) ++histogram[c];
  EXPECT_EQ(histogram[1], 8);   // corners
  EXPECT_EQ(histogram[2], 12);  // edges
  EXPECT_EQ(histogram[4], 6);   // faces
  EXPECT_EQ(histogram[8], 1);   // the centre
}

TEST(ReleasedCodeRules, FibrilUpdateCompoundsTheTotalFPerVisit) {
  // F a rotation by α about z (J = 1): normalise(Fθ) turns θ by α, and the normalised mean of two
  // unit vectors α apart lies α/2 from each. So one update with k visits turns θ by α(1 + (k−1)/2)
  // and the second update, with the same TOTAL F, by as much again; the paper's θ = Fθ0 by α.
  const double alpha = 0.1;
  Mat3 f;
  f << std::cos(alpha), -std::sin(alpha), 0, std::sin(alpha), std::cos(alpha), 0, 0, 0, 1;
  std::vector<double> fv, jv{1.0};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) fv.push_back(f(r, c));
  for (int visits : {1, 4, 8}) {
    EcmField code(1, 3.0), paper(1, 3.0);
    code.set_fibrils({Vec3(1, 0, 0)});
    paper.set_fibrils({Vec3(1, 0, 0)});
    for (int update = 0; update < 2; ++update) {
      code.deform(fv, jv, FibrilUpdate::TotalFCompounding, {std::uint8_t(visits)});
      paper.deform(fv, jv, FibrilUpdate::TotalDeformation);
    }
    const double turned = 2 * alpha * (1 + 0.5 * (visits - 1));
    EXPECT_NEAR(std::atan2(code.fibrils()[0](1), code.fibrils()[0](0)), turned, 1e-12) << visits;
    EXPECT_NEAR(std::atan2(paper.fibrils()[0](1), paper.fibrils()[0](0)), alpha, 1e-12);
  }
  // ρ = ρ0/J with the total J (not compounded).
  EcmField code(1, 3.0);
  const std::vector<double> stretch{1.2, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int update = 0; update < 2; ++update) code.deform(stretch, {1.2}, FibrilUpdate::TotalFCompounding, {8});
  EXPECT_DOUBLE_EQ(code.density()[0], 3.0 / 1.2);
  EXPECT_THROW(code.deform(stretch, {1.2}, FibrilUpdate::TotalFCompounding), std::invalid_argument);
}

TEST(ReleasedCodeRules, DensityScaleJumpsJustOffTheReferenceDensity) {
  model::DensityScaleParameters code = test::default_parameters().density_scale, paper = code;
  code.released_code = true;
  const double off = std::nextafter(3.0, 4.0);
  const double f3 = -0.016 + 5.1605 * std::exp(-0.5112 * 3.0);  // 1.0970
  EXPECT_EQ(model::density_scale(3.0, code), 1.0);
  EXPECT_NEAR(model::density_scale(off, code), f3, 1e-12);
  EXPECT_NEAR(model::density_scale(off, paper), 1.0, 1e-12);
  EXPECT_EQ(model::density_scale(3.0, paper), 1.0);
}

}  // namespace
}  // namespace angio::growth
