#include "orchestrator/coupling/serial_lockstep.hpp"

#include <stdexcept>

namespace angio::orchestrator {

namespace {

// Folds one more solve of the same step into the kinematics growth will get: the increments add
// up, the totals are the latest.
void add_solve(v1::Kinematics& step_total, const v1::Kinematics& next) {
  auto* increment = step_total.mutable_displacement_increment();
  const auto& add = next.displacement_increment();
  if (increment->size() == add.size())
    for (int k = 0; k < add.size(); ++k) increment->Set(k, increment->Get(k) + add.Get(k));
  *step_total.mutable_displacement() = next.displacement();
  *step_total.mutable_deformation_gradient() = next.deformation_gradient();
  *step_total.mutable_jacobian() = next.jacobian();
}

}  // namespace

SerialLockstep::SerialLockstep(std::vector<double> step_times, std::uint32_t solves_per_step)
    : times_(std::move(step_times)), solves_per_step_(solves_per_step) {
  if (solves_per_step_ == 0) throw std::invalid_argument("SerialLockstep: solves_per_step is 0");
}

void SerialLockstep::run(CoupledServices& services, StepListener& listener) {
  advance(services, listener, {StepKind::kInitial, 0, 0.0, 0.0});
  const auto n_steps = static_cast<std::uint32_t>(times_.size());
  double t_prev = 0;
  for (std::uint32_t n = 1; n <= n_steps; ++n) {
    advance(services, listener, {StepKind::kCoupled, n, t_prev, times_[n - 1]});
    t_prev = times_[n - 1];
  }
  advance(services, listener, {StepKind::kFinal, n_steps + 1, t_prev, t_prev});
}

void SerialLockstep::advance(CoupledServices& services, StepListener& listener,
                             const Step& step) {
  listener.step_started(step);
  const v1::GrowthReply growth =
      services.grow(step.index, growth_request(step, listener.needs_network(step)));
  std::vector<v1::MechanicsReply> solves;
  if (step.kind != StepKind::kFinal) solves = solve(services, step, growth);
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
                                                      const v1::GrowthReply& growth) {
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
    solves.push_back(services.solve(step.index, i, std::move(request)));
    if (i == 0) kinematics_ = solves.back().kinematics();
    else add_solve(kinematics_, solves.back().kinematics());
  }
  have_kinematics_ = true;
  return solves;
}

}  // namespace angio::orchestrator
