#pragma once
// Probes: the measurements a run reports per step in stats.csv and summary.json, taken from the
// mechanics' nodal displacement u on the reference mesh. A probe reads material points: a point
// given by its reference coordinates (a mesh node when one lies within 1e-9 of the mesh size, so a
// corner reads the node's u exactly; otherwise the hex8 interpolant in the element holding it), or
// a face set (the mean u of its nodes).
//
// A named set is a face set or a node set of the mesh file (its nodes' mean, as for a face set).
//
//   displacement  u at point a                              3 columns: NAME_ux, NAME_uy, NAME_uz (µm)
//   distance      |x_b − x_a|, x = X + u (current)           µm
//   strain        ((u_b − u_a)·d) / ((X_b − X_a)·d)           d = direction (default: from a to b)
//   contraction   −strain: > 0 when a and b approach along d (model.md §1's ε of the box)
//
// The box's ε_xx, ε_yy, ε_zz are contraction probes from the corner where the three symmetry
// planes meet, (x_max, y_max, z_max), to the opposite min face (box_probes). Pure functions of
// plain data.
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "geometry/hex_mesh.hpp"

namespace angio::geometry {

enum class ProbeKind { Displacement, Distance, Strain, Contraction };

struct ProbePoint {
  Vec3 position = Vec3::Zero();  // reference coordinates, when `set` is empty
  std::string set;               // else: the mean of the nodes of this face set or node set
  bool operator==(const ProbePoint&) const = default;
};

struct ProbeSpec {
  std::string name;
  ProbeKind kind = ProbeKind::Displacement;
  ProbePoint a, b;                 // b unused by displacement
  std::optional<Vec3> direction;   // strain and contraction; default b − a
  bool operator==(const ProbeSpec&) const = default;
};

// One reported value: its stats.csv column name, unit and meaning (for the CSVW sidecar).
struct ProbeColumn {
  std::string name, unit, description;
};

const char* probe_kind_name(ProbeKind kind);  // "displacement", ...
std::optional<ProbeKind> probe_kind_from_name(const std::string& name);

// exx, eyy, ezz of model.md §1 on the bounding box of `mesh`.
std::vector<ProbeSpec> box_probes(const HexMesh& mesh);

// A probe that cannot be located: which one (`probe`) and why (what()).
class ProbeError : public std::invalid_argument {
 public:
  ProbeError(std::string probe, const std::string& why) : std::invalid_argument(why), probe(std::move(probe)) {}
  std::string probe;
};

// The probes located on one mesh. Construction throws ProbeError naming the probe and the reason (a point outside the mesh, an unknown face set, a zero direction or a direction
// across which the two points do not differ, a name used twice).
class ProbeSet {
 public:
  ProbeSet() = default;
  ProbeSet(const HexMesh& mesh, std::vector<ProbeSpec> specs);

  // The column names, in order: one per scalar probe, three per displacement probe.
  const std::vector<ProbeColumn>& columns() const { return columns_; }
  // One value per column; u is 3 per node (node-major). Throws std::invalid_argument on a u of
  // the wrong size.
  std::vector<double> evaluate(const std::vector<double>& u) const;
  const std::vector<ProbeSpec>& specs() const { return specs_; }
  bool empty() const { return specs_.empty(); }

 private:
  using Weights = std::vector<std::pair<std::uint32_t, double>>;  // node, weight
  struct Located {
    Weights a, b;
    Vec3 xa = Vec3::Zero(), xb = Vec3::Zero();  // reference positions
    Vec3 direction = Vec3::Zero();              // unit
    double length = 0;                          // (X_b − X_a)·d
  };
  Weights locate(const HexMesh& mesh, const ProbeSpec& spec, const ProbePoint& p, Vec3& x) const;
  Vec3 displacement(const Weights& w, const std::vector<double>& u) const;

  std::vector<ProbeSpec> specs_;
  std::vector<Located> located_;
  std::vector<ProbeColumn> columns_;
  std::size_t node_count_ = 0;
};

// box_probes evaluated once: {exx, eyy, ezz} of displacement u (tests and benchmarks).
std::array<double, 3> box_contraction(const HexMesh& mesh, const std::vector<double>& u);
template <class Values>
std::array<double, 3> box_contraction(const HexMesh& mesh, const Values& u) {
  return box_contraction(mesh, std::vector<double>(u.begin(), u.end()));
}

}  // namespace angio::geometry
