// The growth service's protocol layer without sockets: Init / GrowthStep / Checkpoint / Restore /
// Shutdown, their error codes, and that a prescribed homogeneous deformation sent as Kinematics
// moves the network as x = F X.
#include <gtest/gtest.h>

#include "growth_service/growth_service.hpp"
#include "protocol/defaults.hpp"
#include "protocol/mesh_codec.hpp"

namespace angio::growth {
namespace {

using protocol::ProtocolError;

geometry::HexMesh gel_mesh() {
  return geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(10250, 2750, 1500), {28, 7, 4});
}

v1::Envelope init_request(const v1::GrowthConfig& config, std::uint64_t seed = 3) {
  v1::Envelope e;
  auto* init = e.mutable_init();
  *init->mutable_mesh() = protocol::to_proto(gel_mesh());
  const std::pair<const char*, v1::BoundaryKind> bcs[] = {{"x_min", v1::FIXED},    {"y_min", v1::FREE},
                                                          {"z_min", v1::FREE},     {"x_max", v1::SYMMETRY},
                                                          {"y_max", v1::SYMMETRY}, {"z_max", v1::SYMMETRY}};
  for (const auto& [name, kind] : bcs) {
    auto* bc = init->add_boundary();
    bc->set_face_set(name);
    bc->set_kind(kind);
  }
  init->set_seed(seed);
  *init->mutable_growth() = config;
  return e;
}

v1::Envelope step_request(std::uint32_t n, double t0, double t1) {
  v1::Envelope e;
  e.set_step(n);
  e.mutable_growth_step()->set_time_begin(t0);
  e.mutable_growth_step()->set_time_end(t1);
  return e;
}

v1::ErrorCode code_of(GrowthService& s, const v1::Envelope& request) {
  try {
    s.handle(request);
  } catch (const ProtocolError& e) {
    return e.code();
  }
  return v1::ERROR_CODE_UNSPECIFIED;
}

TEST(GrowthService, InitSeedsTheDefaultFragmentCount) {
  GrowthService s;
  const auto reply = s.handle(init_request(protocol::default_growth_config()));
  ASSERT_TRUE(reply.has_init_reply());
  EXPECT_EQ(reply.init_reply().service_name(), "angio-growth");
  EXPECT_EQ(reply.init_reply().node_count(), 29u * 8 * 5);
  EXPECT_EQ(reply.init_reply().element_count(), 784u);
  // 50,000 /ml × 10250 × 2750 × 1500 µm³ = 2114.06 fragments.
  EXPECT_EQ(s.model()->statistics().fragments, 2114u);
  EXPECT_EQ(s.model()->statistics().active_tips, 2 * 2114u);
}

TEST(GrowthService, ErrorsCarryTheirCodes) {
  GrowthService s;
  EXPECT_EQ(code_of(s, step_request(1, 0, 1)), v1::NOT_INITIALISED);
  auto bad = protocol::default_growth_config();
  bad.set_fragment_length(-1);
  try {
    s.handle(init_request(bad));
    FAIL() << "accepted a negative fragment length";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.code(), v1::INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("growth.fragment_length"), std::string::npos) << e.what();
  }
  auto unknown_face = init_request(protocol::default_growth_config());
  unknown_face.mutable_init()->mutable_boundary(0)->set_face_set("nowhere");
  EXPECT_EQ(code_of(s, unknown_face), v1::INVALID_ARGUMENT);
  auto region = protocol::default_growth_config();
  region.add_alignment_region(1);
  EXPECT_EQ(code_of(s, init_request(region)), v1::INVALID_ARGUMENT);

  auto config = protocol::default_growth_config();
  config.set_fragment_count(50);
  s.handle(init_request(config));
  EXPECT_TRUE(s.handle(init_request(config)).has_init_reply());  // the next run (issue #14, finding 6)
  EXPECT_EQ(code_of(s, step_request(1, 0.5, 1)), v1::INVALID_ARGUMENT);  // not the growth time
  auto wrong_size = step_request(1, 0, 0.8);
  wrong_size.mutable_growth_step()->mutable_kinematics()->add_displacement(1.0);
  EXPECT_EQ(code_of(s, wrong_size), v1::INVALID_ARGUMENT);
  EXPECT_EQ(s.model()->time(), 0.0);  // nothing happened
  v1::Envelope restore;
  restore.mutable_restore()->set_format("other/1");
  EXPECT_EQ(code_of(s, restore), v1::INVALID_ARGUMENT);
  restore.mutable_restore()->set_format(kCheckpointFormat);
  restore.mutable_restore()->set_state("truncated");
  EXPECT_EQ(code_of(s, restore), v1::INVALID_ARGUMENT);
  v1::Envelope solve;
  solve.mutable_mechanics_solve();
  EXPECT_EQ(code_of(s, solve), v1::UNEXPECTED_MESSAGE);
}

// Issue #14, finding 6: a service whose orchestrator was killed mid-run takes the next run's Init
// and grows exactly as a fresh service does.
TEST(GrowthService, AnInitAfterAnAbandonedRunStartsAfresh) {
  auto config = protocol::default_growth_config();
  config.set_fragment_count(30);
  GrowthService fresh, reused;
  reused.handle(init_request(config));
  reused.handle(step_request(1, 0, 0.5));  // the abandoned run got this far
  EXPECT_EQ(reused.handle(init_request(config)).SerializeAsString(),
            fresh.handle(init_request(config)).SerializeAsString());
  EXPECT_EQ(reused.handle(step_request(1, 0, 0.5)).SerializeAsString(),
            fresh.handle(step_request(1, 0, 0.5)).SerializeAsString());
}

TEST(GrowthService, HomogeneousKinematicsMoveTheNetworkAsFX) {
  auto config = protocol::default_growth_config();
  config.set_fragment_count(200);
  GrowthService s;
  s.handle(init_request(config));
  auto first = step_request(1, 0, 0.79);
  first.mutable_growth_step()->set_include_network(true);
  const auto r1 = s.handle(first).growth_reply();
  ASSERT_GT(r1.network().segments_size(), 400);
  EXPECT_EQ(r1.phi_size(), 784);
  EXPECT_EQ(r1.density_size(), 29 * 8 * 5);
  EXPECT_EQ(r1.statistics().alignment_histogram_size(), 9);
  EXPECT_EQ(r1.sprouts().positions_size(), 3 * int(r1.statistics().stress_sprouts()));

  geometry::Mat3 f;
  f << 1.0, 0.02, 0.0, 0.0, 0.9, 0.0, 0.0, 0.01, 0.85;
  auto apply = step_request(2, 0.79, 0.79);  // apply only
  apply.mutable_growth_step()->set_include_network(true);
  apply.mutable_growth_step()->set_include_fields(true);
  auto* k = apply.mutable_growth_step()->mutable_kinematics();
  const auto mesh = gel_mesh();
  for (const auto& x : mesh.nodes) {
    const Vec3 u = (f - geometry::Mat3::Identity()) * x;
    for (int d = 0; d < 3; ++d) k->add_displacement_increment(u(d)), k->add_displacement(u(d));
    for (int i = 0; i < 9; ++i) k->add_deformation_gradient(f(i / 3, i % 3));
    k->add_jacobian(f.determinant());
  }
  const auto r2 = s.handle(apply).growth_reply();
  ASSERT_EQ(r2.network().points_size(), r1.network().points_size());
  for (int i = 0; i < r1.network().points_size() / 3; ++i) {
    const Vec3 x(r1.network().points(3 * i), r1.network().points(3 * i + 1), r1.network().points(3 * i + 2));
    const Vec3 y(r2.network().points(3 * i), r2.network().points(3 * i + 1), r2.network().points(3 * i + 2));
    // The wire carries float32 positions: both sides are rounded to 2^-24 relative.
    ASSERT_LT((y - f * x).norm(), 2.5e-7 * (y.norm() + (f * x).norm()));
  }
  for (int j = 0; j < r2.density_size(); ++j) EXPECT_NEAR(r2.density(j), 3.0 / f.determinant(), 1e-13);
  EXPECT_EQ(r2.fibril_direction_size(), 3 * 29 * 8 * 5);
  double phi_sum_1 = 0, phi_sum_2 = 0;
  for (int e = 0; e < 784; ++e) phi_sum_1 += r1.phi(e), phi_sum_2 += r2.phi(e);
  EXPECT_GT(phi_sum_2, phi_sum_1);  // smaller volumes, vessels stretched little: φ rises
}

// Issue 14, finding 2: Δu convects the vessels and u is the new total; kinematics whose Δu is not
// u − u_previous are refused with the node, and change nothing (they once gave φ = inf).
TEST(GrowthService, AnIncrementThatDisagreesWithTheDisplacementIsRefused) {
  auto config = protocol::default_growth_config();
  config.set_fragment_count(50);
  GrowthService s;
  s.handle(init_request(config));
  const auto mesh = gel_mesh();
  auto kinematics = [&](double du_scale, double u_scale) {
    auto request = step_request(1, 0, 0.5);
    auto* k = request.mutable_growth_step()->mutable_kinematics();
    for (const auto& x : mesh.nodes)
      for (int d = 0; d < 3; ++d) {
        k->add_displacement_increment(-0.01 * du_scale * x(d));
        k->add_displacement(-0.01 * u_scale * x(d));
      }
    return request;
  };
  try {
    s.handle(kinematics(1.0, 3.0));
    FAIL() << "accepted Δu = u / 3 with a previous u of 0";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.code(), v1::INVALID_ARGUMENT);
    EXPECT_EQ(std::string(e.what()).rfind("growth_step: kinematics.displacement_increment: disagrees with the "
                                          "displacement at node 1 (",
                                          0),
              0u)
        << e.what();
  }
  EXPECT_EQ(s.model()->time(), 0.0);  // nothing happened
  const auto reply = s.handle(kinematics(1.0, 1.0)).growth_reply();  // agreeing: grown and checked
  EXPECT_EQ(reply.phi_size(), 784);
  EXPECT_GT(reply.statistics().total_length(), 0);
}

TEST(GrowthService, CheckpointRestoreThroughMessagesContinuesExactly) {
  auto config = protocol::default_growth_config();
  config.set_fragment_count(300);
  const auto times = published_step_times(6.0);
  auto run = [&](GrowthService& s, std::size_t from, std::size_t to) {
    std::string last;
    for (std::size_t n = from; n < to; ++n) {
      auto req = step_request(std::uint32_t(n + 1), n ? times[n - 1] : 0.0, times[n]);
      req.mutable_growth_step()->set_include_network(true);
      last = s.handle(req).growth_reply().SerializeAsString();
    }
    return last;
  };
  GrowthService whole;
  whole.handle(init_request(config));
  const std::string expected = run(whole, 0, 10);

  GrowthService first;
  first.handle(init_request(config));
  run(first, 0, 4);
  v1::Envelope cp;
  cp.mutable_checkpoint();
  const auto state = first.handle(cp).checkpoint_reply();
  EXPECT_EQ(state.format(), kCheckpointFormat);

  GrowthService resumed;
  resumed.handle(init_request(config, /*seed=*/777));
  v1::Envelope restore;
  restore.mutable_restore()->set_format(state.format());
  restore.mutable_restore()->set_state(state.state());
  EXPECT_EQ(resumed.handle(restore).restore_reply().step(), 4u);
  EXPECT_EQ(run(resumed, 4, 10), expected);
  // A corrupt state is an INVALID_ARGUMENT with the reason, and changes nothing.
  std::string corrupt = state.state();
  corrupt[corrupt.size() / 3] = char(corrupt[corrupt.size() / 3] ^ 0x08);
  restore.mutable_restore()->set_state(corrupt);
  try {
    first.handle(restore);
    ADD_FAILURE() << "a corrupt state was restored";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.code(), v1::INVALID_ARGUMENT);
    EXPECT_STREQ(e.what(), "restore.state: checkpoint: checksum mismatch: the state is corrupt");
  }
  EXPECT_EQ(first.handle(cp).checkpoint_reply().state(), state.state());

  v1::Envelope bye;
  bye.mutable_shutdown();
  EXPECT_TRUE(resumed.handle(bye).has_shutdown_reply());
}

// Found by the message fuzzer: a refused Init used to drop the running model. It changes nothing now.
TEST(GrowthService, ARefusedInitLeavesTheRunningSessionAsItWas) {
  GrowthService s;
  ASSERT_TRUE(s.handle(init_request(protocol::default_growth_config())).has_init_reply());
  const std::size_t fragments = s.model()->statistics().fragments;
  auto bad = protocol::default_growth_config();
  bad.set_fragment_length(-1);
  EXPECT_EQ(code_of(s, init_request(bad)), v1::INVALID_ARGUMENT);
  ASSERT_NE(s.model(), nullptr);
  EXPECT_EQ(s.model()->statistics().fragments, fragments);
  EXPECT_TRUE(s.handle(step_request(1, 0, 0.79)).has_growth_reply());
}

// Found by the message fuzzer: a finite but huge time_end overflowed the float32 ages and was only
// caught by the reply check (INTERNAL); the request is refused as INVALID_ARGUMENT now.
TEST(GrowthService, AStepToAnAbsurdTimeIsAnInvalidRequest) {
  GrowthService s;
  ASSERT_TRUE(s.handle(init_request(protocol::default_growth_config())).has_init_reply());
  EXPECT_EQ(code_of(s, step_request(1, 0, 1e300)), v1::INVALID_ARGUMENT);
  EXPECT_TRUE(s.handle(step_request(1, 0, 0.79)).has_growth_reply());  // and nothing changed
}

}  // namespace
}  // namespace angio::growth
