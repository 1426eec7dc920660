// The mesh-file readers: a real gmsh 4.8 file (tests/geometry/data/box_gmsh.msh, from its .geo),
// FEBio 4.0 and 2.5 text against the built-in box, and every refused input with its file:line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "geometry/mesh_files/mesh_file.hpp"

using namespace angio::geometry;
namespace fs = std::filesystem;

namespace {

class MeshFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("angio-mesh-file-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // The reader's message for a file that must be refused.
  std::string refusal(const std::string& name, const std::string& text) {
    const std::string path = write(name, text);
    try {
      read_mesh_file(path);
    } catch (const MeshFileError& e) {
      return e.what();
    }
    ADD_FAILURE() << name << " was accepted";
    return "";
  }
  fs::path dir_;
};

// An FEBio 4.0 file of the box [0,2]×[0,1]×[0,1] in 2×1×1 elements, angiocosim's node order; the
// x_min surface (quad4 line 20) as written by make_box_mesh. `nodes`, `elements` and `extra`
// replace parts to make the broken variants.
std::string feb(const std::string& nodes, const std::string& elements, const std::string& extra = "",
                const std::string& version = "4.0", const std::string& section = "Mesh") {
  return "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n"                 // 1
         "<febio_spec version=\"" + version + "\">\n"                        // 2
         "  <" + section + ">\n"                                             // 3
         "    <Nodes name=\"gel\">\n" +                                      // 4
         nodes +                                                             // 5-16
         "    </Nodes>\n" +                                                  // 17
         elements +                                                          // 18-21
         "    <Surface name=\"x_min\">\n"                                    // 22
         "      <quad4 id=\"1\">7,10,4,1</quad4>\n"                          // 23
         "    </Surface>\n" +                                                // 24
         extra + "  </" + section + ">\n</febio_spec>\n";
}

const char* kNodes =
    "      <node id=\"1\">0,0,0</node>\n      <node id=\"2\">1,0,0</node>\n      <node id=\"3\">2,0,0</node>\n"
    "      <node id=\"4\">0,1,0</node>\n      <node id=\"5\">1,1,0</node>\n      <node id=\"6\">2,1,0</node>\n"
    "      <node id=\"7\">0,0,1</node>\n      <node id=\"8\">1,0,1</node>\n      <node id=\"9\">2,0,1</node>\n"
    "      <node id=\"10\">0,1,1</node>\n      <node id=\"11\">1,1,1</node>\n      <node id=\"12\">2,1,1</node>\n";

std::string elements(const std::string& first = "1,2,5,4,7,8,11,10", const std::string& type = "hex8") {
  return "    <Elements type=\"" + type + "\" name=\"gel\">\n"  // 18
         "      <elem id=\"1\">" + first + "</elem>\n"           // 19
         "      <elem id=\"2\">2,3,6,5,8,9,12,11</elem>\n"      // 20
         "    </Elements>\n";                                    // 21
}

}  // namespace

TEST_F(MeshFile, FebioBoxIsTheBuiltInBox) {
  HexMesh box = make_box_mesh(Vec3::Zero(), Vec3(2, 1, 1), {2, 1, 1});
  for (const auto& [version, section] : {std::pair{"4.0", "Mesh"}, {"3.0", "Mesh"}, {"2.5", "Geometry"}}) {
    const HexMesh m = read_mesh_file(write("box.feb", feb(kNodes, elements(), "", version, section)));
    EXPECT_EQ(m.nodes, box.nodes) << version;
    EXPECT_EQ(m.elements, box.elements) << version;
    EXPECT_EQ(m.divisions, (std::array<int, 3>{2, 1, 1})) << "recognised as the box";
    ASSERT_EQ(m.face_sets.size(), 1u);
    const FaceSet& want = *box.find_face_set("x_min");
    EXPECT_EQ(m.face_sets[0].quads, want.quads);
    EXPECT_EQ(m.face_sets[0].nodes, want.nodes);
    EXPECT_EQ(m.face_sets[0].normal_axis, 0);
    EXPECT_EQ(m.face_sets[0].plane_coordinate, 0.0);
  }
}

TEST_F(MeshFile, InwardQuadsAreTurnedOutward) {
  // The same face given inward (FEBio and gmsh files have either): kept from its first corner.
  std::string text = feb(kNodes, elements());
  text.replace(text.find("7,10,4,1"), 8, "7,1,4,10");
  const HexMesh m = read_mesh_file(write("inward.feb", text));
  const HexMesh box = make_box_mesh(Vec3::Zero(), Vec3(2, 1, 1), {2, 1, 1});
  EXPECT_EQ(m.face_sets[0].quads, box.find_face_set("x_min")->quads);
}

TEST_F(MeshFile, GmshFileFromItsGeoScript) {
  const HexMesh m = read_mesh_file(ANGIO_TEST_DATA_DIR "/box_gmsh.msh");
  EXPECT_EQ(m.element_count(), 16u);  // 4 × 2 × 2
  EXPECT_EQ(m.node_count(), 45u);
  double volume = 0;
  for (std::size_t e = 0; e < m.element_count(); ++e) volume += hex8_volume(m.element_coordinates(e));
  EXPECT_NEAR(volume, 1000.0 * 500 * 300, 1e-6);
  const std::map<std::string, std::pair<int, double>> planes{{"x_min", {0, 0}},   {"x_max", {0, 1000}},
                                                             {"y_min", {1, 0}},   {"y_max", {1, 500}},
                                                             {"z_min", {2, 0}},   {"z_max", {2, 300}}};
  ASSERT_EQ(m.face_sets.size(), 6u);
  const Vec3 centre(500, 250, 150);
  for (const FaceSet& f : m.face_sets) {
    ASSERT_TRUE(planes.count(f.name)) << f.name;
    EXPECT_EQ(f.normal_axis, planes.at(f.name).first) << f.name;
    EXPECT_NEAR(f.plane_coordinate, planes.at(f.name).second, 1e-9) << f.name;
    double area = 0;
    for (const auto& q : f.quads) {
      const Vec3 a = m.nodes[q[0]], n = (m.nodes[q[1]] - a).cross(m.nodes[q[3]] - a);
      EXPECT_GT(n.dot(a - centre), 0) << f.name << ": every quad outward";
      area += 0.5 * ((m.nodes[q[2]] - a).cross(m.nodes[q[3]] - m.nodes[q[1]])).norm();
    }
    const double want = f.normal_axis == 0 ? 500.0 * 300 : f.normal_axis == 1 ? 1000.0 * 300 : 1000.0 * 500;
    EXPECT_NEAR(area, want, 1e-6) << f.name;
  }
  EXPECT_NO_THROW(validate(m));
  // The physical point and curve are node sets: the origin, and the 5 nodes of the edge y = z = 0.
  ASSERT_EQ(m.node_sets.size(), 2u);
  const NodeSet* origin = m.find_node_set("origin");
  const NodeSet* edge = m.find_node_set("bottom_front_edge");
  ASSERT_TRUE(origin && edge);
  ASSERT_EQ(origin->nodes.size(), 1u);
  EXPECT_EQ(m.nodes[origin->nodes[0]], Vec3::Zero());
  ASSERT_EQ(edge->nodes.size(), 5u);
  for (auto n : edge->nodes) EXPECT_TRUE(m.nodes[n](1) == 0 && m.nodes[n](2) == 0) << m.nodes[n].transpose();
}

// FEBio node sets in both syntaxes: 4.0's id list as the text, 2.5's <node id> children.
TEST_F(MeshFile, FebioNodeSets) {
  const HexMesh m4 = read_mesh_file(write("sets4.feb", feb(kNodes, elements(), "    <NodeSet name=\"top\">7,8,9,10,11,12</NodeSet>\n")));
  ASSERT_EQ(m4.node_sets.size(), 1u);
  EXPECT_EQ(m4.node_sets[0].nodes, (std::vector<std::uint32_t>{6, 7, 8, 9, 10, 11}));
  const HexMesh m25 = read_mesh_file(write("sets25.feb", feb(kNodes, elements(),
      "    <NodeSet name=\"corner\">\n      <node id=\"12\"/>\n      <node id=\"1\"/>\n    </NodeSet>\n", "2.5", "Geometry")));
  EXPECT_EQ(m25.find_node_set("corner")->nodes, (std::vector<std::uint32_t>{0, 11}));
}

TEST_F(MeshFile, EveryRefusalNamesTheFileAndTheLine) {
  const std::string dir = dir_.string() + "/";
  struct Case {
    std::string name, text, where, what;
  };
  std::string duplicate_id = kNodes;
  duplicate_id.replace(duplicate_id.find("id=\"12\""), 7, "id=\"11\"");
  std::string duplicate_place = kNodes;
  duplicate_place.replace(duplicate_place.find(">2,1,1<"), 7, ">1,1,1<");
  std::string unused = std::string(kNodes) + "      <node id=\"13\">5,5,5</node>\n";
  std::string interior = feb(kNodes, elements());
  interior.replace(interior.find("7,10,4,1"), 8, "2,5,11,8");  // the face the two elements share
  std::string not_a_face = feb(kNodes, elements());
  not_a_face.replace(not_a_face.find("7,10,4,1"), 8, "1,2,6,4");
  const std::vector<Case> cases{
      {"tet.feb", feb(kNodes, elements("1,2,5,4", "tet4")), "tet.feb:18:", "only hex8"},
      {"missing.feb", feb(kNodes, elements("1,2,5,4,7,8,11,99")), "missing.feb:19:", "names node 99"},
      {"dupid.feb", feb(duplicate_id, elements()), "dupid.feb:16:", "node id 11 is defined twice"},
      {"dupplace.feb", feb(duplicate_place, elements()), "dupplace.feb:16:", "duplicate nodes"},
      {"inverted.feb", feb(kNodes, elements("7,8,11,10,1,2,5,4")), "inverted.feb:19:", "inverted or degenerate"},
      {"unused.feb", feb(unused, elements()), "unused.feb:17:", "belongs to no element"},
      {"interior.feb", interior, "interior.feb:23:", "inside the mesh"},
      {"notaface.feb", not_a_face, "notaface.feb:23:", "not a face of any element"},
      {"badnumber.feb", feb(std::string(kNodes).replace(std::string(kNodes).find(">1,0,0<"), 7, ">1,O,0<"), elements()),
       "badnumber.feb:6:", "'O' is not a number"},
      {"count.feb", feb(kNodes, elements("1,2,5,4,7,8,11")), "count.feb:19:", "7 values, expected 8"},
      {"version.feb", feb(kNodes, elements(), "", "1.2"), "version.feb:2:", "version '1.2' is not supported"},
      {"broken.feb", "<febio_spec version=\"4.0\">\n<Mesh>\n</febio_spec>\n", "broken.feb:", "not well-formed XML"},
      {"tri.feb", feb(kNodes, elements(), "    <Surface name=\"t\">\n      <tri3 id=\"1\">1,2,4</tri3>\n    </Surface>\n"),
       "tri.feb:26:", "only quad4 faces"},
      {"setnode.feb", feb(kNodes, elements(), "    <NodeSet name=\"s\">\n      <node id=\"1\"/>\n      <node id=\"99\"/>\n    </NodeSet>\n"),
       "setnode.feb:27:", "node set 's' names node 99"},
      {"setname.feb", feb(kNodes, elements(), "    <NodeSet name=\"x_min\">1</NodeSet>\n"), "setname.feb:25:",
       "node set 'x_min': a face set or node set has this name already"},
      {"setempty.feb", feb(kNodes, elements(), "    <NodeSet name=\"s\"></NodeSet>\n"), "setempty.feb:25:", "has no nodes"},
      {"v2.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n", "v2.msh:2:", "export version 4.1"},
      {"binary.msh", "$MeshFormat\n4.1 1 8\n$EndMeshFormat\n", "binary.msh:2:", "binary"},
      {"tets.msh",
       "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n"
       "$Elements\n1 1 1 1\n3 1 4 1\n1 1 2 3 4\n$EndElements\n",
       "tets.msh:18:", "meshed with tetrahedra"},
      {"empty.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n", "empty.msh", "no hexahedra"},
      {"mesh.vtk", "# vtk DataFile Version 3.0\n", "mesh.vtk", "unknown mesh format '.vtk'"},
  };
  for (const Case& c : cases) {
    const std::string message = refusal(c.name, c.text);
    EXPECT_EQ(message.rfind(dir + c.where, 0), 0u) << c.name << ": " << message;
    EXPECT_NE(message.find(c.what), std::string::npos) << c.name << ": " << message;
  }
  EXPECT_NE(refusal("none.feb", "").find("none.feb"), std::string::npos);
}

TEST(BoxDivisions, OnlyTheBuiltInBoxInItsOwnOrder) {
  HexMesh box = make_box_mesh(Vec3(1, 2, 3), Vec3(4, 5, 7), {3, 2, 2});
  EXPECT_EQ(box_divisions(box), (std::array<int, 3>{3, 2, 2}));
  std::swap(box.nodes[0], box.nodes[1]);  // renumbered: no longer the box's order
  EXPECT_EQ(box_divisions(box), (std::array<int, 3>{0, 0, 0}));
  HexMesh moved = make_box_mesh(Vec3::Zero(), Vec3(1, 1, 1), {2, 2, 2});
  moved.nodes[13] += Vec3(0.01, 0, 0);  // the centre node off the grid
  EXPECT_EQ(box_divisions(moved), (std::array<int, 3>{0, 0, 0}));
}
