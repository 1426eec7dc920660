#include "orchestrator/trace_tool/mesh_transfer.hpp"

#include <stdexcept>
#include <string>

#include "geometry/hex8.hpp"
#include "geometry/point_locator.hpp"
#include "protocol/mesh_codec.hpp"

namespace angio::trace_tool {

namespace {

geometry::Vec3 element_centre(const geometry::HexMesh& m, std::size_t e) {
  geometry::Vec3 c = geometry::Vec3::Zero();
  for (auto n : m.elements[e]) c += m.nodes[n];
  return c / 8.0;
}

std::string where(const geometry::Vec3& p) {
  return "(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) + ")";
}

}  // namespace

MeshTransfer::MeshTransfer(const geometry::HexMesh& from, const geometry::HexMesh& to)
    : from_elements_(from.element_count()), from_nodes_(from.node_count()) {
  const geometry::PointLocator locator(from);
  std::int64_t hint = -1;
  for (std::size_t e = 0; e < to.element_count(); ++e) {
    const auto at = locator.locate(element_centre(to, e), hint);
    if (!at) throw std::invalid_argument("the new mesh's element " + std::to_string(e) + " is outside the recorded mesh");
    element_source_.push_back(at->element);
    hint = at->element;
  }
  for (const geometry::Vec3& x : to.nodes) {
    const auto at = locator.locate(x, hint);
    if (!at) throw std::invalid_argument("the new mesh's node at " + where(x) + " is outside the recorded mesh");
    const geometry::Hex8Shape n = geometry::hex8_shape(at->xi);
    std::array<std::pair<std::uint32_t, double>, 8> w;
    for (int a = 0; a < 8; ++a) w[a] = {from.elements[at->element][a], n(a)};
    node_weights_.push_back(w);
    hint = at->element;
  }
}

std::vector<double> MeshTransfer::per_element(const std::vector<double>& field) const {
  if (field.size() != from_elements_)
    throw std::invalid_argument("a per-element field of " + std::to_string(field.size()) + " values for " +
                                std::to_string(from_elements_) + " recorded elements");
  std::vector<double> out;
  out.reserve(element_source_.size());
  for (auto e : element_source_) out.push_back(field[e]);
  return out;
}

std::vector<double> MeshTransfer::per_node(const std::vector<double>& field) const {
  if (field.size() != from_nodes_)
    throw std::invalid_argument("a per-node field of " + std::to_string(field.size()) + " values for " +
                                std::to_string(from_nodes_) + " recorded nodes");
  std::vector<double> out;
  out.reserve(node_weights_.size());
  for (const auto& w : node_weights_) {
    double v = 0;
    for (const auto& [node, weight] : w) v += weight * field[node];
    out.push_back(v);
  }
  return out;
}

Remesher::Remesher(std::array<int, 3> divisions) : divisions_(divisions) {
  for (int d : divisions)
    if (d < 1) throw std::invalid_argument("--remesh: every division must be a positive integer");
}

void Remesher::rewrite(v1::Envelope& request) {
  if (request.has_init()) {
    const geometry::HexMesh recorded = protocol::from_proto(request.init().mesh());
    const auto n = geometry::box_divisions(recorded);
    if (n[0] == 0) throw std::invalid_argument("--remesh: the recorded mesh is not a built-in box");
    geometry::Vec3 lo = recorded.nodes.front(), hi = lo;
    for (const auto& x : recorded.nodes) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
    const geometry::HexMesh box = geometry::make_box_mesh(lo, hi, divisions_);
    transfer_.emplace(recorded, box);
    *request.mutable_init()->mutable_mesh() = protocol::to_proto(box);
    return;
  }
  if (!request.has_mechanics_solve()) return;
  if (!transfer_) throw std::invalid_argument("--remesh: a solve before the Init");
  auto* s = request.mutable_mechanics_solve();
  const auto phi = transfer_->per_element({s->phi().begin(), s->phi().end()});
  const auto rho = transfer_->per_node({s->density().begin(), s->density().end()});
  s->mutable_phi()->Assign(phi.begin(), phi.end());
  s->mutable_density()->Assign(rho.begin(), rho.end());
}

}  // namespace angio::trace_tool
