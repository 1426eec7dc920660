#pragma once
// Displacement constraints and the map from the 3·nodes unknowns to the free ones the linear
// systems are solved for. Built from named face sets: SYMMETRY fixes the displacement normal to
// the face's plane, FIXED all three (model.md §1: symmetry planes, LAC = x_min fixed, SAC = y_min
// fixed, UNC = symmetry only); prescribed values (a DISPLACED face, patch tests) fix a component
// to a value.
//
// A symmetry plane of any orientation: a node on it gets a local frame Q (orthonormal columns,
// the last ones spanning the normals of every tilted plane the node lies on), and its unknowns
// are its LOCAL components u_l = Qᵀ u, of which the normal ones are held at 0. Nodes on axis
// planes only (every box) have no frame: local = global, so their arithmetic is unchanged.
// Callers map with to_local/to_global per node; dofs are 3 n + c in local components.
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
  int component;  // 0, 1, 2 (global)
  double value;   // total displacement, µm
};

class DirichletConstraints {
 public:
  // Throws std::invalid_argument for a face set the mesh lacks, a SYMMETRY face that is not a
  // plane, a prescribed value on a node or component out of range, on a node with a local frame,
  // or contradicting another constraint of the same component.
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

  // Local frames (tilted symmetry planes): whether node n has one, and the maps of a nodal
  // vector (3 values at v) between global and local components, in place. Identity without.
  bool has_frames() const { return !frame_of_.empty(); }
  bool rotated(std::size_t node) const { return !frame_of_.empty() && frame_of_[node] >= 0; }
  const geometry::Mat3& frame(std::size_t node) const { return frames_[std::size_t(frame_of_[node])]; }
  void to_local(std::size_t node, double* v) const;
  void to_global(std::size_t node, double* v) const;

 private:
  void add_tilted_planes(const geometry::HexMesh& mesh, const std::vector<std::vector<geometry::Vec3>>& normals,
                         std::vector<bool>& fixed);

  std::vector<std::int64_t> free_index_;
  std::vector<std::uint32_t> free_dofs_;
  std::vector<double> value_;
  std::vector<std::int64_t> frame_of_;  // per node: index into frames_ or −1 (empty: no frames)
  std::vector<geometry::Mat3> frames_;
};

}  // namespace angio::mechanics
