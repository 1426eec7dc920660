// The mechanics service handler, driven with protocol envelopes (no sockets).
#include <gtest/gtest.h>

#include "fe_helpers.hpp"
#include "handler_helpers.hpp"
#include "mechanics_service/fe/sprout_field_source.hpp"
#include "mechanics_service/service/mechanics_config.hpp"
#include "mechanics_service/service/mechanics_handler.hpp"
#include "protocol/defaults.hpp"
#include "protocol/mesh_codec.hpp"
#include "protocol/resource_limits.hpp"
#include "protocol/service_client.hpp"
#include "protocol/service_host.hpp"

#include <algorithm>
#include <functional>
#include <cmath>
#include <thread>
#include <unistd.h>

using namespace angio;
using namespace angio::mechanics;
namespace v1 = protocol::v1;

namespace {

v1::Envelope init_envelope(const v1::MechanicsConfig& config) { return mechanics::testing::coarse_lac_init(config); }

v1::MechanicsConfig small_config() {
  v1::MechanicsConfig c = protocol::default_mechanics_config();
  c.mutable_fibres()->set_quadrature_points(80);
  return c;
}

v1::Envelope solve_envelope(std::uint32_t step, std::size_t sprouts) {
  v1::Envelope e;
  e.set_step(step);
  auto* s = e.mutable_mechanics_solve();
  s->set_time(3.0);
  s->set_time_step(0.125);  // days: what the coupling sends (the physical scheme integrates over it)
  for (const auto& sp : mechanics::testing::random_sprouts(sprouts, {0, 0, 0}, {10250, 2750, 1500}, 21 + step)) {
    for (int d = 0; d < 3; ++d) s->mutable_sprouts()->add_positions(sp.position(d));
    for (int d = 0; d < 3; ++d) s->mutable_sprouts()->add_directions(sp.direction(d));
  }
  for (int i = 0; i < 14; ++i) s->add_phi(0.002 * i);
  for (int i = 0; i < 8 * 3 * 2; ++i) s->add_density(3.0 - 0.01 * i);
  return e;
}

v1::ErrorCode code_of(MechanicsHandler& h, const v1::Envelope& e) {
  try {
    h.handle(e);
  } catch (const protocol::ProtocolError& err) {
    return err.code();
  }
  return v1::ERROR_CODE_UNSPECIFIED;
}

}  // namespace

TEST(MechanicsHandler, InitSolveAndErrors) {
  MechanicsHandler h(sprout_field_factory());
  EXPECT_EQ(code_of(h, solve_envelope(1, 5)), v1::NOT_INITIALISED);
  const v1::Envelope r = h.handle(init_envelope(small_config()));
  ASSERT_TRUE(r.has_init_reply());
  EXPECT_EQ(r.init_reply().backend(), "finite_strain");
  EXPECT_EQ(r.init_reply().node_count(), 48u);
  EXPECT_EQ(r.init_reply().element_count(), 14u);
  // A second Init is the next run (its orchestrator's predecessor died without a Shutdown: issue
  // #14, finding 6): taken, with the same answer as the first.
  EXPECT_EQ(h.handle(init_envelope(small_config())).SerializeAsString(), r.SerializeAsString());

  const v1::Envelope s = h.handle(solve_envelope(1, 40));
  ASSERT_TRUE(s.has_mechanics_reply()) << s.DebugString().substr(0, 400);
  const auto& m = s.mechanics_reply();
  EXPECT_TRUE(m.report().converged());
  EXPECT_EQ(m.kinematics().displacement_size(), 3 * 48);
  EXPECT_EQ(m.kinematics().displacement_increment_size(), 3 * 48);
  EXPECT_EQ(m.kinematics().deformation_gradient_size(), 9 * 48);
  EXPECT_EQ(m.kinematics().jacobian_size(), 48);
  EXPECT_EQ(m.active_stress_magnitude_size(), 14);
  EXPECT_EQ(m.element_jacobian_size(), 14);
  EXPECT_GT(mechanics::testing::coarse_lac_contraction(m).eyy, 0);
  EXPECT_EQ(mechanics::testing::coarse_lac_contraction(m).exx, 0.0);
  EXPECT_EQ(m.report().sprouts(), 40u);
  EXPECT_GT(m.report().residual_norms_size(), 0);
  EXPECT_EQ(m.element_cauchy_stress_size(), 0) << "only when asked for (frames)";

  // Asked for, the element Cauchy stress comes as 9 values per element: symmetric (σ_P = J⁻¹FSFᵀ
  // and σ_A = a(r) v⊗v both are), finite, and non-zero under the sprouts' pull.
  v1::Envelope with_stress = solve_envelope(2, 40);
  with_stress.mutable_mechanics_solve()->set_include_stress(true);
  const v1::Envelope ws = h.handle(with_stress);
  ASSERT_TRUE(ws.has_mechanics_reply());
  const auto& sigma = ws.mechanics_reply().element_cauchy_stress();
  ASSERT_EQ(sigma.size(), 9 * 14);
  double largest = 0;
  for (int e = 0; e < 14; ++e)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) largest = std::max(largest, std::abs(sigma[9 * e + 3 * i + j]));
  EXPECT_GT(largest, 0);
  for (int e = 0; e < 14; ++e)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < i; ++j)
        EXPECT_NEAR(sigma[9 * e + 3 * i + j], sigma[9 * e + 3 * j + i], 1e-12 * largest) << "element " << e;

  v1::Envelope bad = solve_envelope(2, 3);
  bad.mutable_mechanics_solve()->add_phi(0.0);
  EXPECT_EQ(code_of(h, bad), v1::INVALID_ARGUMENT);
  bad = solve_envelope(2, 3);
  bad.mutable_mechanics_solve()->mutable_sprouts()->add_directions(1.0);
  EXPECT_EQ(code_of(h, bad), v1::INVALID_ARGUMENT);
  bad = solve_envelope(2, 3);
  bad.mutable_mechanics_solve()->set_phi(0, 1.5);
  EXPECT_EQ(code_of(h, bad), v1::INVALID_ARGUMENT);
  v1::Envelope growth;
  growth.mutable_growth_step();
  EXPECT_EQ(code_of(h, growth), v1::UNEXPECTED_MESSAGE);
}

// Issue #14, finding 5: a solve with 10^7 sprouts was taken (298 s, 10.3 GB); past the limit it is
// refused before any work, with the count and the limit.
TEST(MechanicsHandler, RefusesMoreSproutsThanTheLimit) {
  MechanicsHandler h(sprout_field_factory());
  ASSERT_TRUE(h.handle(init_envelope(small_config())).has_init_reply());
  v1::Envelope flood = solve_envelope(1, 0);
  auto* positions = flood.mutable_mechanics_solve()->mutable_sprouts()->mutable_positions();
  positions->Resize(static_cast<int>(3 * (protocol::kMaxSprouts + 1)), 100.0);
  try {
    h.handle(flood);
    FAIL() << "accepted " << protocol::kMaxSprouts + 1 << " sprouts";
  } catch (const protocol::ProtocolError& e) {
    EXPECT_EQ(e.code(), v1::INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("1000001 in one solve, over the limit of 1000000"), std::string::npos)
        << e.what();
  }
}

TEST(MechanicsHandler, ConfigIsValidatedWithTheFieldName) {
  auto expect_bad = [](v1::MechanicsConfig c, const std::string& field) {
    MechanicsHandler h(sprout_field_factory());
    try {
      h.handle(init_envelope(c));
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const protocol::ProtocolError& e) {
      EXPECT_EQ(e.code(), v1::INVALID_ARGUMENT);
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  auto c = small_config();
  c.mutable_matrix()->set_youngs_modulus(-1);
  expect_bad(c, "mechanics.matrix.youngs_modulus");
  c = small_config();
  c.mutable_fibres()->set_quadrature_points(33);
  expect_bad(c, "mechanics.fibres.quadrature_points");
  c = small_config();
  c.mutable_viscoelastic()->set_relaxation_time(0);
  expect_bad(c, "mechanics.viscoelastic.relaxation_time");
  c = small_config();
  c.set_backend("magic");
  expect_bad(c, "mechanics.backend");
  c = small_config();
  c.mutable_active_stress()->clear_ramp();
  expect_bad(c, "mechanics.active_stress.ramp");
  c = small_config();
  auto* tol = c.add_backend_properties();
  tol->set_name("active_stress_tolerance");
  tol->set_value("-1e-5");
  expect_bad(c, "mechanics.backend_properties.active_stress_tolerance");
  c = small_config();
  auto* unknown = c.add_backend_properties();
  unknown->set_name("warp_speed");
  unknown->set_value("9");
  expect_bad(c, "mechanics.backend_properties.warp_speed");
  v1::Envelope e = init_envelope(small_config());
  e.mutable_init()->mutable_boundary(0)->set_face_set("nowhere");
  MechanicsHandler h(sprout_field_factory());
  EXPECT_EQ(code_of(h, e), v1::INVALID_ARGUMENT);
}

TEST(MechanicsHandler, FailedSolveIsAnErrorWithTheReport) {
  auto c = small_config();
  c.mutable_solver()->set_max_newton_iterations(1);
  c.mutable_solver()->set_max_cutbacks(0);
  MechanicsHandler h(sprout_field_factory());
  h.handle(init_envelope(c));
  const v1::Envelope r = h.handle(solve_envelope(1, 40));
  ASSERT_TRUE(r.has_error());
  EXPECT_EQ(r.error().code(), v1::SOLVE_FAILED);
  EXPECT_FALSE(r.error().report().converged());
  // One iteration with the split σ_A, then one more with the exact σ_A before it is called failed.
  EXPECT_EQ(r.error().report().newton_iterations(), 2u);
  EXPECT_TRUE(r.error().report().exact_active_stress_fallback());
  EXPECT_FALSE(r.error().reason().empty());
}

TEST(MechanicsHandler, CheckpointRestoreGivesBitIdenticalContinuation) {
  MechanicsHandler a(sprout_field_factory());
  a.handle(init_envelope(small_config()));
  ASSERT_TRUE(a.handle(solve_envelope(1, 30)).has_mechanics_reply());
  const v1::Envelope cp = a.handle(v1::Envelope(
      [] { v1::Envelope e; e.mutable_checkpoint(); return e; }()));
  ASSERT_TRUE(cp.has_checkpoint_reply());
  EXPECT_EQ(cp.checkpoint_reply().format(), "angio-mechanics/3");
  const std::string next_a = a.handle(solve_envelope(2, 30)).SerializeAsString();

  MechanicsHandler b(sprout_field_factory());
  b.handle(init_envelope(small_config()));
  v1::Envelope rs;
  rs.mutable_restore()->set_format(cp.checkpoint_reply().format());
  rs.mutable_restore()->set_state(cp.checkpoint_reply().state());
  const v1::Envelope rr = b.handle(rs);
  ASSERT_TRUE(rr.has_restore_reply());
  EXPECT_EQ(rr.restore_reply().step(), 1u);
  const std::string next_b = b.handle(solve_envelope(2, 30)).SerializeAsString();
  EXPECT_EQ(next_a, next_b);
  rs.mutable_restore()->set_format("angio-growth/1");
  EXPECT_EQ(code_of(b, rs), v1::INVALID_ARGUMENT);
  rs.mutable_restore()->set_format("angio-mechanics/2");  // the raw binary formats are gone
  EXPECT_EQ(code_of(b, rs), v1::INVALID_ARGUMENT);
  // A flipped byte: INVALID_ARGUMENT with the reason.
  std::string corrupt = cp.checkpoint_reply().state();
  corrupt[corrupt.size() / 2] = char(corrupt[corrupt.size() / 2] ^ 1);
  rs.mutable_restore()->set_format(cp.checkpoint_reply().format());
  rs.mutable_restore()->set_state(corrupt);
  try {
    b.handle(rs);
    ADD_FAILURE() << "a corrupt state was restored";
  } catch (const protocol::ProtocolError& e) {
    EXPECT_EQ(e.code(), v1::INVALID_ARGUMENT);
    EXPECT_STREQ(e.what(), "restore.state: checkpoint: checksum mismatch: the state is corrupt");
  }
}

TEST(MechanicsService, AnswersOverTheSocket) {
  // The handler behind the real service host on an ipc endpoint, driven by the real client.
  const std::string endpoint = "ipc:///tmp/angio-mech-test-" + std::to_string(::getpid()) + ".sock";
  protocol::ServiceOptions so;
  so.endpoint = endpoint;
  so.sender = v1::MECHANICS;
  auto c = small_config();
  c.mutable_solver()->set_max_newton_iterations(1);
  c.mutable_solver()->set_max_cutbacks(0);
  MechanicsHandler handler(sprout_field_factory());
  std::thread service([&] {
    protocol::run_service(so, [&](const v1::Envelope& r, const std::function<void(std::string)>&) {
      return handler.handle(r);
    });
  });
  zmq::context_t ctx;
  protocol::ClientOptions co;
  co.endpoint = endpoint;
  co.channel = "mechanics";
  co.silence_timeout_seconds = 20;
  protocol::ServiceClient client(ctx, co, "run-1");
  const v1::Envelope r = client.call(init_envelope(c), 0, 0);
  ASSERT_TRUE(r.has_init_reply());
  EXPECT_EQ(r.init_reply().element_count(), 14u);
  // One Newton iteration cannot converge: the failure arrives as an Error with the report.
  try {
    client.call(solve_envelope(1, 20), 1, 0);
    ADD_FAILURE() << "a failed solve came back as a result";
  } catch (const protocol::RemoteError& e) {
    EXPECT_EQ(e.error().code(), v1::SOLVE_FAILED);
    EXPECT_EQ(e.error().report().newton_iterations(), 2u);  // the split σ_A's and the exact one's
  }
  EXPECT_TRUE(client.shutdown("done"));
  service.join();
}

// Found by the message fuzzer: a refused Init used to drop the running session's backend, so the
// session's next request got "Init first". A refused Init now changes nothing.
TEST(MechanicsHandler, ARefusedInitLeavesTheRunningSessionAsItWas) {
  MechanicsHandler h(sprout_field_factory());
  ASSERT_TRUE(h.handle(init_envelope(small_config())).has_init_reply());
  ASSERT_TRUE(h.handle(solve_envelope(1, 5)).has_mechanics_reply());
  auto bad = small_config();
  bad.mutable_fibres()->set_quadrature_points(0);
  EXPECT_EQ(code_of(h, init_envelope(bad)), v1::INVALID_ARGUMENT);
  const v1::Envelope r = h.handle(solve_envelope(2, 5));
  ASSERT_TRUE(r.has_mechanics_reply()) << r.DebugString().substr(0, 300);
  EXPECT_TRUE(r.mechanics_reply().report().converged());
}

// A DISPLACED face (a stretcher's grip) against a closed form: x_min clamped, x_max moved by
// (δ, 0, 0), everything else free. With ν = 0 (λ = 0) and no fibres, F = diag(1 + δ/L, 1, 1)
// leaves the lateral faces traction-free (σ_yy = μ/J (b_yy − 1) = 0), so the homogeneous
// stretch u = (δ x/L, 0, 0) is the exact solution the no-load solve must find.
namespace {
v1::Envelope grip_init(double dx, double dy, const char* side_kind) {
  v1::Envelope e;
  auto* in = e.mutable_init();
  *in->mutable_mesh() = protocol::to_proto(geometry::make_box_mesh({0, 0, 0}, {1000, 500, 500}, {4, 2, 2}));
  auto add = [&](const char* face, v1::BoundaryKind kind) {
    auto* bc = in->add_boundary();
    bc->set_face_set(face);
    bc->set_kind(kind);
    return bc;
  };
  add("x_min", v1::FIXED);
  auto* grip = add("x_max", v1::DISPLACED);
  for (double v : {dx, dy, 0.0}) grip->add_displacement(v);
  add("y_min", std::string(side_kind) == "symmetry" ? v1::SYMMETRY : v1::FREE);
  for (const char* f : {"y_max", "z_min", "z_max"}) add(f, v1::FREE);
  v1::MechanicsConfig c = protocol::default_mechanics_config();
  c.mutable_fibres()->set_modulus(0);
  c.mutable_fibres()->set_quadrature_points(80);
  c.mutable_viscoelastic()->set_enabled(false);
  *in->mutable_mechanics() = c;
  return e;
}
}  // namespace

TEST(MechanicsHandler, ADisplacedFaceStretchesTheGelAsTheClosedFormSays) {
  MechanicsHandler h(sprout_field_factory());
  ASSERT_TRUE(h.handle(grip_init(50, 0, "free")).has_init_reply());
  v1::Envelope solve;
  solve.mutable_mechanics_solve();
  for (int i = 0; i < 16; ++i) solve.mutable_mechanics_solve()->add_phi(0);
  for (int i = 0; i < 45; ++i) solve.mutable_mechanics_solve()->add_density(3.0);
  const v1::Envelope r = h.handle(solve);
  ASSERT_TRUE(r.has_mechanics_reply()) << r.DebugString().substr(0, 400);
  const auto& m = r.mechanics_reply();
  EXPECT_TRUE(m.report().converged()) << m.report().message();
  EXPECT_GT(m.report().newton_iterations(), 0u);
  const auto mesh = geometry::make_box_mesh({0, 0, 0}, {1000, 500, 500}, {4, 2, 2});
  for (std::size_t n = 0; n < mesh.node_count(); ++n) {
    EXPECT_NEAR(m.kinematics().displacement(3 * n), 0.05 * mesh.nodes[n](0), 1e-9 * 50) << n;
    EXPECT_NEAR(m.kinematics().displacement(3 * n + 1), 0.0, 1e-9 * 50) << n;
    EXPECT_NEAR(m.kinematics().displacement(3 * n + 2), 0.0, 1e-9 * 50) << n;
    EXPECT_NEAR(m.kinematics().jacobian(n), 1.05, 1e-10) << n;
  }
  for (auto n : mesh.find_face_set("x_max")->nodes) EXPECT_EQ(m.kinematics().displacement(3 * n), 50.0);
}

namespace {
// What the handler says to an Init: "accepted", or its INVALID_ARGUMENT reason.
std::string init_refusal(const v1::Envelope& init) {
  MechanicsHandler h(sprout_field_factory());
  try {
    h.handle(init);
  } catch (const protocol::ProtocolError& e) {
    EXPECT_EQ(e.code(), v1::INVALID_ARGUMENT);
    return e.what();
  }
  return "accepted";
}
}  // namespace

TEST(MechanicsHandler, ADisplacedFaceThatContradictsAnotherConstraintIsRefused) {
  // x_max's edge with y_min: the symmetry plane holds u_y at 0, the grip moves it by 5.
  EXPECT_NE(init_refusal(grip_init(50, 5, "symmetry")).find("is held at 0.000000 by one face set and displaced by 5.000000"),
            std::string::npos);
  EXPECT_EQ(init_refusal(grip_init(50, 0, "symmetry")), "accepted");  // no contradiction: u_y = 0 on both
  v1::Envelope short_grip = grip_init(50, 0, "free");
  short_grip.mutable_init()->mutable_boundary(1)->mutable_displacement()->RemoveLast();
  EXPECT_NE(init_refusal(short_grip).find("init.boundary['x_max'].displacement: DISPLACED needs 3 finite values"),
            std::string::npos);
  v1::Envelope fixed_with_values = grip_init(50, 0, "free");
  fixed_with_values.mutable_init()->mutable_boundary(0)->add_displacement(1);
  EXPECT_NE(init_refusal(fixed_with_values).find("only a DISPLACED face has one"), std::string::npos);
}

TEST(MechanicsHandler, TiltedMirrorPlanesAreCheckedAtInit) {
  auto refusal = [](const std::function<void(v1::Init&)>& spoil) {
    v1::Envelope e = mechanics::testing::coarse_lac_init(small_config());
    spoil(*e.mutable_init());
    return init_refusal(e);
  };
  auto tilt = [](v1::SymmetryPlane* p, double nx, double ny, double nz) {
    p->clear_normal();
    for (double v : {nx, ny, nz}) p->add_normal(v);
  };
  // Plane 0 turned towards y: no longer orthogonal to plane 1 (y = 2750).
  EXPECT_NE(refusal([&](v1::Init& in) { tilt(in.mutable_symmetry_planes(0), 0.8, 0.6, 0); })
                .find("symmetry_planes: planes 0 and 1 are not orthogonal"),
            std::string::npos);
  EXPECT_NE(refusal([&](v1::Init& in) { tilt(in.mutable_symmetry_planes(0), 2, 0, 0); }).find("a unit vector"),
            std::string::npos);
  EXPECT_NE(refusal([&](v1::Init& in) { in.mutable_symmetry_planes(0)->add_normal(1); }).find("3 finite values"),
            std::string::npos);
  // The same x plane written as a normal: accepted.
  EXPECT_EQ(refusal([&](v1::Init& in) {
              tilt(in.mutable_symmetry_planes(0), 1, 0, 0);
              in.mutable_symmetry_planes(0)->set_offset(10250);
            }),
            "accepted");
}
