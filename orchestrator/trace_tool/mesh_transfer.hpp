#pragma once
// `angio-trace replay --remesh NX,NY,NZ`: a recorded mechanics run replayed on another mesh of
// the same box, which is how the mesh's own error is measured path by path (the same growth, the
// same sprouts, only the mesh differs). The Init's mesh is replaced, and every solve's fields
// are carried over from the recorded mesh: φ (per element) by the recorded element that holds
// the new element's centre, ρ (per node) by the recorded mesh's trilinear interpolant at the new
// node. For a nested refinement (each division a multiple of the recorded one) both transfers
// are exact: φ is piecewise constant on the recorded elements and ρ trilinear on them.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "geometry/hex_mesh.hpp"
#include "protocol/envelope.hpp"

namespace angio::trace_tool {

namespace v1 = ::angiocosim::v1;

class MeshTransfer {
 public:
  // Throws std::invalid_argument when a node or element centre of `to` is outside `from`.
  MeshTransfer(const geometry::HexMesh& from, const geometry::HexMesh& to);
  std::vector<double> per_element(const std::vector<double>& field) const;
  std::vector<double> per_node(const std::vector<double>& field) const;

 private:
  std::size_t from_elements_ = 0, from_nodes_ = 0;
  std::vector<std::uint32_t> element_source_;                   // to-element -> from-element
  std::vector<std::array<std::pair<std::uint32_t, double>, 8>> node_weights_;  // to-node -> from-nodes
};

// Rewrites the mechanics requests of a replay for a box mesh of `divisions` (same bounding box).
class Remesher {
 public:
  explicit Remesher(std::array<int, 3> divisions);
  // An Init: its mesh becomes the new box (the recorded one must be a built-in box, its face
  // sets then keep their names); a MechanicsSolve: φ and ρ carried over. Throws
  // std::invalid_argument for a recorded mesh that is no box or a solve before the Init.
  void rewrite(v1::Envelope& request);

 private:
  std::array<int, 3> divisions_;
  std::optional<MeshTransfer> transfer_;
};

}  // namespace angio::trace_tool
