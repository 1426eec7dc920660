#pragma once
// Slim traces (docs/protocol.md#traces): the kinematics a GrowthStep carries are the previous
// step's mechanics replies folded, which the trace records anyway, so a slim trace keeps a
// KinematicsReference instead (which step's replies, how many, a digest of the fold).
// step_kinematics is THE fold: the coupling builds its requests with it and replay rebuilds them
// with it, so the digest compares like with like.
#include <cstdint>
#include <vector>

#include "protocol/envelope.hpp"

namespace angio::protocol {

// The kinematics of a step's solves, in solve order: the displacement increments summed, the
// total displacement, F and J of the last solve. Throws std::invalid_argument for no solves.
v1::Kinematics step_kinematics(const std::vector<const v1::Kinematics*>& solves);

std::uint64_t kinematics_digest(const v1::Kinematics& kinematics);

// Replaces request's kinematics by a reference to `solves` (the replies of mechanics step `step`)
// when they fold to exactly those kinematics; else leaves the request whole. Returns whether.
bool slim_kinematics(v1::GrowthStep& request, std::uint32_t step, const std::vector<const v1::Kinematics*>& solves);

// Puts the fold of `solves` back in place of the request's reference after checking their count
// and the digest; throws std::runtime_error saying what differs.
void restore_kinematics(v1::GrowthStep& request, const std::vector<const v1::Kinematics*>& solves);

}  // namespace angio::protocol
