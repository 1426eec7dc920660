// Same seed -> the same network byte for byte; checkpoint at step k + restore = uninterrupted run.
#include <gtest/gtest.h>

#include <cmath>

#include "growth_service/growth_model.hpp"
#include "growth_test_util.hpp"
#include "protocol/checkpoint_blob.hpp"

namespace angio::growth {
namespace {

std::unique_ptr<GrowthModel> make(std::uint64_t seed, int threads = 0) {
  GrowthParameters p = test::default_parameters();
  p.fragment_count = 150;
  p.threads = threads;
  auto kinds = test::all_faces(BoundaryKind::Construct);
  kinds["x_max"] = kinds["y_max"] = kinds["z_max"] = BoundaryKind::Mesh;
  auto m = std::make_unique<GrowthModel>(
      geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(2000, 1200, 800), {8, 5, 4}), kinds, p, seed);
  m->initialise();
  return m;
}

// A small, non-uniform contraction per step so the kinematics path is part of the history.
Kinematics squeeze(const GrowthModel& m, int step) {
  Kinematics k;
  const auto& mesh = m.mesh();
  const double s_prev = 1 - 0.004 * step, s = 1 - 0.004 * (step + 1);
  for (std::size_t j = 0; j < mesh.node_count(); ++j) {
    const Vec3 x = mesh.nodes[j];
    const double w = 1 + 0.0001 * x(0);
    for (int d = 0; d < 3; ++d) {
      const double scale_prev = d == 0 ? 1 : 1 - (1 - s_prev) * w, scale = d == 0 ? 1 : 1 - (1 - s) * w;
      k.displacement.push_back((scale - 1) * x(d));
      k.displacement_increment.push_back((scale - scale_prev) * x(d));
    }
    const double fyy = 1 - (1 - s) * w;
    const double f[9] = {1, 0, 0, 0, fyy, 0, 0, 0, fyy};
    k.deformation_gradient.insert(k.deformation_gradient.end(), f, f + 9);
    k.jacobian.push_back(fyy * fyy);
  }
  return k;
}

void run(GrowthModel& m, std::size_t from, std::size_t to) {
  const auto times = published_step_times(6.0);
  for (std::size_t n = from; n < to; ++n) {
    m.grow(n == 0 ? 0.0 : times[n - 1], times[n]);
    m.apply_kinematics(squeeze(m, int(n)));
  }
}

TEST(Determinism, SameSeedSameNetworkByteForByte) {
  auto a = make(42), b = make(42), c = make(43);
  run(*a, 0, 12);
  run(*b, 0, 12);
  run(*c, 0, 12);
  EXPECT_EQ(a->checkpoint(), b->checkpoint());
  EXPECT_NE(a->checkpoint(), c->checkpoint());
  const auto s = a->statistics();
  EXPECT_GT(s.branch_points, 0u);
  EXPECT_GT(s.anastomoses, 0u);
  EXPECT_GT(s.segments, 600u);
}

// The coupled step's per-segment work runs on GrowthParameters::threads: one thread and two give
// the same network, φ and checkpoint to the last byte (traces summed in segment order).
TEST(Determinism, ThreadCountDoesNotChangeABit) {
  auto one = make(42, 1), two = make(42, 2);
  run(*one, 0, 12);
  run(*two, 0, 12);
  EXPECT_EQ(one->checkpoint(), two->checkpoint());
  EXPECT_EQ(one->phi(), two->phi());
  EXPECT_EQ(one->network_arrays().points, two->network_arrays().points);
  EXPECT_GT(one->statistics().segments, 600u);  // on 250 µm elements: hundreds of them traced
}

TEST(Determinism, CheckpointAndRestoreEqualsUninterruptedRun) {
  auto whole = make(7);
  run(*whole, 0, 16);

  auto first = make(7);
  run(*first, 0, 6);
  const std::string state = first->checkpoint();
  auto resumed = make(99);  // other seed: everything must come from the checkpoint
  resumed->restore(state);
  EXPECT_EQ(resumed->checkpoint(), state);
  run(*resumed, 6, 16);
  EXPECT_EQ(resumed->checkpoint(), whole->checkpoint());
  EXPECT_EQ(resumed->network_arrays().points, whole->network_arrays().points);
}

TEST(Determinism, CorruptCheckpointsAreRejected) {
  auto m = make(1);
  const std::string state = m->checkpoint();
  const std::string before = m->checkpoint();
  EXPECT_THROW(m->restore("garbage"), std::invalid_argument);
  EXPECT_THROW(m->restore(state.substr(0, state.size() / 2)), std::invalid_argument);
  EXPECT_THROW(m->restore(state + "x"), std::invalid_argument);
  EXPECT_EQ(m->checkpoint(), before);
}

// The reason restore() gave for refusing `bytes` ("" when it accepted them).
std::string refusal(GrowthModel& m, const std::string& bytes) {
  try {
    m.restore(bytes);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Determinism, CheckpointsRefuseFlippedBytesNonFiniteValuesAndOtherVersionsWithTheReason) {
  auto m = make(1);
  run(*m, 0, 2);
  const std::string state = m->checkpoint(5), before = m->checkpoint();
  // Flipped bytes: every one of the header, then a sample through the payload.
  for (std::size_t i = 0; i < state.size(); i += i < 64 ? 1 : 101) {
    std::string bad = state;
    bad[i] = char(bad[i] ^ 0x04);
    ASSERT_NE(refusal(*m, bad), "") << "byte " << i << " of " << state.size();
  }
  std::string flipped = state;
  flipped[state.size() / 2] = char(flipped[state.size() / 2] ^ 0x01);
  EXPECT_EQ(refusal(*m, flipped), "checkpoint: checksum mismatch: the state is corrupt");
  // Well-sealed states with a non-finite value or of another version.
  const checkpoint::Format format{"angio-growth", kCheckpointVersion};
  auto resealed = [&](auto change, checkpoint::Format f) {
    angiocosim::v1::GrowthState g;
    checkpoint::open(state, format, g);
    change(g);
    return checkpoint::seal(g, f);
  };
  EXPECT_EQ(refusal(*m, resealed([](auto& g) { g.set_point_position(4, std::nan("")); }, format)),
            "checkpoint: point_position[4] is not finite");
  EXPECT_EQ(refusal(*m, resealed([](auto& g) { g.set_time(INFINITY); }, format)), "checkpoint: time is not finite");
  EXPECT_EQ(refusal(*m, resealed([](auto& g) { g.set_ecm(17, -INFINITY); }, format)), "checkpoint: ecm[17] is not finite");
  EXPECT_EQ(refusal(*m, resealed([](auto&) {}, {"angio-growth", 1})),
            "checkpoint: format version 1, this build reads only angio-growth/2");
  EXPECT_EQ(refusal(*m, resealed([](auto& g) { g.mutable_segment_birth()->RemoveLast(); }, format)).rfind(
                "restore: segment_birth: ", 0),
            0u);
  EXPECT_EQ(m->checkpoint(), before);  // nothing refused changed the model
  EXPECT_EQ(m->restore(state), 5u);
  EXPECT_EQ(m->checkpoint(), before);
}

}  // namespace
}  // namespace angio::growth
