// FEBio .feb: the mesh part of the XML (Debian's tinyxml2, which keeps each element's line).
//   2.5:      <febio_spec version="2.5"><Geometry> <Nodes> <Elements> <Surface> ...
//   3.0, 4.0: <febio_spec version="4.0"><Mesh>     <Nodes> <Elements> <Surface> ...
// <Nodes> holds <node id="N">x,y,z</node>; <Elements type="hex8"> holds <elem id="E">n1,...,n8</elem>
// (several blocks of each are merged, ids are global); <Surface name="S"> holds
// <quad4 id="F">n1,n2,n3,n4</quad4>; <NodeSet name="S"> holds node ids (what probes read).
// Everything else (materials, loads, element sets, ...) is not the mesh's business and is skipped.
#include <tinyxml2.h>

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <string_view>

#include "geometry/mesh_files/mesh_file.hpp"
#include "geometry/mesh_files/raw_mesh.hpp"

namespace angio::geometry {

namespace {

using mesh_files::fail;
using tinyxml2::XMLElement;

struct FebFile {
  std::string path;

  [[noreturn]] void fail_at(const XMLElement* e, const std::string& what) const { fail(path, e ? e->GetLineNum() : 0, what); }

  // The element's text as exactly `count` comma- or space-separated numbers.
  template <typename T>
  std::vector<T> numbers(const XMLElement* e, std::size_t count, const char* what) const {
    std::vector<T> out = list<T>(e, what);
    if (out.size() != count)
      fail_at(e, std::string(what) + ": " + std::to_string(out.size()) + " values, expected " + std::to_string(count));
    return out;
  }

  // The element's text as comma- or space-separated numbers, however many.
  template <typename T>
  std::vector<T> list(const XMLElement* e, const char* what) const {
    const char* text = e->GetText();
    std::vector<T> out;
    std::string_view s = text ? text : "";
    while (!s.empty()) {
      const auto start = s.find_first_not_of(", \t\r\n");
      if (start == std::string_view::npos) break;
      s.remove_prefix(start);
      const auto end = std::min(s.find_first_of(", \t\r\n"), s.size());
      T value{};
      const std::size_t sign = s[0] == '+' ? 1 : 0;  // from_chars takes no '+'
      const auto [ptr, ec] = std::from_chars(s.data() + sign, s.data() + end, value);
      if (ec != std::errc() || ptr != s.data() + end)
        fail_at(e, std::string(what) + ": '" + std::string(s.substr(0, end)) + "' is not a number");
      out.push_back(value);
      s.remove_prefix(end);
    }
    return out;
  }

  std::uint64_t id(const XMLElement* e, const char* what) const {
    const char* text = e->Attribute("id");
    std::uint64_t v = 0;
    const std::string_view s = text ? text : "";
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (!text || ec != std::errc() || ptr != s.data() + s.size())
      fail_at(e, std::string(what) + " without a numeric id attribute");
    return v;
  }
};

const XMLElement* mesh_section(const FebFile& f, const XMLElement* root) {
  const char* version = root->Attribute("version");
  const std::string v = version ? version : "";
  if (v == "2.5") {
    if (const XMLElement* g = root->FirstChildElement("Geometry")) return g;
    f.fail_at(root, "a febio_spec 2.5 file without <Geometry>");
  }
  if (v == "3.0" || v == "4.0") {
    if (const XMLElement* m = root->FirstChildElement("Mesh")) return m;
    f.fail_at(root, "a febio_spec " + v + " file without <Mesh>");
  }
  f.fail_at(root, "febio_spec version '" + v + "' is not supported (2.5, 3.0 and 4.0 are; FEBio Studio exports 4.0)");
}

void read_nodes(const FebFile& f, const XMLElement* mesh, mesh_files::RawMesh& raw) {
  for (const XMLElement* block = mesh->FirstChildElement("Nodes"); block; block = block->NextSiblingElement("Nodes"))
    for (const XMLElement* n = block->FirstChildElement(); n; n = n->NextSiblingElement()) {
      if (std::string_view(n->Name()) != "node") f.fail_at(n, "<" + std::string(n->Name()) + "> inside <Nodes>");
      const auto x = f.numbers<double>(n, 3, "node coordinates");
      raw.nodes.push_back({f.id(n, "<node>"), Vec3(x[0], x[1], x[2]), n->GetLineNum()});
    }
}

void read_elements(const FebFile& f, const XMLElement* mesh, mesh_files::RawMesh& raw) {
  for (const XMLElement* block = mesh->FirstChildElement("Elements"); block;
       block = block->NextSiblingElement("Elements")) {
    const char* type = block->Attribute("type");
    if (!type || std::string_view(type) != "hex8")
      f.fail_at(block, std::string("elements of type '") + (type ? type : "") +
                           "': only hex8 meshes are supported (tetrahedra, wedges and quadratic elements are not)");
    for (const XMLElement* e = block->FirstChildElement(); e; e = e->NextSiblingElement()) {
      if (std::string_view(e->Name()) != "elem") f.fail_at(e, "<" + std::string(e->Name()) + "> inside <Elements>");
      const auto ids = f.numbers<std::uint64_t>(e, 8, "hex8 connectivity");
      mesh_files::RawElement el{f.id(e, "<elem>"), {}, e->GetLineNum()};
      std::copy(ids.begin(), ids.end(), el.nodes.begin());
      raw.elements.push_back(el);
    }
  }
}

void read_surfaces(const FebFile& f, const XMLElement* mesh, mesh_files::RawMesh& raw) {
  for (const XMLElement* s = mesh->FirstChildElement("Surface"); s; s = s->NextSiblingElement("Surface")) {
    const char* name = s->Attribute("name");
    if (!name || !*name) f.fail_at(s, "<Surface> without a name");
    mesh_files::RawFaceSet set{name, s->GetLineNum(), {}};
    for (const XMLElement* q = s->FirstChildElement(); q; q = q->NextSiblingElement()) {
      if (std::string_view(q->Name()) != "quad4")
        f.fail_at(q, "surface '" + set.name + "' has a <" + q->Name() + "> face: only quad4 faces (of hex8 elements) are supported");
      const auto ids = f.numbers<std::uint64_t>(q, 4, "quad4 face");
      mesh_files::RawQuad rq{{}, q->GetLineNum()};
      std::copy(ids.begin(), ids.end(), rq.nodes.begin());
      set.quads.push_back(rq);
    }
    raw.face_sets.push_back(std::move(set));
  }
}

// <NodeSet name="S">: node ids as the text (4.0: "1,2,3") or as <node id="N"/> children (2.5, 3.0).
void read_node_sets(const FebFile& f, const XMLElement* mesh, mesh_files::RawMesh& raw) {
  for (const XMLElement* s = mesh->FirstChildElement("NodeSet"); s; s = s->NextSiblingElement("NodeSet")) {
    const char* name = s->Attribute("name");
    if (!name || !*name) f.fail_at(s, "<NodeSet> without a name");
    mesh_files::RawNodeSet set{name, s->GetLineNum(), {}};
    if (s->FirstChildElement()) {
      for (const XMLElement* n = s->FirstChildElement(); n; n = n->NextSiblingElement()) {
        if (std::string_view(n->Name()) != "node") f.fail_at(n, "<" + std::string(n->Name()) + "> inside <NodeSet>");
        set.nodes.push_back({f.id(n, "<node>"), n->GetLineNum()});
      }
    } else {
      for (auto id : f.list<std::uint64_t>(s, "node set")) set.nodes.push_back({id, s->GetLineNum()});
    }
    raw.node_sets.push_back(std::move(set));
  }
}

}  // namespace

HexMesh read_feb(const std::string& path) {
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLError status = doc.LoadFile(path.c_str());
  if (status == tinyxml2::XML_ERROR_FILE_NOT_FOUND || status == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED)
    fail(path, 0, "cannot open the mesh file");
  if (status != tinyxml2::XML_SUCCESS) fail(path, doc.ErrorLineNum(), std::string("not well-formed XML: ") + doc.ErrorStr());
  const FebFile f{path};
  const XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "febio_spec") f.fail_at(root, "not an FEBio file (no <febio_spec> root)");
  const XMLElement* mesh = mesh_section(f, root);
  mesh_files::RawMesh raw;
  raw.path = path;
  read_nodes(f, mesh, raw);
  read_elements(f, mesh, raw);
  read_surfaces(f, mesh, raw);
  read_node_sets(f, mesh, raw);
  return mesh_files::assemble(raw);
}

}  // namespace angio::geometry
