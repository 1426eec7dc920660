#pragma once
// Nodal deformation fields for the growth side (model.md §2: θ = normalise(F θ0), ρ = ρ0/J).
// F at a node = the average, over the elements that share the node, of each element's F at that
// corner (ξ = ±1); J at a node = det of that averaged F, so a node's (F, J) pair is one tensor and
// ρ0/J conserves the mass the averaged F describes. Both are exact for homogeneous deformations.
#include <vector>

#include "mechanics_service/fe/reference_element.hpp"

namespace angio::mechanics {

struct NodalDeformation {
  std::vector<double> deformation_gradient;  // 9 per node, row-major
  std::vector<double> jacobian;              // per node
};

NodalDeformation nodal_deformation(const geometry::HexMesh& mesh, const std::vector<ReferenceElement>& ref,
                                   const std::vector<double>& u);

// J at each element centre.
std::vector<double> element_centre_jacobian(const geometry::HexMesh& mesh,
                                            const std::vector<ReferenceElement>& ref,
                                            const std::vector<double>& u);

}  // namespace angio::mechanics
