#pragma once
// The linearised mechanics: one linear solve per mechanics solve with the tangent at the last
// state (full load, no iteration), accepted as it is. Same gel, loads, outputs and checkpoint as
// the finite-strain backend (both own a GelModel); σ_A is the true field on every residual and
// there is no warm start.
#include <memory>

#include "mechanics_service/backend/mechanics_backend.hpp"

namespace angio::mechanics {

class GelModel;

class SmallStrainBackend final : public MechanicsBackend {
 public:
  explicit SmallStrainBackend(ActiveStressFactory factory);
  ~SmallStrainBackend() override;
  std::string name() const override { return "small_strain"; }
  void initialise(const MechanicsSetup& setup, const MechanicsParameters& parameters) override;
  MechanicsResult solve(const MechanicsLoads& loads, double dt_seconds) override;
  void save(angiocosim::v1::MechanicsState& state) const override;
  void load(const angiocosim::v1::MechanicsState& state) override;

 private:
  GelModel& gel() const;

  ActiveStressFactory factory_;
  std::unique_ptr<GelModel> gel_;
};

}  // namespace angio::mechanics
