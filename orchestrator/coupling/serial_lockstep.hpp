#pragma once
// The serial explicit lockstep of model.md §6: growth first, then mechanics on growth's result,
// once per step, no iteration between them. Per step, in this order:
//
//   step 0     GrowthStep [0, 0], no kinematics (apply only: the seeded network, φ, ρ)
//              solves_per_step × MechanicsSolve(t 0, no sprouts, φ, ρ)   the initial no-load solve
//   step n     GrowthStep [t_{n-1}, t_n] with the kinematics of step n-1's solves
//   (1 .. N)   solves_per_step × MechanicsSolve(t_n, the step's sprouts, φ, ρ)
//   step N+1   GrowthStep [t_N, t_N] with step N's kinematics (apply only: the final network is
//              deformed too), no solve
//
// With solves_per_step > 1 the next GrowthStep gets the last solve's totals (u, F, J) and the sum
// of the increments Δu over the step's solves: growth convects by the motion since it last saw
// kinematics.
#include "orchestrator/coupling/coupling_scheme.hpp"

namespace angio::orchestrator {

class SerialLockstep final : public CouplingScheme {
 public:
  // step_times: t_1 .. t_N (days); solves_per_step >= 1 (std::invalid_argument otherwise).
  SerialLockstep(std::vector<double> step_times, std::uint32_t solves_per_step);
  void run_from(CoupledServices& services, StepListener& listener, std::uint32_t first_step) override;
  void replay(const StepResult& result) override;

 private:
  void advance(CoupledServices& services, StepListener& listener, const Step& step);
  v1::GrowthStep growth_request(const Step& step, bool include_network) const;
  std::vector<v1::MechanicsReply> solve(CoupledServices& services, const Step& step,
                                        const v1::GrowthReply& growth, bool with_stress);
  void carry(const std::vector<v1::MechanicsReply>& solves);

  std::vector<double> times_;
  std::uint32_t solves_per_step_;
  v1::Kinematics kinematics_;  // of the last step's solves, for the next GrowthStep
  bool have_kinematics_ = false;
};

}  // namespace angio::orchestrator
