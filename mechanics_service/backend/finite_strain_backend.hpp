#pragma once
// The paper's mechanics: finite-strain hex8 FE, total Lagrangian, Newton with line search and
// cut-back (mechanics_backend.hpp gives the call order and failure rules). With `linearised` it is
// the SmallStrainBackend: one Newton step per solve from the last state (a linear solve with the
// tangent there), accepted as it is.
#include <memory>

#include "mechanics_service/backend/mechanics_backend.hpp"

namespace angio::mechanics {

class FiniteStrainBackend final : public MechanicsBackend {
 public:
  FiniteStrainBackend(ActiveStressFactory factory, bool linearised = false);
  ~FiniteStrainBackend() override;
  std::string name() const override { return linearised_ ? "small_strain" : "finite_strain"; }
  void initialise(const MechanicsSetup& setup, const MechanicsParameters& parameters) override;
  MechanicsResult solve(const MechanicsLoads& loads, double dt_seconds) override;
  std::string checkpoint() const override;
  void restore(const std::string& state) override;

  // Verification access: the committed total displacement and the passive Cauchy stress at a
  // Gauss point of it.
  const std::vector<double>& displacement() const;
  Eigen::Matrix3d passive_cauchy_stress(std::size_t element, int gauss_point) const;

 private:
  struct State;
  ActiveStressFactory factory_;
  bool linearised_;
  std::unique_ptr<State> s_;
};

class NoMechanicsBackend final : public MechanicsBackend {
 public:
  std::string name() const override { return "none"; }
  void initialise(const MechanicsSetup& setup, const MechanicsParameters& parameters) override;
  MechanicsResult solve(const MechanicsLoads& loads, double dt_seconds) override;
  std::string checkpoint() const override;
  void restore(const std::string& state) override;

 private:
  std::size_t nodes_ = 0, elements_ = 0;
};

}  // namespace angio::mechanics
