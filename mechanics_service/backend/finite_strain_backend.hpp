#pragma once
// The paper's mechanics: finite-strain hex8 FE, total Lagrangian, Newton with line search and
// cut-back (mechanics_backend.hpp gives the call order and failure rules). A solve runs these
// steps (docs/mechanics.md, "Solver"):
//   prepare loads → predict (warm start) → Newton passes on the linearised σ_A, checked against
//   the true field and refreshed until exact enough → commit (viscoelastic history, u) → outputs.
// The σ_A speed-ups live in LinearisedActiveStress; the gel's shared steps in GelModel.
#include <memory>
#include <optional>

#include "mechanics_service/backend/mechanics_backend.hpp"

namespace angio::mechanics {

class FeProblem;
class GelModel;
class LinearisedActiveStress;

class FiniteStrainBackend final : public MechanicsBackend {
 public:
  explicit FiniteStrainBackend(ActiveStressFactory factory);
  ~FiniteStrainBackend() override;
  std::string name() const override { return "finite_strain"; }
  void initialise(const MechanicsSetup& setup, const MechanicsParameters& parameters) override;
  MechanicsResult solve(const MechanicsLoads& loads, double dt_seconds) override;
  void save(angiocosim::v1::MechanicsState& state) const override;
  void load(const angiocosim::v1::MechanicsState& state) override;

  // Verification access: the committed total displacement and the passive Cauchy stress at a
  // Gauss point of it.
  const std::vector<double>& displacement() const;
  Eigen::Matrix3d passive_cauchy_stress(std::size_t element, int gauss_point) const;

 private:
  GelModel& gel() const;
  NewtonReport solve_exact(FeProblem& problem, Eigen::VectorXd& x);
  NewtonReport solve_linearised(FeProblem& problem, LinearisedActiveStress& field, double ramp, Eigen::VectorXd& x,
                                SolverReport& report);
  std::optional<Eigen::VectorXd> predict(const FeProblem& problem, const Eigen::VectorXd& origin, double ramp) const;
  NewtonReport newton_passes(FeProblem& problem, LinearisedActiveStress& field, Eigen::VectorXd& x,
                             const Eigen::VectorXd& origin, bool warm, SolverReport& report);
  void remember_increment(const MechanicsResult& out, bool loaded, double ramp);

  ActiveStressFactory factory_;
  std::unique_ptr<GelModel> gel_;
  // Warm start: the last loaded solve's increment (empty when there is none) and its S(t).
  std::vector<double> last_increment_;
  double last_ramp_ = 0;
};

}  // namespace angio::mechanics
