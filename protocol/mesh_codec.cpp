#include "protocol/mesh_codec.hpp"

#include <string>

namespace angio::protocol {

void require_size(const char* field, int actual, std::size_t count, int per_item) {
  if (static_cast<std::size_t>(actual) != count * per_item)
    throw ProtocolError(v1::INVALID_ARGUMENT, std::string(field) + ": " + std::to_string(actual) +
                                                  " values, expected " + std::to_string(count) + " × " +
                                                  std::to_string(per_item));
}

v1::Mesh to_proto(const geometry::HexMesh& mesh) {
  v1::Mesh m;
  m.mutable_node_coordinates()->Reserve(static_cast<int>(3 * mesh.nodes.size()));
  for (const auto& x : mesh.nodes)
    for (int d = 0; d < 3; ++d) m.add_node_coordinates(x(d));
  m.mutable_hex_connectivity()->Reserve(static_cast<int>(8 * mesh.elements.size()));
  for (const auto& e : mesh.elements)
    for (auto n : e) m.add_hex_connectivity(n);
  for (const auto& f : mesh.face_sets) {
    auto* pf = m.add_face_sets();
    pf->set_name(f.name);
    for (auto n : f.nodes) pf->add_nodes(n);
    for (const auto& q : f.quads)
      for (auto n : q) pf->add_quads(n);
    pf->set_normal_axis(f.normal_axis);
    pf->set_plane_coordinate(f.plane_coordinate);
  }
  if (mesh.divisions[0] > 0)
    for (int d : mesh.divisions) m.add_divisions(static_cast<std::uint32_t>(d));
  return m;
}

geometry::HexMesh from_proto(const v1::Mesh& m) {
  if (m.node_coordinates_size() % 3 != 0 || m.node_coordinates_size() == 0)
    throw ProtocolError(v1::INVALID_ARGUMENT, "mesh.node_coordinates: need a positive multiple of 3 values, got " +
                                                  std::to_string(m.node_coordinates_size()));
  if (m.hex_connectivity_size() % 8 != 0 || m.hex_connectivity_size() == 0)
    throw ProtocolError(v1::INVALID_ARGUMENT, "mesh.hex_connectivity: need a positive multiple of 8 ids, got " +
                                                  std::to_string(m.hex_connectivity_size()));
  geometry::HexMesh mesh;
  const int nn = m.node_coordinates_size() / 3;
  mesh.nodes.reserve(nn);
  for (int i = 0; i < nn; ++i)
    mesh.nodes.emplace_back(m.node_coordinates(3 * i), m.node_coordinates(3 * i + 1), m.node_coordinates(3 * i + 2));
  const int ne = m.hex_connectivity_size() / 8;
  mesh.elements.resize(ne);
  for (int e = 0; e < ne; ++e)
    for (int a = 0; a < 8; ++a) mesh.elements[e][a] = m.hex_connectivity(8 * e + a);
  for (const auto& pf : m.face_sets()) {
    if (pf.quads_size() % 4 != 0)
      throw ProtocolError(v1::INVALID_ARGUMENT, "mesh.face_sets['" + pf.name() + "'].quads: not a multiple of 4");
    geometry::FaceSet f;
    f.name = pf.name();
    f.nodes.assign(pf.nodes().begin(), pf.nodes().end());
    for (int q = 0; q < pf.quads_size() / 4; ++q)
      f.quads.push_back({pf.quads(4 * q), pf.quads(4 * q + 1), pf.quads(4 * q + 2), pf.quads(4 * q + 3)});
    f.normal_axis = pf.normal_axis();
    f.plane_coordinate = pf.plane_coordinate();
    mesh.face_sets.push_back(std::move(f));
  }
  if (m.divisions_size() == 3)
    for (int d = 0; d < 3; ++d) mesh.divisions[d] = static_cast<int>(m.divisions(d));
  try {
    geometry::validate(mesh);
  } catch (const std::invalid_argument& e) {
    throw ProtocolError(v1::INVALID_ARGUMENT, e.what());
  }
  return mesh;
}

}  // namespace angio::protocol
