// Conformance of a mechanics backend to protocol v1 (docs/protocol.md), through the process
// boundary exactly as the orchestrator sees it. Parameterised over the backend names; every
// built-in backend must pass, and so must any replacement named by ANGIO_CONFORMANCE_COMMAND.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>

#include "orchestrator/supervision/child_process.hpp"
#include "geometry/probes.hpp"
#include "protocol/defaults.hpp"
#include "protocol/mesh_codec.hpp"
#include "protocol/service_client.hpp"

using namespace angio;
using namespace angio::protocol;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::vector<std::string> backends() {
  const char* env = std::getenv("ANGIO_CONFORMANCE_BACKENDS");
  return split(env ? env : "finite_strain small_strain none");
}

// A small LAC-like gel: x_min clamped, the max faces symmetry planes, the rest free.
const geometry::HexMesh& small_mesh() {
  static const auto mesh = geometry::make_box_mesh({0, 0, 0}, {1200, 600, 400}, {4, 2, 2});
  return mesh;
}

class Backend {
 public:
  explicit Backend(const std::string& backend) : backend_(backend) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("angio-conf-" + std::to_string(::getpid()) + "-" + std::to_string(counter_++));
    std::filesystem::create_directories(dir);
    dir_ = dir.string();
    endpoint_ = "ipc://" + dir_ + "/mechanics.sock";
    const char* cmd = std::getenv("ANGIO_CONFORMANCE_COMMAND");
    std::vector<std::string> argv = cmd ? split(cmd) : std::vector<std::string>{ANGIO_MECHANICS_EXE, "--bind"};
    argv.push_back(endpoint_);
    process_ = std::make_unique<orchestrator::ChildProcess>(argv, dir_ + "/mechanics.log");
    ClientOptions o;
    o.endpoint = endpoint_;
    o.channel = "mechanics";
    o.silence_timeout_seconds = 10;
    o.call_timeout_seconds = 120;
    connect(o);
  }
  ~Backend() {
    client_.reset();
    if (process_->running()) process_->terminate(1.0);
    std::filesystem::remove_all(dir_);
  }

  v1::Envelope call(v1::Envelope e, std::uint32_t step, std::uint32_t it = 0) { return client_->call(std::move(e), step, it); }
  // A call expected to fail with an Error reply: returns its code; the client goes on.
  v1::ErrorCode call_error(v1::Envelope e, std::uint32_t step) {
    try {
      client_->call(std::move(e), step, 0);
    } catch (const RemoteError& r) {
      return r.error().code();  // the same client goes on: the session is its connection's
    }
    return v1::ERROR_CODE_UNSPECIFIED;
  }
  v1::InitReply init() {
    v1::Envelope e;
    auto* i = e.mutable_init();
    *i->mutable_mesh() = to_proto(small_mesh());
    for (const auto& [name, kind] : std::vector<std::pair<std::string, v1::BoundaryKind>>{
             {"x_min", v1::FIXED}, {"y_min", v1::FREE}, {"z_min", v1::FREE},
             {"x_max", v1::SYMMETRY}, {"y_max", v1::SYMMETRY}, {"z_max", v1::SYMMETRY}}) {
      auto* b = i->add_boundary();
      b->set_face_set(name);
      b->set_kind(kind);
    }
    for (int a = 0; a < 3; ++a) {
      auto* p = i->add_symmetry_planes();
      p->set_axis(a);
      p->set_coordinate(small_mesh().face_sets[2 * a + 1].plane_coordinate);
    }
    i->set_seed(7);
    *i->mutable_mechanics() = default_mechanics_config();
    i->mutable_mechanics()->set_backend(backend_);
    i->mutable_mechanics()->mutable_fibres()->set_quadrature_points(80);  // keep each solve quick
    return call(e, 0).init_reply();
  }
  orchestrator::ChildProcess& process() { return *process_; }

 private:
  // One client for the backend's life: its session belongs to this connection (docs/protocol.md).
  void connect(const ClientOptions& o) {
    client_ = std::make_unique<ServiceClient>(context_, o, "conformance");
    client_->set_wait_hook([this] {
      if (auto s = process_->poll()) throw std::runtime_error("backend " + s->describe() + "\n" + process_->log_tail());
    });
  }
  static inline int counter_ = 0;
  std::string backend_, dir_, endpoint_;
  zmq::context_t context_;
  std::unique_ptr<orchestrator::ChildProcess> process_;
  std::unique_ptr<ServiceClient> client_;
};

// Sprouts spread through the small gel, pulling towards its centre; strong enough to deform it.
v1::Envelope solve_request(int sprouts, double time_days) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  v1::Envelope e;
  auto* s = e.mutable_mechanics_solve();
  s->set_time(time_days);
  s->set_time_step(0.125);  // days: the growth time a solve covers, as the coupling sends it
  for (int k = 0; k < sprouts; ++k) {
    const double x[3] = {100 + 1000 * u(rng), 50 + 500 * u(rng), 50 + 300 * u(rng)};
    double d[3] = {u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
    const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int a = 0; a < 3; ++a) s->mutable_sprouts()->add_positions(x[a]), s->mutable_sprouts()->add_directions(d[a] / n);
  }
  for (std::size_t i = 0; i < small_mesh().element_count(); ++i) s->add_phi(0.01);
  for (std::size_t i = 0; i < small_mesh().node_count(); ++i) s->add_density(3.0);
  return e;
}

double max_abs(const google::protobuf::RepeatedField<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

class MechanicsConformance : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(MechanicsConformance, HandshakeNamesTheBackendAndEchoesTheMesh) {
  Backend b(GetParam());
  const auto r = b.init();
  EXPECT_EQ(r.node_count(), small_mesh().node_count());
  EXPECT_EQ(r.element_count(), small_mesh().element_count());
  EXPECT_FALSE(r.service_name().empty());
  if (!std::getenv("ANGIO_CONFORMANCE_COMMAND")) {
    EXPECT_EQ(r.backend(), GetParam());
  }
}

TEST_P(MechanicsConformance, UnloadedSolveIsTheIdentity) {
  Backend b(GetParam());
  b.init();
  const auto r = b.call(solve_request(0, 0.0), 0).mechanics_reply();
  const std::size_t n = small_mesh().node_count();
  ASSERT_TRUE(r.report().converged());
  ASSERT_EQ(std::size_t(r.kinematics().displacement_size()), 3 * n);
  ASSERT_EQ(std::size_t(r.kinematics().displacement_increment_size()), 3 * n);
  ASSERT_EQ(std::size_t(r.kinematics().deformation_gradient_size()), 9 * n);
  ASSERT_EQ(std::size_t(r.kinematics().jacobian_size()), n);
  EXPECT_LT(max_abs(r.kinematics().displacement()), 1e-12);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 9; ++k)
      EXPECT_NEAR(r.kinematics().deformation_gradient(9 * i + k), k % 4 == 0 ? 1.0 : 0.0, 1e-12);
    EXPECT_NEAR(r.kinematics().jacobian(i), 1.0, 1e-12);
  }
  EXPECT_EQ(std::size_t(r.element_jacobian_size()), small_mesh().element_count());
}

TEST_P(MechanicsConformance, LoadedSolvesAccumulateAndKeepTheClampedFace) {
  Backend b(GetParam());
  b.init();
  b.call(solve_request(0, 0.0), 0);
  const auto r1 = b.call(solve_request(30, 4.0), 1).mechanics_reply();
  const auto r2 = b.call(solve_request(30, 4.5), 2).mechanics_reply();
  ASSERT_TRUE(r1.report().converged());
  ASSERT_TRUE(r2.report().converged());
  const auto& u1 = r1.kinematics().displacement();
  const auto& u2 = r2.kinematics().displacement();
  const auto& du2 = r2.kinematics().displacement_increment();
  const double scale = std::max(max_abs(u2), 1e-300);
  for (int k = 0; k < u2.size(); ++k) EXPECT_NEAR(u2[k], u1[k] + du2[k], 1e-12 * scale) << k;
  for (auto node : small_mesh().find_face_set("x_min")->nodes)
    for (int a = 0; a < 3; ++a) EXPECT_EQ(u2[3 * node + a], 0.0);
  for (auto node : small_mesh().find_face_set("y_max")->nodes) EXPECT_EQ(u2[3 * node + 1], 0.0);
  if (GetParam() == "none") {
    EXPECT_EQ(max_abs(u2), 0.0);
  } else {
    EXPECT_GT(max_abs(u2), 0.0) << "30 sprouts at day 4 must move the gel";
  }
  EXPECT_EQ(geometry::box_contraction(small_mesh(), r2.kinematics().displacement())[0], 0.0);  // the long axis is clamped
}

TEST_P(MechanicsConformance, BadLoadsAreRejectedAndTheServiceGoesOn) {
  Backend b(GetParam());
  b.init();
  v1::Envelope bad = solve_request(3, 1.0);
  bad.mutable_mechanics_solve()->mutable_phi()->RemoveLast();
  EXPECT_EQ(b.call_error(bad, 1), v1::INVALID_ARGUMENT);
  bad = solve_request(3, 1.0);
  bad.mutable_mechanics_solve()->mutable_sprouts()->add_positions(1.0);
  EXPECT_EQ(b.call_error(bad, 2), v1::INVALID_ARGUMENT);
  EXPECT_TRUE(b.call(solve_request(3, 1.0), 3).mechanics_reply().report().converged());
  EXPECT_EQ(b.call_error(solve_request(3, 1.0), 2), v1::WRONG_STEP);
}

TEST_P(MechanicsConformance, DeterministicAcrossProcesses) {
  std::string first;
  for (int run = 0; run < 2; ++run) {
    Backend b(GetParam());
    b.init();
    b.call(solve_request(0, 0.0), 0);
    v1::Envelope r = b.call(solve_request(25, 4.0), 1);
    r.clear_timing();
    if (run == 0) first = r.SerializeAsString();
    else EXPECT_EQ(r.SerializeAsString(), first) << "same requests, different reply bytes";
  }
}

TEST_P(MechanicsConformance, RestoreContinuesExactly) {
  Backend b(GetParam());
  b.init();
  b.call(solve_request(0, 0.0), 0);
  b.call(solve_request(20, 3.5), 1);
  v1::Envelope ck;
  ck.mutable_checkpoint();
  const auto saved = b.call(ck, 1).checkpoint_reply();
  EXPECT_FALSE(saved.format().empty());
  v1::Envelope r2 = b.call(solve_request(20, 4.0), 2);
  b.call(solve_request(20, 4.5), 3);
  v1::Envelope restore;
  restore.mutable_restore()->set_format(saved.format());
  restore.mutable_restore()->set_state(saved.state());
  EXPECT_EQ(b.call(restore, 3).restore_reply().step(), 1u);
  v1::Envelope again = b.call(solve_request(20, 4.0), 2);
  r2.clear_timing();
  again.clear_timing();
  r2.clear_sequence();
  again.clear_sequence();
  EXPECT_EQ(again.SerializeAsString(), r2.SerializeAsString());
}

TEST_P(MechanicsConformance, ShutdownEndsTheProcessCleanly) {
  Backend b(GetParam());
  b.init();
  v1::Envelope s;
  s.mutable_shutdown()->set_reason("conformance");
  EXPECT_TRUE(b.call(s, 0).has_shutdown_reply());
  const auto status = b.process().wait_for(5.0);
  ASSERT_TRUE(status.has_value()) << "still running after Shutdown";
  EXPECT_FALSE(status->signaled);
  EXPECT_EQ(status->code, 0);
}

INSTANTIATE_TEST_SUITE_P(Backends, MechanicsConformance, ::testing::ValuesIn(backends()),
                         [](const auto& info) { return info.param; });
