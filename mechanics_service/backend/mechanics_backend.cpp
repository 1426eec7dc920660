#include "mechanics_service/backend/mechanics_backend.hpp"

#include <stdexcept>

#include "mechanics_service/backend/finite_strain_backend.hpp"
#include "mechanics_service/backend/no_mechanics_backend.hpp"
#include "mechanics_service/backend/small_strain_backend.hpp"
#include "protocol/checkpoint_blob.hpp"

namespace angio::mechanics {

namespace {
constexpr checkpoint::Format kFormat{kCheckpointKind, kCheckpointVersion};
}  // namespace

std::string MechanicsBackend::checkpoint(std::uint32_t step) const {
  angiocosim::v1::MechanicsState state;
  save(state);
  state.set_step(step);
  state.set_backend(name());
  return checkpoint::seal(state, kFormat);
}

std::uint32_t MechanicsBackend::restore(const std::string& bytes) {
  angiocosim::v1::MechanicsState state;
  checkpoint::open(bytes, kFormat, state);
  if (state.backend() != name())
    throw std::invalid_argument("mechanics checkpoint: a '" + state.backend() + "' backend state, this backend is '" +
                                name() + "'");
  load(state);
  return state.step();
}

std::unique_ptr<MechanicsBackend> make_backend(const std::string& name, ActiveStressFactory factory) {
  if (name.empty() || name == "finite_strain") return std::make_unique<FiniteStrainBackend>(std::move(factory));
  if (name == "small_strain") return std::make_unique<SmallStrainBackend>(std::move(factory));
  if (name == "none") return std::make_unique<NoMechanicsBackend>();
  throw std::invalid_argument("mechanics.backend: unknown backend '" + name +
                              "' (finite_strain, small_strain, none)");
}

}  // namespace angio::mechanics
