#pragma once
// Displacement constraints and the map from the 3·nodes unknowns to the free ones the linear
// systems are solved for. Built from named face sets: SYMMETRY fixes the face's normal component
// (its normal_axis), FIXED all three (model.md §1: symmetry planes, LAC = x_min fixed, SAC = y_min
// fixed, UNC = symmetry only). Tests may add prescribed non-zero values (patch tests).
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/hex_mesh.hpp"

namespace angio::mechanics {

enum class FaceConstraint { free, symmetry, fixed };

struct FaceCondition {
  std::string face_set;
  FaceConstraint kind = FaceConstraint::free;
};

struct PrescribedDisplacement {
  std::uint32_t node;
  int component;  // 0, 1, 2
  double value;   // total displacement, µm
};

class DirichletConstraints {
 public:
  // Throws std::invalid_argument for a face set the mesh lacks, a SYMMETRY face without an axis,
  // or a prescribed value on a node or component out of range.
  DirichletConstraints(const geometry::HexMesh& mesh, const std::vector<FaceCondition>& faces,
                       const std::vector<PrescribedDisplacement>& prescribed = {});

  std::size_t dof_count() const { return free_index_.size(); }
  std::size_t free_count() const { return free_dofs_.size(); }
  // −1 for a constrained dof.
  std::int64_t free_index(std::size_t dof) const { return free_index_[dof]; }
  const std::vector<std::uint32_t>& free_dofs() const { return free_dofs_; }
  // Prescribed total value of every dof (0 for free dofs and homogeneous constraints).
  const std::vector<double>& prescribed_values() const { return value_; }
  bool is_constrained(std::size_t dof) const { return free_index_[dof] < 0; }

 private:
  std::vector<std::int64_t> free_index_;
  std::vector<std::uint32_t> free_dofs_;
  std::vector<double> value_;
};

}  // namespace angio::mechanics
