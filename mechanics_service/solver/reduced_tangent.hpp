#pragma once
// The global tangent restricted to the free dofs, as an Eigen column-major sparse matrix with a
// fixed pattern. The pattern and each element entry's slot in the value array are computed once
// (the mesh and the constraints never change), so assembling is a serial, deterministic scatter.
// Dofs are the constraints' local components: an element with a node in a local frame (a tilted
// symmetry plane) contributes Tᵀ K_e T, T = diag(Q_a or I) over its 8 nodes.
#include <cstdint>
#include <vector>

#include <Eigen/Sparse>

#include "mechanics_service/fe/dirichlet.hpp"
#include "mechanics_service/fe/finite_strain_assembly.hpp"

namespace angio::mechanics {

class ReducedTangent {
 public:
  ReducedTangent(const geometry::HexMesh& mesh, const DirichletConstraints& constraints);
  // Sums the element matrices into matrix(); returns whether the result is symmetric (relative
  // to its largest entry, 1e-12) so the linear solver can pick Cholesky.
  bool assemble(const std::vector<ElementMatrix>& ke);
  const Eigen::SparseMatrix<double>& matrix() const { return k_; }

 private:
  ElementMatrix in_local_frames(std::size_t e, const ElementMatrix& k) const;
  const geometry::HexMesh& mesh_;
  const DirichletConstraints& constraints_;
  Eigen::SparseMatrix<double> k_;
  std::vector<std::array<std::int64_t, 576>> slot_;  // per element: value index or −1
  std::vector<bool> in_frame_;  // per element: a node with a local frame (its Tᵀ K T is summed)
};

}  // namespace angio::mechanics
