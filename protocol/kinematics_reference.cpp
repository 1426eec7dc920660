#include "protocol/kinematics_reference.hpp"

#include <stdexcept>
#include <string>

#include "protocol/checkpoint_blob.hpp"

namespace angio::protocol {

v1::Kinematics step_kinematics(const std::vector<const v1::Kinematics*>& solves) {
  if (solves.empty()) throw std::invalid_argument("step_kinematics: no solves");
  v1::Kinematics total = *solves.front();
  for (std::size_t i = 1; i < solves.size(); ++i) {
    const v1::Kinematics& next = *solves[i];
    auto* increment = total.mutable_displacement_increment();
    const auto& add = next.displacement_increment();
    if (increment->size() == add.size())
      for (int k = 0; k < add.size(); ++k) increment->Set(k, increment->Get(k) + add.Get(k));
    *total.mutable_displacement() = next.displacement();
    *total.mutable_deformation_gradient() = next.deformation_gradient();
    *total.mutable_jacobian() = next.jacobian();
  }
  return total;
}

std::uint64_t kinematics_digest(const v1::Kinematics& kinematics) {
  return checkpoint::fnv1a64(kinematics.SerializeAsString());  // packed fields, no maps: deterministic
}

bool slim_kinematics(v1::GrowthStep& request, std::uint32_t step, const std::vector<const v1::Kinematics*>& solves) {
  if (!request.has_kinematics() || solves.empty()) return false;
  const std::string folded = step_kinematics(solves).SerializeAsString();
  if (folded != request.kinematics().SerializeAsString()) return false;
  auto* ref = request.mutable_kinematics_reference();
  ref->set_step(step);
  ref->set_solves(std::uint32_t(solves.size()));
  ref->set_digest(checkpoint::fnv1a64(folded));
  request.clear_kinematics();
  return true;
}

void restore_kinematics(v1::GrowthStep& request, const std::vector<const v1::Kinematics*>& solves) {
  const v1::KinematicsReference want = request.kinematics_reference();
  if (solves.size() != want.solves())
    throw std::runtime_error("the kinematics reference names " + std::to_string(want.solves()) + " solves of step " +
                             std::to_string(want.step()) + ", the trace has " + std::to_string(solves.size()));
  v1::Kinematics k = step_kinematics(solves);
  if (kinematics_digest(k) != want.digest())
    throw std::runtime_error("the solves of step " + std::to_string(want.step()) +
                             " fold to other kinematics than the growth request had (digest)");
  request.clear_kinematics_reference();
  *request.mutable_kinematics() = std::move(k);
}

}  // namespace angio::protocol
