#pragma once
// Vessel alignment (model.md §7): the angle of each segment to the x axis folded into 0-90°,
// over the part of the network inside the imaged region box, as the fraction of vessel LENGTH
// per bin (a segment counts with the length it has inside the box; decision in docs/growth.md).
// For an isotropic network the expected fraction in [θ1, θ2] is cos θ1 - cos θ2.
#include <array>
#include <cstdint>
#include <vector>

#include "geometry/hex8.hpp"

namespace angio::growth {

using geometry::Vec3;

double angle_to_x_deg(const Vec3& d);  // in [0, 90]; 0 for a zero vector

// Bins [0, w), [w, 2w), …, the last one ending at 90° (narrower when w does not divide 90).
// All zeros when no length lies in the box. Throws std::invalid_argument for w outside (0, 90].
std::vector<double> alignment_histogram(const std::vector<Vec3>& points,
                                        const std::vector<std::array<std::uint32_t, 2>>& segments,
                                        const Vec3& lo, const Vec3& hi, double bin_width_deg);

// cos θ1 - cos θ2 for each bin of that layout.
std::vector<double> isotropic_alignment(double bin_width_deg);

}  // namespace angio::growth
