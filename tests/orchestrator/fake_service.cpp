// A stand-in growth or mechanics service for the orchestrator's tests, on the real service host.
// Its answers are simple closed forms so the tests can check what angio-run wrote:
//   growth:    at time t: 4 + round(10 t) active tips, segments = 2 × tips, φ = 1e-3 t per
//              element, ρ = 3 per node, a straight network of `segments` pieces along x.
//   mechanics: a uniform contraction u = -c t X (c = 0.01 per day), so ε_xx = ε_yy = ε_zz = c t,
//              F = (1 - c t) I, J = (1 - c t)³, Newton iterations = 1 + number of sprouts % 3.
// Failure switches (tests of supervision):
//   --crash-at-step N   abort() on the first work request of step N (a SIGABRT death)
//   --exit-at-step N    _exit(7) there
//   --stop-at-step N    raise(SIGSTOP) there: no reply, no heartbeat (a hung process)
//   --error-at-step N   answer with Error SOLVE_FAILED there
//   --sleep SECONDS     work this long on every work request (heartbeats keep flowing)
//   --spoil WHAT        send a well-formed reply with one wrong value at --spoil-at-step N
//                       (default 1), a reply the orchestrator must refuse: contraction_nan,
//                       active_stress_nan, element_jacobian_negative, residual_above_tolerance,
//                       displacement_inf (mechanics); phi_inf, phi_above_one,
//                       total_length_inf (growth)
//   --role growth|mechanics (required); the usual --bind/--endpoint-file/--heartbeat follow.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "protocol/service_host.hpp"

namespace v1 = ::angiocosim::v1;
using angio::protocol::ProtocolError;

namespace {

struct Faults {
  std::string role;
  long crash_at = -1, exit_at = -1, stop_at = -1, error_at = -1;
  double sleep = 0;
  std::string spoil;
  long spoil_at = 1;
};

constexpr double kContractionRate = 0.01;  // per day

struct State {
  std::vector<double> reference;  // node coordinates
  std::size_t elements = 0;
  std::uint64_t seed = 0;
};

void maybe_fail(const Faults& f, std::uint32_t step) {
  const long s = static_cast<long>(step);
  if (s == f.crash_at) std::abort();
  if (s == f.exit_at) ::_exit(7);
  if (s == f.stop_at) ::raise(SIGSTOP);
  if (s == f.error_at) throw ProtocolError(v1::SOLVE_FAILED, "fake failure at step " + std::to_string(step));
  if (f.sleep > 0) std::this_thread::sleep_for(std::chrono::duration<double>(f.sleep));
}

v1::Envelope init_reply(State& state, const v1::Init& init, const Faults& f) {
  state.reference.assign(init.mesh().node_coordinates().begin(), init.mesh().node_coordinates().end());
  state.elements = init.mesh().hex_connectivity_size() / 8;
  state.seed = init.seed();
  v1::Envelope reply;
  auto* r = reply.mutable_init_reply();
  r->set_service_name("fake-" + f.role);
  r->set_service_version("0");
  r->set_backend("fake");
  r->set_node_count(static_cast<std::uint32_t>(state.reference.size() / 3));
  r->set_element_count(static_cast<std::uint32_t>(state.elements));
  return reply;
}

v1::Envelope grow(const State& state, const v1::GrowthStep& g) {
  const double t = g.time_end();
  const std::uint32_t tips = 4 + static_cast<std::uint32_t>(std::lround(10 * t)) +
                             static_cast<std::uint32_t>(state.seed % 2);
  v1::Envelope reply;
  auto* r = reply.mutable_growth_reply();
  for (std::uint32_t i = 0; i < tips; ++i) {
    r->mutable_sprouts()->add_positions(10.0 * i);
    r->mutable_sprouts()->add_positions(5.0);
    r->mutable_sprouts()->add_positions(5.0);
    r->mutable_sprouts()->add_directions(1);
    r->mutable_sprouts()->add_directions(0);
    r->mutable_sprouts()->add_directions(0);
  }
  const std::size_t nodes = state.reference.size() / 3;
  for (std::size_t e = 0; e < state.elements; ++e) r->add_phi(1e-3 * t);
  for (std::size_t n = 0; n < nodes; ++n) r->add_density(3.0);
  auto* s = r->mutable_statistics();
  s->set_time(t);
  s->set_active_tips(tips);
  s->set_stress_sprouts(tips);
  s->set_segments(2 * tips);
  s->set_total_length(20.0 * tips);
  s->set_mean_phi(1e-3 * t);
  s->set_alignment_bin_width_deg(45);
  s->add_alignment_histogram(0.25);
  s->add_alignment_histogram(0.75);
  if (g.include_network()) {
    auto* net = r->mutable_network();
    for (std::uint32_t i = 0; i <= 2 * tips; ++i) {
      net->add_points(10.0 * i);
      net->add_points(1.0);
      net->add_points(2.0);
    }
    for (std::uint32_t i = 0; i < 2 * tips; ++i) {
      net->add_segments(i);
      net->add_segments(i + 1);
      net->add_vessel_id(i % 2);
      net->add_age(t);
      net->add_angle_to_x_deg(0);
    }
  }
  if (g.include_fields())
    for (std::size_t n = 0; n < nodes; ++n) {
      r->add_fibril_direction(1);
      r->add_fibril_direction(0);
      r->add_fibril_direction(0);
    }
  return reply;
}

v1::Envelope solve(const State& state, const v1::MechanicsSolve& m, double& last_strain) {
  if (m.phi_size() != static_cast<int>(state.elements))
    throw ProtocolError(v1::INVALID_ARGUMENT, "phi has " + std::to_string(m.phi_size()) + " values");
  const double strain = kContractionRate * m.time();
  const double stretch = 1 - strain;
  v1::Envelope reply;
  auto* r = reply.mutable_mechanics_reply();
  auto* k = r->mutable_kinematics();
  for (std::size_t i = 0; i < state.reference.size(); ++i) {
    k->add_displacement(-strain * state.reference[i]);
    k->add_displacement_increment(-(strain - last_strain) * state.reference[i]);
  }
  for (std::size_t n = 0; n < state.reference.size() / 3; ++n) {
    for (int a = 0; a < 9; ++a) k->add_deformation_gradient(a % 4 == 0 ? stretch : 0.0);
    k->add_jacobian(stretch * stretch * stretch);
  }
  for (std::size_t e = 0; e < state.elements; ++e) {
    r->add_element_jacobian(stretch * stretch * stretch);
    r->add_active_stress_magnitude(1e-12 * (m.sprouts().positions_size() / 3));
  }
  last_strain = strain;
  r->mutable_report()->set_converged(true);
  r->mutable_report()->set_newton_iterations(1 + (m.sprouts().positions_size() / 3) % 3);
  r->mutable_report()->set_linear_solver("none");
  return reply;
}

// One wrong value in an otherwise sound reply (the values issue 14 found recorded as valid).
void spoil(v1::Envelope& reply, const std::string& what) {
  const double nan = std::nan(""), inf = HUGE_VAL;
  if (reply.has_mechanics_reply()) {
    auto* r = reply.mutable_mechanics_reply();
    if (what == "jacobian_nan") r->mutable_kinematics()->set_jacobian(1, nan);
    else if (what == "active_stress_nan") r->set_active_stress_magnitude(0, nan);
    else if (what == "element_jacobian_negative") r->set_element_jacobian(0, -0.5);
    else if (what == "displacement_inf") r->mutable_kinematics()->set_displacement(4, inf);
    else if (what == "residual_above_tolerance") r->mutable_report()->add_residual_norms(0.9996);
  } else if (reply.has_growth_reply()) {
    auto* r = reply.mutable_growth_reply();
    if (what == "phi_inf") r->set_phi(0, inf);
    else if (what == "phi_above_one") r->set_phi(0, 1.5);
    else if (what == "total_length_inf") r->mutable_statistics()->set_total_length(inf);
  }
}

// Takes our own flags out of argv, leaving the service host's.
Faults take_faults(int& argc, char** argv) {
  Faults f;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "fake_service: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--role") f.role = value();
    else if (a == "--crash-at-step") f.crash_at = std::stol(value());
    else if (a == "--exit-at-step") f.exit_at = std::stol(value());
    else if (a == "--stop-at-step") f.stop_at = std::stol(value());
    else if (a == "--error-at-step") f.error_at = std::stol(value());
    else if (a == "--sleep") f.sleep = std::stod(value());
    else if (a == "--spoil") f.spoil = value();
    else if (a == "--spoil-at-step") f.spoil_at = std::stol(value());
    else argv[out++] = argv[i];
  }
  argc = out;
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  Faults faults = take_faults(argc, argv);
  if (faults.role != "growth" && faults.role != "mechanics") {
    std::cerr << "fake_service: --role growth|mechanics is required\n";
    return 2;
  }
  const auto sender = faults.role == "growth" ? v1::GROWTH : v1::MECHANICS;
  auto options = angio::protocol::parse_service_command_line(argc, argv, sender, "fake_service");
  State state;
  double last_strain = 0;
  const auto answer = [&](const v1::Envelope& request) -> v1::Envelope {
        switch (request.body_case()) {
          case v1::Envelope::kInit: return init_reply(state, request.init(), faults);
          case v1::Envelope::kGrowthStep:
            maybe_fail(faults, request.step());
            return grow(state, request.growth_step());
          case v1::Envelope::kMechanicsSolve:
            maybe_fail(faults, request.step());
            return solve(state, request.mechanics_solve(), last_strain);
          case v1::Envelope::kCheckpoint: {
            v1::Envelope reply;
            reply.mutable_checkpoint_reply()->set_format("fake/1");
            reply.mutable_checkpoint_reply()->set_state("step " + std::to_string(request.step()));
            return reply;
          }
          case v1::Envelope::kShutdown: {
            v1::Envelope reply;
            reply.mutable_shutdown_reply();
            return reply;
          }
          default:
            throw ProtocolError(v1::UNEXPECTED_MESSAGE, "fake service: " + angio::protocol::body_kind(request));
        }
  };
  return angio::protocol::run_service(
      options, [&](const v1::Envelope& request, const std::function<void(std::string)>&) {
        v1::Envelope reply = answer(request);
        if (!faults.spoil.empty() && static_cast<long>(request.step()) == faults.spoil_at) spoil(reply, faults.spoil);
        return reply;
      });
}
