#pragma once
// The gel as both mechanics backends see it (finite strain and small strain differ only in how
// they solve the equations): the FE machinery built at initialise(), the committed state (total
// u, the viscoelastic history in the assembly, the solve count) and the steps of a solve they
// share: prepare the loads, build σ_A, set the solve up, report, commit, compute the outputs.
// Internal to backend/; the backends own one by composition.
#include <array>
#include <chrono>
#include <memory>
#include <vector>

#include "mechanics_service/backend/mechanics_backend.hpp"
#include "mechanics_service/fe/finite_strain_assembly.hpp"
#include "mechanics_service/fe/linearised_active_stress.hpp"
#include "mechanics_service/solver/reduced_tangent.hpp"

namespace angio::mechanics {

// One solve's loads, validated: φ per element, ρ per node, sprouts with unit directions, S(t)
// and the active scale S(t) s_ρ(ρ(x_q)) per Gauss point.
struct SolveLoads {
  std::vector<double> phi, density;
  std::vector<Sprout> sprouts;
  bool include_stress = false;
  double ramp = 1;
  std::vector<double> scale;
};

// The FE equations on the free dofs of one solve. Constrained dofs follow the continuation:
// u_c(λ) = u_c,start + λ (u_c,prescribed − u_c,start).
class FeProblem final : public NonlinearProblem {
 public:
  FeProblem(FiniteStrainAssembly& a, const DirichletConstraints& c, ReducedTangent& k,
            const std::vector<double>& u_start, PhaseTimes& times);

  Eigen::Index size() const override { return Eigen::Index(c_.free_count()); }
  const Eigen::SparseMatrix<double>& tangent() const override { return k_.matrix(); }
  bool tangent_symmetric() const override { return symmetric_; }
  ProblemEvaluation evaluate(const Eigen::VectorXd& x, double load, bool with_tangent,
                             Eigen::VectorXd& r) override;

  std::vector<double> full(const Eigen::VectorXd& x, double load = 1.0) const;  // all dofs
  Eigen::VectorXd free_dofs_of(const std::vector<double>& u) const;              // the free ones of u
  std::vector<Vec3> gauss_points(const Eigen::VectorXd& x) const;  // current positions at λ = 1
  Eigen::VectorXd local_residual(const Eigen::VectorXd& global) const;
  Eigen::VectorXd local_magnitude(const Eigen::VectorXd& global) const;

 private:
  FiniteStrainAssembly& a_;
  const DirichletConstraints& c_;
  ReducedTangent& k_;
  const std::vector<double>& u_start_;
  PhaseTimes& times_;
  bool symmetric_ = true;
};

class GelModel {
 public:
  // Validates the mesh and the parameters (std::invalid_argument naming the first bad one).
  GelModel(const MechanicsSetup& setup, const MechanicsParameters& parameters);
  GelModel(const GelModel&) = delete;  // the FE machinery refers to setup_.mesh
  GelModel& operator=(const GelModel&) = delete;

  SolveLoads prepare_loads(const MechanicsLoads& loads) const;
  // The solve's σ_A behind the decorator (null without sprouts or with a = 0); linearise = false
  // keeps it the true field on every residual.
  std::unique_ptr<LinearisedActiveStress> active_stress(const SolveLoads& loads, const ActiveStressFactory& factory,
                                                        bool linearise, PhaseTimes& times) const;
  // Hands the loads to the assembly and starts the viscoelastic step from the committed state.
  FeProblem begin_solve(const SolveLoads& loads, const ActiveStressSource* field, double dt, PhaseTimes& times);
  // The Newton report and σ_A counters as the SolverReport (converged or not).
  void report(const NewtonReport& newton, const LinearisedActiveStress* field, MechanicsResult& out) const;
  // A converged solve's end state becomes the committed one: history H_n, u, Δu into out; with
  // loads.include_stress first the passive part of the element stress (it needs H_{n−1}).
  void commit(const SolveLoads& loads, const std::vector<double>& u_new, MechanicsResult& out);
  // Kinematics, ‖σ_A‖ at the element centres and the contraction of the committed state.
  void outputs(const SolveLoads& loads, const LinearisedActiveStress* field, MechanicsResult& out) const;

  // Checkpoint: the committed state (the solve count, u, H per Gauss point; S_e,n−1 is
  // recomputed from u by the next solve) into and from the message. load() checks the sizes
  // and that every value is finite before it changes anything.
  void save(angiocosim::v1::MechanicsState& state) const;
  void load(const angiocosim::v1::MechanicsState& state);

  const MechanicsParameters& parameters() const { return parameters_; }
  const std::vector<double>& displacement() const { return u_; }
  const FiniteStrainAssembly& assembly() const { return *assembly_; }
  LinearSolver& linear() { return *linear_; }

 private:
  void element_active_stress(const SolveLoads& loads, const ActiveStressSource& field, MechanicsResult& out) const;

  MechanicsSetup setup_;
  MechanicsParameters parameters_;
  std::unique_ptr<DirichletConstraints> constraints_;
  std::unique_ptr<FiniteStrainAssembly> assembly_;
  std::unique_ptr<ReducedTangent> tangent_;
  std::unique_ptr<LinearSolver> linear_;  // kept across solves: the pattern never changes
  std::vector<double> u_;                 // committed total displacement
  std::uint64_t solves_ = 0;
};

// Wall seconds since t0 (the PhaseTimes).
double seconds_since(std::chrono::steady_clock::time_point t0);

}  // namespace angio::mechanics
