#include "orchestrator/coupling/serial_lockstep.hpp"

#include <algorithm>
#include <stdexcept>

#include "protocol/kinematics_reference.hpp"

namespace angio::orchestrator {

SerialLockstep::SerialLockstep(std::vector<double> step_times, std::uint32_t solves_per_step)
    : times_(std::move(step_times)), solves_per_step_(solves_per_step) {
  if (solves_per_step_ == 0) throw std::invalid_argument("SerialLockstep: solves_per_step is 0");
}

void SerialLockstep::run_from(CoupledServices& services, StepListener& listener,
                              std::uint32_t first_step) {
  if (first_step == 0) advance(services, listener, {StepKind::kInitial, 0, 0.0, 0.0});
  const auto n_steps = static_cast<std::uint32_t>(times_.size());
  for (std::uint32_t n = std::max(first_step, 1u); n <= n_steps; ++n)
    advance(services, listener, {StepKind::kCoupled, n, n == 1 ? 0.0 : times_[n - 2], times_[n - 1]});
  const double t_end = n_steps == 0 ? 0.0 : times_.back();
  if (first_step <= n_steps + 1)
    advance(services, listener, {StepKind::kFinal, n_steps + 1, t_end, t_end});
}

// What run() keeps of a step is the kinematics of its solves, for the next GrowthStep.
void SerialLockstep::replay(const StepResult& result) {
  if (!result.solves.empty()) carry(result.solves);
}

// The step's solves folded (protocol/kinematics_reference.hpp: the one fold, which slim traces
// rely on): the increments add up, the totals are the latest.
void SerialLockstep::carry(const std::vector<v1::MechanicsReply>& solves) {
  std::vector<const v1::Kinematics*> k;
  for (const auto& s : solves) k.push_back(&s.kinematics());
  kinematics_ = protocol::step_kinematics(k);
  have_kinematics_ = true;
}

void SerialLockstep::advance(CoupledServices& services, StepListener& listener,
                             const Step& step) {
  listener.step_started(step);
  const bool frame = listener.needs_network(step);
  const v1::GrowthReply growth = services.grow(step.index, growth_request(step, frame));
  // A frame shows the step's last solve; the final step's frame (it has no solve) the last step's.
  const bool with_stress = frame || step.index == times_.size();
  std::vector<v1::MechanicsReply> solves;
  if (step.kind != StepKind::kFinal) solves = solve(services, step, growth, with_stress);
  listener.step_completed({step, growth, solves});
}

v1::GrowthStep SerialLockstep::growth_request(const Step& step, bool include_network) const {
  v1::GrowthStep request;
  request.set_time_begin(step.time_begin);
  request.set_time_end(step.time_end);
  if (have_kinematics_) *request.mutable_kinematics() = kinematics_;
  request.set_include_network(include_network);
  request.set_include_fields(include_network);
  return request;
}

std::vector<v1::MechanicsReply> SerialLockstep::solve(CoupledServices& services, const Step& step,
                                                      const v1::GrowthReply& growth, bool with_stress) {
  std::vector<v1::MechanicsReply> solves;
  for (std::uint32_t i = 0; i < solves_per_step_; ++i) {
    v1::MechanicsSolve request;
    request.set_time(step.time_end);
    // Each solve covers an equal share of the step (the physical viscoelastic scheme integrates
    // over it); the initial step covers no time.
    request.set_time_step((step.time_end - step.time_begin) / solves_per_step_);
    // The initial solve is the no-load state: the seeded sprouts pull only from step 1 on.
    if (step.kind == StepKind::kCoupled) *request.mutable_sprouts() = growth.sprouts();
    *request.mutable_phi() = growth.phi();
    *request.mutable_density() = growth.density();
    request.set_include_stress(with_stress && i + 1 == solves_per_step_);  // a frame shows the last solve
    solves.push_back(services.solve(step.index, i, std::move(request)));
  }
  carry(solves);
  return solves;
}

}  // namespace angio::orchestrator
