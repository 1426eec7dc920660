// The reference-code profile's active-stress options (configs/lac_angiofe2015.yaml): the 2015
// code's translated, unflipped symmetry images and its forward fan, against that code's formula
// written out here independently (docs/active_stress.md, "The released code's image rule and fan").
#include <gtest/gtest.h>

#include <cmath>

#include "mechanics_service/active_stress/symmetry_sources.hpp"

using namespace angio::mechanics;

namespace {

const std::vector<MirrorPlane> kPlanes{{0, 10250}, {1, 2750}, {2, 1500}};

TEST(ReleasedCodeImages, ASproutNearTheYPlaneHasItsImageBeyondTheFreeFace) {
  const Sprout s{Vec3(5000, 2700, 700), Vec3(0.6, 0.8, 0)};
  const std::vector<MirrorPlane> y{{1, 2750}};
  const auto code = field_sources({s}, y, SymmetryImageRule::TranslationUnflipped, false);
  ASSERT_EQ(code.sprouts.size(), 2u);
  EXPECT_TRUE(code.planes.empty());  // the images are explicit sources
  EXPECT_EQ(code.sprouts[0].position, s.position);
  EXPECT_EQ(code.sprouts[1].position, Vec3(5000, -50, 700));  // x_s − S: below y = 0
  EXPECT_EQ(code.sprouts[1].direction, s.direction);          // not flipped
  // The default hands the sprout and the planes to the field, which reflects: y' = 2800, v_y −.
  const auto model = field_sources({s}, y, SymmetryImageRule::Reflection, false);
  ASSERT_EQ(model.sprouts.size(), 1u);
  EXPECT_EQ(model.planes, y);
}

// The code's σ at y (no S(t) s_ρ): Σ over the 8 translations A·S of
// a e^(−b l) cos^N(ψ/2) r̂⊗r̂, r = (y − x_s) + A·S, ψ = ∠(e, r), e unflipped.
Mat3 code_formula(const Sprout& s, const Vec3& y, double a, double b, double n) {
  Mat3 sigma = Mat3::Zero();
  for (int mask = 0; mask < 8; ++mask) {
    Vec3 r = y - s.position;
    for (int k = 0; k < 3; ++k)
      if (mask & (1 << k)) r[kPlanes[k].axis] += kPlanes[k].coordinate;
    const double l = r.norm();
    const Vec3 rhat = r / l;
    const double psi = std::acos(std::clamp(s.direction.normalized().dot(rhat), -1.0, 1.0));
    sigma += a * std::exp(-b * l) * std::pow(std::cos(psi / 2), n) * rhat * rhat.transpose();
  }
  return sigma;
}

TEST(ReleasedCodeImages, TheFieldOfTheProfileEqualsTheCodesFormula) {
  SproutStressParameters p;
  p.far_field = false;
  const std::vector<Sprout> sprouts{{Vec3(9900, 2600, 1300), Vec3(0.3, 0.9, -0.2).normalized()},
                                    {Vec3(400, 300, 200), Vec3(-0.5, 0.1, 0.8).normalized()}};
  const auto src = field_sources(sprouts, kPlanes, SymmetryImageRule::TranslationUnflipped, true);
  p.mirror_planes = src.planes;
  const SproutStressField field(src.sprouts, p);
  for (const Vec3& y : {Vec3(10000, 2700, 1400), Vec3(600, 100, 300), Vec3(5000, 1500, 700)}) {
    Mat3 want = Mat3::Zero();
    for (const auto& s : sprouts) want += code_formula(s, y, p.magnitude, p.decay, p.angular_exponent);
    const Mat3 got = field.evaluate(y, false).stress;
    EXPECT_LT((got - want).norm(), 1e-12 * want.norm()) << y.transpose();
  }
}

TEST(ReleasedCodeImages, ForwardFanIsMaximalAheadOfTheTipAndZeroBehind) {
  SproutStressParameters p;
  p.far_field = false;
  const Sprout s{Vec3(1000, 1000, 1000), Vec3(1, 0, 0)};
  const Vec3 ahead = s.position + Vec3(100, 0, 0), behind = s.position - Vec3(100, 0, 0);
  const double peak = p.magnitude * std::exp(-p.decay * 100);
  for (bool forward : {false, true}) {
    const auto src = field_sources({s}, {}, SymmetryImageRule::Reflection, forward);
    const SproutStressField field(src.sprouts, p);
    const double at_ahead = field.evaluate(ahead, false).stress(0, 0);
    const double at_behind = field.evaluate(behind, false).stress(0, 0);
    EXPECT_NEAR(forward ? at_ahead : at_behind, peak, 1e-12 * peak) << forward;
    EXPECT_NEAR(forward ? at_behind : at_ahead, 0.0, 1e-12 * peak) << forward;
  }
}

}  // namespace
