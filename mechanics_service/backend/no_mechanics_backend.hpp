#pragma once
// The growth-only backend: u = 0, F = I, J = 1 whatever the loads (their sizes are still checked).
#include "mechanics_service/backend/mechanics_backend.hpp"

namespace angio::mechanics {

class NoMechanicsBackend final : public MechanicsBackend {
 public:
  std::string name() const override { return "none"; }
  void initialise(const MechanicsSetup& setup, const MechanicsParameters& parameters) override;
  MechanicsResult solve(const MechanicsLoads& loads, double dt_seconds) override;
  void save(angiocosim::v1::MechanicsState&) const override {}  // nothing but the backend name
  void load(const angiocosim::v1::MechanicsState&) override {}

 private:
  std::size_t nodes_ = 0, elements_ = 0;
};

}  // namespace angio::mechanics
