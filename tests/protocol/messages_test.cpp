// Every message of protocol v1 survives a round trip, and the receiver's checks reject what
// they must with a reason.
#include <gtest/gtest.h>
#include <google/protobuf/util/message_differencer.h>

#include <random>

#include "geometry/hex_mesh.hpp"
#include "protocol/defaults.hpp"
#include "protocol/envelope.hpp"
#include "protocol/mesh_codec.hpp"

using namespace angio::protocol;
using google::protobuf::util::MessageDifferencer;

namespace {

v1::Envelope header() {
  v1::Envelope e;
  e.set_protocol_version(kProtocolVersion);
  e.set_run_id("run-1");
  e.set_step(3);
  e.set_iteration(1);
  e.set_sender(v1::ORCHESTRATOR);
  e.set_sequence(42);
  e.mutable_timing()->set_compute_seconds(0.25);
  return e;
}

v1::Kinematics kinematics() {
  v1::Kinematics k;
  for (int i = 0; i < 6; ++i) k.add_displacement_increment(0.1 * i), k.add_displacement(-0.2 * i);
  for (int i = 0; i < 18; ++i) k.add_deformation_gradient(i % 4 == 0 ? 1.0 : 1e-3 * i);
  k.add_jacobian(1.01), k.add_jacobian(0.99);
  return k;
}

// One fully populated envelope per body kind.
std::vector<v1::Envelope> every_message() {
  std::vector<v1::Envelope> all;
  auto add = [&](auto fill) { v1::Envelope e = header(); fill(e); all.push_back(e); };
  const auto mesh = angio::geometry::make_box_mesh({0, 0, 0}, {2, 1, 1}, {2, 1, 1});
  add([&](v1::Envelope& e) {
    auto* i = e.mutable_init();
    *i->mutable_mesh() = to_proto(mesh);
    auto* b = i->add_boundary(); b->set_face_set("x_min"); b->set_kind(v1::FIXED);
    auto* s = i->add_symmetry_planes(); s->set_axis(0); s->set_coordinate(2);
    i->set_seed(12345);
    *i->mutable_growth() = default_growth_config();
  });
  add([&](v1::Envelope& e) { e.mutable_init()->set_seed(1); *e.mutable_init()->mutable_mechanics() = default_mechanics_config(); });
  add([&](v1::Envelope& e) {
    auto* r = e.mutable_init_reply();
    r->set_service_name("angio-growth"); r->set_service_version("0.1"); r->set_backend("angio3d");
    r->add_capabilities("checkpoint"); r->set_node_count(12); r->set_element_count(2);
  });
  add([&](v1::Envelope& e) {
    auto* g = e.mutable_growth_step();
    g->set_time_begin(1.5); g->set_time_end(2.0); *g->mutable_kinematics() = kinematics();
    g->set_include_network(true); g->set_include_fields(true);
  });
  add([&](v1::Envelope& e) {
    auto* g = e.mutable_growth_reply();
    for (double v : {1.0, 2.0, 3.0}) g->mutable_sprouts()->add_positions(v), g->mutable_sprouts()->add_directions(v / 3.7416573867739413);
    g->add_phi(0.01); g->add_phi(0.02); g->add_density(3.0);
    auto* s = g->mutable_statistics();
    s->set_time(2.0); s->set_active_tips(7); s->set_segments(20); s->set_total_length(842.5);
    s->set_alignment_bin_width_deg(45); s->add_alignment_histogram(0.4); s->add_alignment_histogram(0.6);
    auto* n = g->mutable_network();
    for (double v : {0.0, 0.0, 0.0, 1.0, 1.0, 1.0}) n->add_points(v);
    n->add_segments(0); n->add_segments(1); n->add_vessel_id(4); n->add_age(0.5); n->add_angle_to_x_deg(54.7);
    g->add_fibril_direction(1.0); g->add_fibril_direction(0.0); g->add_fibril_direction(0.0);
  });
  add([&](v1::Envelope& e) {
    auto* m = e.mutable_mechanics_solve();
    m->set_time(2.0);
    m->mutable_sprouts()->add_positions(5.0); m->mutable_sprouts()->add_directions(1.0);
    m->add_phi(0.01); m->add_density(2.9);
  });
  add([&](v1::Envelope& e) {
    auto* m = e.mutable_mechanics_reply();
    *m->mutable_kinematics() = kinematics();
    auto* r = m->mutable_report();
    r->set_converged(true); r->set_newton_iterations(4); r->add_residual_norms(1); r->add_residual_norms(1e-9);
    r->add_displacement_norms(1); r->set_linear_solver("cholmod"); r->set_min_jacobian(0.97); r->set_min_jacobian_element(3);
    m->add_active_stress_magnitude(1e-9); m->add_element_jacobian(0.98);
  });
  add([&](v1::Envelope& e) { e.mutable_checkpoint(); });
  add([&](v1::Envelope& e) { e.mutable_checkpoint_reply()->set_format("angio-growth/1"); e.mutable_checkpoint_reply()->set_state(std::string("\0\1\2", 3)); });
  add([&](v1::Envelope& e) { e.mutable_restore()->set_format("angio-growth/1"); e.mutable_restore()->set_state("xyz"); });
  add([&](v1::Envelope& e) { e.mutable_restore_reply()->set_step(3); });
  add([&](v1::Envelope& e) { e.mutable_heartbeat()->set_elapsed_seconds(1.5); e.mutable_heartbeat()->set_activity("newton 2"); });
  add([&](v1::Envelope& e) { e.mutable_error()->set_code(v1::SOLVE_FAILED); e.mutable_error()->set_reason("diverged"); });
  add([&](v1::Envelope& e) { e.mutable_shutdown()->set_reason("done"); });
  add([&](v1::Envelope& e) { e.mutable_shutdown_reply(); });
  return all;
}

}  // namespace

TEST(Messages, EveryBodyKindRoundTrips) {
  const auto all = every_message();
  std::set<std::string> kinds;
  for (const auto& e : all) {
    const std::string bytes = e.SerializeAsString();
    const v1::Envelope back = parse_envelope(bytes);
    EXPECT_TRUE(MessageDifferencer::Equals(e, back)) << body_kind(e);
    EXPECT_EQ(back.SerializeAsString(), bytes) << body_kind(e);
    kinds.insert(body_kind(e));
  }
  // Every member of the oneof is covered: the descriptor knows how many there are.
  EXPECT_EQ(kinds.size(), std::size_t(v1::Envelope::descriptor()->oneof_decl(0)->field_count()));
}

TEST(Messages, RequestsAndTheirReplies) {
  for (const auto& e : every_message()) {
    if (!is_request(e)) continue;
    EXPECT_NE(expected_reply(e.body_case()), v1::Envelope::BODY_NOT_SET) << body_kind(e);
  }
  EXPECT_EQ(expected_reply(v1::Envelope::kMechanicsSolve), v1::Envelope::kMechanicsReply);
}

namespace {
void expect_rejected(const std::string& bytes, v1::ErrorCode code, const std::string& reason_part) {
  try {
    parse_envelope(bytes);
    ADD_FAILURE() << "accepted " << bytes.size() << " bytes";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.code(), code);
    EXPECT_NE(std::string(e.what()).find(reason_part), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(Messages, VersionMismatchIsRejectedWithReason) {
  v1::Envelope e = every_message()[3];
  e.set_protocol_version(2);
  expect_rejected(e.SerializeAsString(), v1::VERSION_MISMATCH, "protocol version 2");
}

TEST(Messages, TruncatedMessagesAreRejected) {
  const std::string bytes = every_message()[4].SerializeAsString();  // a growth reply with packed fields
  int rejected = 0;
  for (std::size_t n = 1; n < bytes.size(); ++n) {
    try {
      parse_envelope(bytes.substr(0, n));
    } catch (const ProtocolError& e) {
      ++rejected;
      EXPECT_FALSE(std::string(e.what()).empty());
    }
  }
  // A prefix can be a valid message only when it ends exactly on a field boundary before the body;
  // those lack a body and are rejected too, so every prefix must fail.
  EXPECT_EQ(rejected, int(bytes.size()) - 1);
  expect_rejected("", v1::MALFORMED, "empty");
}

TEST(Messages, RandomBytesAreRejected) {
  std::mt19937 rng(2026);
  int accepted = 0;
  for (int t = 0; t < 2000; ++t) {
    std::string bytes(1 + rng() % 200, '\0');
    for (auto& c : bytes) c = static_cast<char>(rng());
    try {
      const auto e = parse_envelope(bytes);
      // Not impossible by chance, but then it must really be a well-formed v1 envelope.
      EXPECT_EQ(e.protocol_version(), kProtocolVersion);
      ++accepted;
    } catch (const ProtocolError& e) {
      EXPECT_TRUE(e.code() == v1::MALFORMED || e.code() == v1::VERSION_MISMATCH) << e.what();
    }
  }
  EXPECT_LT(accepted, 5);
}

TEST(MeshCodec, RoundTripAndValidation) {
  const auto mesh = angio::geometry::make_box_mesh({0, 0, 0}, {10250, 2750, 1500}, {28, 7, 4});
  const auto back = from_proto(to_proto(mesh));
  ASSERT_EQ(back.nodes.size(), mesh.nodes.size());
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i) EXPECT_EQ(back.nodes[i], mesh.nodes[i]);
  EXPECT_EQ(back.elements, mesh.elements);
  ASSERT_EQ(back.face_sets.size(), 6u);
  EXPECT_EQ(back.face_sets[3].quads, mesh.face_sets[3].quads);
  EXPECT_EQ(back.divisions, mesh.divisions);

  v1::Mesh bad = to_proto(mesh);
  bad.set_hex_connectivity(5, 999999);
  EXPECT_THROW(from_proto(bad), ProtocolError);
  bad = to_proto(mesh);
  bad.add_node_coordinates(1.0);
  try {
    from_proto(bad);
    ADD_FAILURE();
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.code(), v1::INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("node_coordinates"), std::string::npos);
  }
}
