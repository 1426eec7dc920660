// gmsh .msh, format 4.1 ASCII (what gmsh 4 writes by default): $MeshFormat, $PhysicalNames,
// $Entities (which surface entity belongs to which physical surface), $Nodes and $Elements in
// entity blocks. Hexahedra (type 5) of the 3D blocks become the elements; quadrangles (type 3) of
// surface entities in a physical surface become that surface's face set, named by
// $PhysicalNames (or "surface_TAG" when unnamed); the nodes of a physical point or curve become a
// node set of its name (what probes read). Other sections are skipped. gmsh's hexahedron node
// order is VTK's.
#include <cctype>
#include <charconv>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

#include "geometry/mesh_files/mesh_file.hpp"
#include "geometry/mesh_files/raw_mesh.hpp"

namespace angio::geometry {

namespace {

using mesh_files::fail;

// The file as whitespace-separated tokens, each with its line ("quoted names" are one token).
class Tokens {
 public:
  explicit Tokens(const std::string& path) : path_(path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, 0, "cannot open the mesh file");
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) split(line, n);
  }
  bool done() const { return at_ >= tokens_.size(); }
  int line() const { return at_ < tokens_.size() ? tokens_[at_].second : (tokens_.empty() ? 0 : tokens_.back().second); }
  const std::string& path() const { return path_; }
  std::string word(const char* what) {
    if (done()) fail(path_, line(), std::string("the file ends where ") + what + " was expected");
    return tokens_[at_++].first;
  }
  template <typename T>
  T number(const char* what) {
    const int at_line = line();
    const std::string w = word(what);
    T v{};
    const auto [ptr, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec != std::errc() || ptr != w.data() + w.size())
      fail(path_, at_line, std::string(what) + ": '" + w + "' is not a number");
    return v;
  }
  void expect(const std::string& marker) {
    const int at_line = line();
    const std::string w = word(marker.c_str());
    if (w != marker) fail(path_, at_line, "expected " + marker + ", found '" + w + "'");
  }
  void skip_section(const std::string& name) {
    while (word(("$End" + name).c_str()) != "$End" + name) {
    }
  }

 private:
  void split(const std::string& line, int n) {
    for (std::size_t i = 0; i < line.size();) {
      if (std::isspace(static_cast<unsigned char>(line[i]))) { ++i; continue; }
      std::size_t j = i;
      if (line[i] == '"') {
        j = line.find('"', i + 1);
        j = j == std::string::npos ? line.size() : j + 1;
      } else {
        while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
      }
      tokens_.emplace_back(line.substr(i, j - i), n);
      i = j;
    }
  }
  std::string path_;
  std::vector<std::pair<std::string, int>> tokens_;
  std::size_t at_ = 0;
};

// Nodes per element of the types a mesh around hexahedra may hold; others are refused.
int nodes_of_type(int type) {
  switch (type) {
    case 15: return 1;  // point
    case 1: return 2;   // line
    case 2: return 3;   // triangle
    case 3: return 4;   // quadrangle
    case 4: return 4;   // tetrahedron
    case 5: return 8;   // hexahedron
    case 6: return 6;   // prism
    case 7: return 5;   // pyramid
    default: return -1;
  }
}

const char* type_name(int type) {
  switch (type) {
    case 4: return "tetrahedra";
    case 6: return "prisms";
    case 7: return "pyramids";
    case 2: return "triangles";
    default: return "elements";
  }
}

struct MshFile {
  Tokens t;
  mesh_files::RawMesh raw;
  std::map<int, std::string> surface_names;             // physical tag (dim 2) -> name
  std::map<int, std::vector<int>> surface_physicals;    // surface entity -> physical tags
  std::map<int, std::size_t> set_of_physical;           // physical tag -> raw.face_sets index
  std::map<int, std::string> node_set_names;            // physical tag (dim 0, 1) -> name
  std::map<std::pair<int, int>, std::vector<int>> low_physicals;  // (dim 0/1, entity) -> physical tags
  std::map<int, std::size_t> node_set_of_physical;      // physical tag (dim 0, 1) -> raw.node_sets index

  explicit MshFile(const std::string& path) : t(path) { raw.path = path; }

  void format() {
    const int line = t.line();
    const std::string version = t.word("the format version");
    const int file_type = t.number<int>("the file type");
    t.number<int>("the data size");
    if (version.rfind("4.", 0) != 0)
      fail(t.path(), line, "MSH format " + version + " is not supported: export version 4.1 (gmsh -format msh41)");
    if (file_type != 0) fail(t.path(), line, "a binary MSH file: export it as ASCII (gmsh -format msh41, without -bin)");
    t.expect("$EndMeshFormat");
  }

  void physical_names() {
    const int count = t.number<int>("the number of physical names");
    for (int i = 0; i < count; ++i) {
      const int dim = t.number<int>("a physical dimension");
      const int tag = t.number<int>("a physical tag");
      std::string name = t.word("a physical name");
      if (name.size() >= 2 && name.front() == '"') name = name.substr(1, name.size() - 2);
      if (dim == 2) surface_names[tag] = name;
      if (dim == 0 || dim == 1) node_set_names[tag] = name;
    }
    t.expect("$EndPhysicalNames");
  }

  void entities() {
    std::array<int, 4> counts{};
    for (int& c : counts) c = t.number<int>("an entity count");
    for (int i = 0; i < counts[0]; ++i) {  // points: tag x y z physicals
      const int tag = t.number<int>("a point tag");
      for (int k = 0; k < 3; ++k) t.number<double>("a point coordinate");
      const std::vector<int> physicals = list("point physical tags");
      if (!physicals.empty()) low_physicals[{0, tag}] = physicals;
    }
    for (int dim = 1; dim <= 3; ++dim)
      for (int i = 0; i < counts[dim]; ++i) {  // tag, bounding box, physicals, bounding entities
        const int tag = t.number<int>("an entity tag");
        for (int k = 0; k < 6; ++k) t.number<double>("an entity bounding box");
        const std::vector<int> physicals = list("entity physical tags");
        if (dim == 2 && !physicals.empty()) surface_physicals[tag] = physicals;
        if (dim == 1 && !physicals.empty()) low_physicals[{1, tag}] = physicals;
        skip_list("bounding entities");
      }
    t.expect("$EndEntities");
  }

  std::vector<int> list(const char* what) {
    const int n = t.number<int>(what);
    std::vector<int> out;
    for (int i = 0; i < n; ++i) out.push_back(t.number<int>(what));
    return out;
  }
  void skip_list(const char* what) { list(what); }

  void nodes() {
    const std::size_t blocks = t.number<std::size_t>("the number of node blocks");
    t.number<std::size_t>("the number of nodes");
    t.number<std::size_t>("the lowest node tag");
    t.number<std::size_t>("the highest node tag");
    for (std::size_t b = 0; b < blocks; ++b) {
      const int dim = t.number<int>("a node block's entity dimension");
      t.number<int>("a node block's entity tag");
      const int parametric = t.number<int>("a node block's parametric flag");
      const std::size_t count = t.number<std::size_t>("a node block's size");
      std::vector<std::pair<std::uint64_t, int>> tags;
      for (std::size_t i = 0; i < count; ++i) {
        const int line = t.line();
        tags.emplace_back(t.number<std::uint64_t>("a node tag"), line);
      }
      for (const auto& [tag, tag_line] : tags) {
        const int line = t.line();
        Vec3 x;
        for (int k = 0; k < 3; ++k) x[k] = t.number<double>("a node coordinate");
        for (int k = 0; k < (parametric ? dim : 0); ++k) t.number<double>("a parametric coordinate");
        raw.nodes.push_back({tag, x, line});
      }
    }
    t.expect("$EndNodes");
  }

  void elements() {
    const std::size_t blocks = t.number<std::size_t>("the number of element blocks");
    for (int k = 0; k < 3; ++k) t.number<std::size_t>("the element count and tag range");
    for (std::size_t b = 0; b < blocks; ++b) element_block();
    t.expect("$EndElements");
  }

  void element_block() {
    const int block_line = t.line();
    const int dim = t.number<int>("an element block's entity dimension");
    const int entity = t.number<int>("an element block's entity tag");
    const int type = t.number<int>("an element type");
    const std::size_t count = t.number<std::size_t>("an element block's size");
    const int per = nodes_of_type(type);
    if (per < 0) fail(t.path(), block_line, "element type " + std::to_string(type) + " is not supported (hex8 meshes only)");
    if (dim == 3 && type != 5)
      fail(t.path(), block_line, std::string("volume ") + std::to_string(entity) + " is meshed with " + type_name(type) +
                                     ": only hexahedra (hex8) are supported (recombine and use a transfinite or extruded mesh)");
    const auto physicals = surface_physicals.find(entity);
    const bool face_set = dim == 2 && physicals != surface_physicals.end();
    if (face_set && type != 3)
      fail(t.path(), block_line, "physical surface of entity " + std::to_string(entity) + " is meshed with " + type_name(type) +
                                     ": a boundary set must be made of quadrangles (faces of hex8 elements)");
    const auto low = dim < 2 ? low_physicals.find({dim, entity}) : low_physicals.end();
    for (std::size_t i = 0; i < count; ++i) {
      const int line = t.line();
      const std::uint64_t tag = t.number<std::uint64_t>("an element tag");
      std::array<std::uint64_t, 8> n{};
      for (int a = 0; a < per; ++a) n[a] = t.number<std::uint64_t>("an element node");
      if (dim == 3) raw.elements.push_back({tag, n, line});
      if (face_set)
        for (int physical : physicals->second) add_face(physical, {{n[0], n[1], n[2], n[3]}, line}, block_line);
      if (low != low_physicals.end())
        for (int physical : low->second)
          for (int a = 0; a < per; ++a) add_node(physical, n[a], line, block_line);
    }
  }

  // A physical point or curve: the nodes of its elements become the node set of that name
  // (or "nodes_TAG" when unnamed).
  void add_node(int physical, std::uint64_t node, int line, int block_line) {
    auto it = node_set_of_physical.find(physical);
    if (it == node_set_of_physical.end()) {
      const auto name = node_set_names.find(physical);
      raw.node_sets.push_back({name != node_set_names.end() ? name->second : "nodes_" + std::to_string(physical), block_line, {}});
      it = node_set_of_physical.emplace(physical, raw.node_sets.size() - 1).first;
    }
    raw.node_sets[it->second].nodes.push_back({node, line});
  }

  void add_face(int physical, const mesh_files::RawQuad& q, int line) {
    auto it = set_of_physical.find(physical);
    if (it == set_of_physical.end()) {
      const auto name = surface_names.find(physical);
      raw.face_sets.push_back({name != surface_names.end() ? name->second : "surface_" + std::to_string(physical), line, {}});
      it = set_of_physical.emplace(physical, raw.face_sets.size() - 1).first;
    }
    raw.face_sets[it->second].quads.push_back(q);
  }

  void read() {
    bool have_format = false;
    while (!t.done()) {
      const int line = t.line();
      const std::string marker = t.word("a section");
      if (marker.empty() || marker[0] != '$') fail(t.path(), line, "expected a $Section, found '" + marker + "'");
      const std::string name = marker.substr(1);
      if (!have_format && name != "MeshFormat") fail(t.path(), line, "not a gmsh MSH file (no $MeshFormat first)");
      if (name == "MeshFormat") format(), have_format = true;
      else if (name == "PhysicalNames") physical_names();
      else if (name == "Entities") entities();
      else if (name == "Nodes") nodes();
      else if (name == "Elements") elements();
      else t.skip_section(name);
    }
    if (!have_format) fail(t.path(), 0, "not a gmsh MSH file (empty)");
  }
};

}  // namespace

HexMesh read_msh(const std::string& path) {
  MshFile f(path);
  f.read();
  if (f.raw.elements.empty())
    fail(path, 0, "no hexahedra: mesh the volume with hex8 elements; when physical groups are defined, gmsh saves "
                  "only their elements, so add the volume to a Physical Volume (or set Mesh.SaveAll = 1)");
  return mesh_files::assemble(f.raw);
}

HexMesh read_mesh_file(const std::string& path) {
  std::string ext = path.substr(path.find_last_of('.') == std::string::npos ? path.size() : path.find_last_of('.'));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".feb") return read_feb(path);
  if (ext == ".msh") return read_msh(path);
  fail(path, 0, "unknown mesh format '" + ext + "': .feb (FEBio) and .msh (gmsh 4.1) are read");
}

}  // namespace angio::geometry
