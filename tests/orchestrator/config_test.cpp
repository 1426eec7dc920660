// The config reader: defaults, every kind of error with its file:line:column, --set overrides,
// the resolved config round trip, and the run id.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "geometry/hex_mesh.hpp"
#include "orchestrator/config/run_config.hpp"
#include "orchestrator/session/init_messages.hpp"
#include "protocol/defaults.hpp"
#include "protocol/transport.hpp"

namespace fs = std::filesystem;
using namespace angio::orchestrator;

namespace {

// The box [0,2]×[0,1]×[0,1] in 2×1×1 hex8 as FEBio 4.0, with the six faces of the built-in box
// (text), and a variant with only x_min and a two-plane set "corner" (only_x_min).
struct HexMeshText {
  std::string text, only_x_min;
};

HexMeshText box_feb() {
  const angio::geometry::HexMesh m =
      angio::geometry::make_box_mesh(angio::geometry::Vec3::Zero(), angio::geometry::Vec3(2, 1, 1), {2, 1, 1});
  std::ostringstream head;
  head << "<febio_spec version=\"4.0\">\n<Mesh>\n<Nodes>\n";
  for (std::size_t n = 0; n < m.nodes.size(); ++n)
    head << "<node id=\"" << n + 1 << "\">" << m.nodes[n][0] << "," << m.nodes[n][1] << "," << m.nodes[n][2] << "</node>\n";
  head << "</Nodes>\n<Elements type=\"hex8\">\n";
  for (std::size_t e = 0; e < m.elements.size(); ++e) {
    head << "<elem id=\"" << e + 1 << "\">";
    for (int a = 0; a < 8; ++a) head << (a ? "," : "") << m.elements[e][a] + 1;
    head << "</elem>\n";
  }
  head << "</Elements>\n";
  auto surface = [&](const std::string& name, const std::vector<const angio::geometry::FaceSet*>& sets) {
    std::ostringstream s;
    s << "<Surface name=\"" << name << "\">\n";
    int id = 0;
    for (const auto* f : sets)
      for (const auto& q : f->quads) s << "<quad4 id=\"" << ++id << "\">" << q[0] + 1 << "," << q[1] + 1 << "," << q[2] + 1 << "," << q[3] + 1 << "</quad4>\n";
    s << "</Surface>\n";
    return s.str();
  };
  std::string all = head.str(), some = head.str();
  for (const auto& f : m.face_sets) all += surface(f.name, {&f});
  some += surface("x_min", {m.find_face_set("x_min")}) + surface("corner", {m.find_face_set("x_max"), m.find_face_set("y_max")});
  return {all + "</Mesh>\n</febio_spec>\n", some + "</Mesh>\n</febio_spec>\n"};
}

class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("angio-config-test-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // Stand-ins for the service executables next to "angio-run".
    for (const char* name : {"angio-growth", "angio-mechanics"}) {
      const auto p = dir_ / name;
      std::ofstream(p) << "#!/bin/sh\n";
      fs::permissions(p, fs::perms::owner_all);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text) {
    const auto p = dir_ / "run.yaml";
    std::ofstream(p) << text;
    return p.string();
  }
  RunConfig load(const std::string& text, std::vector<std::string> overrides = {}) {
    LoadOptions o;
    o.overrides = std::move(overrides);
    o.program_dir = dir_.string();
    return load_config(write(text), o);
  }
  // The problems of a config that must fail.
  std::vector<std::string> problems(const std::string& text, std::vector<std::string> overrides = {}) {
    try {
      load(text, std::move(overrides));
    } catch (const ConfigError& e) {
      return e.problems();
    }
    ADD_FAILURE() << "config was accepted:\n" << text;
    return {};
  }
  std::string path() const { return (dir_ / "run.yaml").string(); }
  fs::path dir_;
};

TEST_F(ConfigTest, EmptyConfigIsTheModelDefaults) {
  const RunConfig c = load("{}\n");
  EXPECT_EQ(c.domain.divisions, (std::array<int, 3>{28, 7, 4}));
  EXPECT_EQ(c.domain.faces.at("x_min"), v1::FIXED);  // LAC by default
  EXPECT_EQ(c.domain.faces.at("y_min"), v1::FREE);
  EXPECT_EQ(c.domain.faces.at("z_max"), v1::SYMMETRY);
  EXPECT_EQ(c.growth.branch_rate(), angio::protocol::default_growth_config().branch_rate());
  EXPECT_EQ(c.mechanics.active_stress().decay(),
            angio::protocol::default_mechanics_config().active_stress().decay());
  EXPECT_EQ(c.growth_launch.command.at(0), (dir_ / "angio-growth").string());
  EXPECT_FALSE(c.mechanics_launch.connect());
  EXPECT_EQ(step_times(c.run).size(), 46u);  // the published schedule to 6 days
}

TEST_F(ConfigTest, ValuesOverlayDefaultsAndDensityScaleGoesToBoth) {
  const RunConfig c = load(
      "growth:\n  branch_rate: 0.25\n  growth_curve: {amplitude: 1000}\n"
      "mechanics:\n  matrix: {youngs_modulus: 2.0e-5}\n  active_stress: {decay: 0.002}\n"
      "density_scale: {reference_density: 2.5}\n");
  EXPECT_DOUBLE_EQ(c.growth.branch_rate(), 0.25);
  EXPECT_DOUBLE_EQ(c.growth.growth_curve().amplitude(), 1000);
  EXPECT_DOUBLE_EQ(c.growth.growth_curve().width(),
                   angio::protocol::default_growth_config().growth_curve().width());
  EXPECT_DOUBLE_EQ(c.mechanics.matrix().youngs_modulus(), 2.0e-5);
  EXPECT_DOUBLE_EQ(c.mechanics.active_stress().decay(), 0.002);
  EXPECT_DOUBLE_EQ(c.growth.density_scale().reference_density(), 2.5);
  EXPECT_DOUBLE_EQ(c.mechanics.active_stress().density_scale().reference_density(), 2.5);
}

TEST_F(ConfigTest, UnknownKeyNamesLineColumnAndAllowedKeys) {
  const auto p = problems("growth:\n  branch_rate: 0.1\n  brnach_rate: 0.2\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind(path() + ":3:3: growth.brnach_rate: unknown key; allowed: ", 0), 0u) << p[0];
  EXPECT_NE(p[0].find("branch_rate"), std::string::npos);
}

TEST_F(ConfigTest, AKeyThatIsNoWordIsQuotedOnOneLine) {
  // What a mangled file makes a key (found by tools/fuzz_configs.py): quoted and escaped, so the
  // message still reads FILE:LINE:COL: "KEY": ...
  const auto p = problems("\"  - 4 boundary:\\tLAC\": 1\ndomain: {boundary: {\"x min\": fixed}}\n");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find(":1:1: \"  - 4 boundary:\\x09LAC\": unknown key; allowed: run, "), std::string::npos) << p[0];
  EXPECT_NE(p[1].find("domain.boundary.\"x min\": not a face of the box"), std::string::npos) << p[1];
}

TEST_F(ConfigTest, WrongTypeIsReported) {
  const auto p = problems("run:\n  seed: many\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], path() + ":2:9: run.seed: must be a non-negative integer (got 'many')");
  const auto q = problems("mechanics:\n  solver:\n    line_search: sometimes\n");
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0], path() + ":3:18: mechanics.solver.line_search: must be true or false (got 'sometimes')");
}

TEST_F(ConfigTest, OutOfRangeIsReported) {
  const auto p = problems("growth:\n  initial_branch_probability: 1.5\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], path() + ":2:31: growth.initial_branch_probability: must be in [0, 1] (got 1.5)");
  const auto q = problems("domain:\n  divisions: [4, 0, 2]\n");
  ASSERT_EQ(q.size(), 1u);
  EXPECT_NE(q[0].find(":2:18: domain.divisions[1]: must be in [1, 4096] (got 0)"), std::string::npos) << q[0];
}

TEST_F(ConfigTest, MissingExecutableIsReported) {
  const auto p = problems("mechanics:\n  launch:\n    command: [./no-such-backend, --fast]\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], path() + ":3:14: mechanics.launch.command: executable './no-such-backend' not found");
}

TEST_F(ConfigTest, EveryProblemIsCollected) {
  const auto p = problems("run: {end_time: -1}\ngrowth: {vessel_radius: 0, colour: red}\n");
  EXPECT_EQ(p.size(), 3u);
}

TEST_F(ConfigTest, BadEnumListsAllowedValues) {
  const auto p = problems("growth: {fibril_update: sometimes}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("allowed: total_deformation, compounding"), std::string::npos) << p[0];
}

TEST_F(ConfigTest, TraceModesAndTheirMistakes) {
  EXPECT_EQ(load("{}\n").run.trace, "slim");
  EXPECT_EQ(load("run: {trace: off}\n").run.trace, "off");
  EXPECT_EQ(load("{}\n", {"run.trace=full"}).run.trace, "full");
  auto p = problems("run: {trace: none}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("run.trace"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("allowed: slim, full, off"), std::string::npos) << p[0];
  // The old key is named with its replacement, at its line.
  p = problems("run:\n  trace_network: reference\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind(path() + ":2:", 0), 0u) << p[0];
  EXPECT_NE(p[0].find("renamed: use run.trace: slim"), std::string::npos) << p[0];
  // A checkpoint without a trace could never be resumed.
  p = problems("run: {trace: off, checkpoint_interval: 2}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("run.checkpoint_interval"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("needs a trace"), std::string::npos) << p[0];
}

// domain.mesh: a file instead of size/divisions, its face sets as the boundary's names.
TEST_F(ConfigTest, ProbesAddToTheBoxContractionAndSayWhatIsWrongWhere) {
  // A box has exx, eyy, ezz; the config's probes come after them, one of the same name replaces it.
  const RunConfig c = load(
      "domain: {size: [100, 50, 20], divisions: [4, 2, 2]}\n"
      "probes:\n"
      "  centre: {displacement: [50, 25, 10]}\n"
      "  top: {displacement: z_max}\n"
      "  gap: {distance: [[0, 0, 0], x_max]}\n"
      "  eyy: {strain: [[100, 50, 20], [100, 0, 20]], direction: [0, 1, 0]}\n");
  std::vector<std::string> names;
  for (const auto& col : c.probe_set->columns()) names.push_back(col.name);
  EXPECT_EQ(names, (std::vector<std::string>{"exx", "eyy", "ezz", "centre_ux", "centre_uy", "centre_uz", "top_ux",
                                             "top_uy", "top_uz", "gap"}));
  EXPECT_EQ(c.probes[1].kind, angio::geometry::ProbeKind::Strain);
  // The resolved config reads back to the same probes, and they are part of the run id.
  std::ofstream(dir_ / "resolved.yaml") << resolved_yaml(c);
  LoadOptions o;
  o.program_dir = dir_.string();
  EXPECT_EQ(load_config((dir_ / "resolved.yaml").string(), o).probes, c.probes);
  EXPECT_NE(make_run_id(c), make_run_id(load("domain: {size: [100, 50, 20], divisions: [4, 2, 2]}\n")));

  auto p = problems("probes:\n  far: {displacement: [1e6, 0, 0]}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("run.yaml:2:8: probes.far: the point (1e+06, 0, 0) is outside the mesh"), std::string::npos) << p[0];
  p = problems("probes:\n  a: {displacement: rim}\n  b: {strain: [[0, 0, 0]]}\n  c: {distance: [x_min, x_max], direction: [1, 0, 0]}\n"
               "  d: {displacement: [0, 0, 0], strain: [x_min, x_max]}\n  e f: {displacement: x_min}\n");
  ASSERT_EQ(p.size(), 4u) << ::testing::PrintToString(p);  // "rim" is checked once the others are right
  EXPECT_NE(p[0].find(":3:"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("probes.b.strain: must be a list of two points"), std::string::npos) << p[0];
  EXPECT_NE(p[1].find("probes.c.direction: only strain and contraction probes have a direction"), std::string::npos) << p[1];
  EXPECT_NE(p[2].find("probes.d: needs exactly one of displacement"), std::string::npos) << p[2];
  EXPECT_NE(p[3].find("probes.\"e f\": a probe name is letters, digits and _"), std::string::npos) << p[3];
  p = problems("probes:\n  a: {displacement: rim}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("probes.a: the mesh has no face set or node set 'rim'"), std::string::npos) << p[0];
}

TEST_F(ConfigTest, ADisplacedFaceCarriesItsDisplacementToTheInit) {
  const RunConfig c = load("domain: {boundary: {x_min: fixed, x_max: {displacement: [120, 0, -5]}, y_max: symmetry}}\n");
  EXPECT_EQ(c.domain.faces.at("x_max"), v1::DISPLACED);
  EXPECT_EQ(c.domain.displacement.at("x_max"), (std::array<double, 3>{120, 0, -5}));
  const auto init = mechanics_init(c, *c.domain.mesh);
  bool found = false;
  for (const auto& bc : init.init().boundary())
    if (bc.face_set() == "x_max") {
      found = true;
      EXPECT_EQ(bc.kind(), v1::DISPLACED);
      EXPECT_EQ(std::vector<double>(bc.displacement().begin(), bc.displacement().end()), (std::vector<double>{120, 0, -5}));
    } else {
      EXPECT_EQ(bc.displacement_size(), 0) << bc.face_set();
    }
  EXPECT_TRUE(found);
  std::ofstream(dir_ / "resolved.yaml") << resolved_yaml(c);
  LoadOptions o;
  o.program_dir = dir_.string();
  const RunConfig again = load_config((dir_ / "resolved.yaml").string(), o);
  EXPECT_EQ(again.domain.displacement, c.domain.displacement);
  EXPECT_EQ(make_run_id(again), make_run_id(c));
  EXPECT_NE(make_run_id(c), make_run_id(load("domain: {boundary: {x_min: fixed, x_max: {displacement: [121, 0, -5]}}}\n")));
  auto p = problems("domain: {boundary: {x_max: {displacement: [1, 2]}}}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("domain.boundary.x_max.displacement: must be a list of 3 numbers"), std::string::npos) << p[0];
  p = problems("domain: {boundary: {x_max: {move: [1, 2, 3]}}}\n");
  ASSERT_FALSE(p.empty());
  EXPECT_NE(p[0].find("domain.boundary.x_max.move: unknown key; allowed: displacement"), std::string::npos) << p[0];
  p = problems("domain: {boundary: {x_max: clamped}}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("allowed: free, symmetry, fixed, or {displacement: [ux, uy, uz]}"), std::string::npos) << p[0];
}

TEST_F(ConfigTest, MeshFileAndItsFaceSets) {
  const HexMeshText box = box_feb();
  std::ofstream(dir_ / "box.feb") << box.text;
  const RunConfig c = load("domain: {mesh: box.feb, boundary: LAC}\n");
  EXPECT_EQ(c.domain.mesh_file, (dir_ / "box.feb").string());  // relative to the config's folder
  EXPECT_EQ(c.domain.mesh->element_count(), 2u);
  EXPECT_EQ(c.domain.faces.at("x_min"), v1::FIXED);
  // The physics section names the mesh by content: the built-in box of the same shape agrees.
  const RunConfig same = load("domain: {size: [2, 1, 1], divisions: [2, 1, 1], boundary: LAC}\n");
  EXPECT_EQ(c.domain.mesh_digest, same.domain.mesh_digest);
  EXPECT_EQ(physics_yaml(c), physics_yaml(same));
  EXPECT_EQ(make_run_id(c), make_run_id(same));
  EXPECT_NE(resolved_yaml(c), resolved_yaml(same));  // the resolved config says where it came from

  auto p = problems("domain: {mesh: box.feb, size: [1, 1, 1]}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("domain.size: not with domain.mesh"), std::string::npos) << p[0];
  p = problems("domain: {mesh: box.feb, boundary: {x_min: fixed, top: free}}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("domain.boundary.top: not a face set of the mesh file; its face sets: x_min, x_max"),
            std::string::npos) << p[0];
  std::ofstream(dir_ / "two.feb") << box.only_x_min;
  p = problems("domain: {mesh: two.feb, boundary: SAC}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("the preset 'SAC' needs a face set 'x_max'"), std::string::npos) << p[0];
  p = problems("domain: {mesh: two.feb, boundary: {corner: symmetry}}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("domain.boundary.corner: a symmetry face set must lie in a plane"), std::string::npos) << p[0];
  // --set domain.mesh swaps the box of a config for the file; with --set divisions too it is refused.
  const RunConfig swapped = load("domain: {size: [9, 9, 9], divisions: [3, 3, 3], boundary: LAC}\n", {"domain.mesh=box.feb"});
  EXPECT_EQ(swapped.domain.mesh_digest, c.domain.mesh_digest);
  p = problems("domain: {size: [9, 9, 9], boundary: LAC}\n", {"domain.mesh=box.feb", "domain.divisions=[2,1,1]"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("domain.divisions: not with domain.mesh"), std::string::npos) << p[0];
  p = problems("domain: {mesh: nowhere.msh}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("domain.mesh: " + (dir_ / "nowhere.msh").string() + ": cannot open"), std::string::npos) << p[0];
  // A node set of the file is a probe's set too (its nodes' mean), like a face set.
  std::string with_set = box.text;
  with_set.replace(with_set.find("</Mesh>"), 7, "<NodeSet name=\"marks\">1,6</NodeSet>\n</Mesh>");
  std::ofstream(dir_ / "marked.feb") << with_set;
  const RunConfig marked = load("domain: {mesh: marked.feb, boundary: LAC}\nprobes: {m: {displacement: marks}, gap: {distance: [marks, x_max]}}\n");
  EXPECT_EQ(marked.probe_set->columns().size(), 3u + 3u + 1u);  // exx, eyy, ezz (a box), m_u*, gap
  const std::vector<double> u(3 * marked.domain.mesh->node_count(), 0.5);
  EXPECT_NEAR(marked.probe_set->evaluate(u)[6], std::sqrt(1.25), 1e-15);  // (0,0,0) and (2,1,0): mean (1, .5, 0); x_max: (2, .5, .5)
}

TEST_F(ConfigTest, YamlSyntaxErrorHasItsPosition) {
  const auto p = problems("growth: {branch_rate: 0.1\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind(path() + ":", 0), 0u);
  EXPECT_NE(p[0].find("(yaml)"), std::string::npos);
}

TEST_F(ConfigTest, OverridesApplyBeforeValidation) {
  const RunConfig c = load("growth: {branch_rate: 0.1}\n",
                           {"growth.branch_rate=0.3", "domain.divisions=[4,2,2]",
                            "mechanics.launch.endpoint=tcp://127.0.0.1:5999", "run.seed=42"});
  EXPECT_DOUBLE_EQ(c.growth.branch_rate(), 0.3);
  EXPECT_EQ(c.domain.divisions, (std::array<int, 3>{4, 2, 2}));
  EXPECT_TRUE(c.mechanics_launch.connect());
  EXPECT_EQ(c.mechanics_launch.endpoint, "tcp://127.0.0.1:5999");
  EXPECT_EQ(c.run.seed, 42u);
}

// Issue #14, finding 4: text that yaml-cpp would leave unread is a problem with its file, line
// and key, never a run of something else.
TEST_F(ConfigTest, TextTheReaderWouldNotReadIsRefused) {
  auto only = [&](const std::string& text, const std::string& expected) {
    const auto p = problems(text);
    ASSERT_EQ(p.size(), 1u) << text;
    EXPECT_NE(p[0].find(expected), std::string::npos) << p[0];
    EXPECT_EQ(p[0].rfind(path(), 0), 0u) << p[0];
  };
  // An indented first line: the rest of the file was a second document, and the run used defaults.
  only("  growth:\n    fragment_count: 20\ndomain:\n  divisions: [4, 2, 2]\n",
       ":3:1: this line is indented less than the first line");
  only("run: {seed: 3}\n---\nrun: {seed: 4}\n", ":3:1: a second YAML document (after '---')");
  only("growth:\n  fragment_count: 20\n  fragment_count: 2000\n",
       ":3:3: growth.fragment_count: duplicate key (first at line 2)");
  only("run: {seed: 3, seed: 4}\n", "run.seed: duplicate key (first at line 1)");
  only("run:\n  seed: !!int 3\n", ":2:9: run.seed: the tag 'tag:yaml.org,2002:int' is not understood");
  only("growth: !fast\n  fragment_count: 2\n", "growth: the tag '!fast' is not understood");
  only("", "the config is empty");
  only("# nothing but a comment\n", "the config is empty");
  // A trailing document marker with nothing after it leaves nothing unread.
  EXPECT_EQ(load("run: {seed: 3}\n---\n").run.seed, 3u);
}

TEST_F(ConfigTest, AnOverridePathWithAnEmptyPartIsRefused) {
  for (const char* o : {"run.output_dir.=1", "run..seed=1", ".run.seed=1"}) {
    const auto p = problems("{}\n", {o});
    ASSERT_EQ(p.size(), 1u) << o;
    EXPECT_NE(p[0].find("empty key in the path"), std::string::npos) << p[0];
  }
  const auto p = problems("{}\n", {"growth={fragment_count: 2, fragment_count: 3}"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("--set:growth.fragment_count: duplicate key", 0), 0u) << p[0];
}

// Issue #14, finding 5: each of these passed validation and then died in bad_alloc or never left
// step 0; each is refused now before anything starts, naming the value and the limit.
TEST_F(ConfigTest, SizesBeyondTheResourceLimitsAreRefusedAtValidation) {
  auto refused = [&](std::vector<std::string> overrides, const std::string& expected) {
    const auto p = problems("{}\n", std::move(overrides));
    ASSERT_EQ(p.size(), 1u) << expected;
    EXPECT_NE(p[0].find(expected), std::string::npos) << p[0];
  };
  refused({"growth.fragment_count=4294967295"}, "--set:growth.fragment_count: must be <= 1e+07 (got 4294967295)");
  refused({"growth.seeding_density_per_ml=1e300"}, "--set:growth.seeding_density_per_ml: must be in (0, 1e+09]");
  refused({"growth.seeding_density_per_ml=1e9"},
          "--set:growth.seeding_density_per_ml: seeds 42281250 fragments in the gel, over the limit of 10000000");
  refused({"run.time_steps=fixed", "run.dt=1e-9"},
          "--set:run.dt: 1e-09 days gives 6000000000 steps to run.end_time 6.0 days, over the limit of 100000");
  refused({"run.end_time=1e6"}, "--set:run.end_time: gives at least 1569858");
  refused({"domain.divisions=[4096, 4096, 4096]"},
          "--set:domain.divisions: 68719476736 elements, over the limit of 1000000 (memory estimate: mechanics ~");
  refused({"coupling.solves_per_step=4294967295"}, "--set:coupling.solves_per_step: must be in [1, 1000]");
  refused({"run.time_steps=fixed", "run.dt=0.0001", "coupling.solves_per_step=1000"},
          "--set:coupling.solves_per_step: 60000000 solves over 60000 steps, over the limit of 1000000");
  // The default LAC run is far inside every limit.
  EXPECT_NO_THROW(load("{}\n"));
}

TEST_F(ConfigTest, OverrideErrorsNameTheOverride) {
  auto p = problems("{}\n", {"growth.no_such_key=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("--set:growth.no_such_key: unknown key; allowed: ", 0), 0u) << p[0];
  p = problems("{}\n", {"growth.branch_rate=-2"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "--set:growth.branch_rate: must be >= 0 (got -2)");
  p = problems("run: {seed: 1}\n", {"run.seed.x=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "--set:run.seed.x: run.seed is not a section");
  p = problems("{}\n", {"novalue"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "--set:novalue: expected key.path=value");
}

TEST_F(ConfigTest, ConnectAndSpawnAreExclusive) {
  const auto p = problems("mechanics:\n  launch: {endpoint: 'tcp://127.0.0.1:1', command: [angio-mechanics]}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("not both"), std::string::npos);
  const auto q = problems("growth:\n  launch: {endpoint: 'http://x'}\n");
  ASSERT_EQ(q.size(), 1u);
  EXPECT_NE(q[0].find("growth.launch.endpoint"), std::string::npos);
}

TEST_F(ConfigTest, CurveKeysAreReadRelativeToTheConfigAndPrintedAsFiles) {
  const auto server = angio::protocol::generate_curve_key_pair();
  const auto client = angio::protocol::generate_curve_key_pair();
  fs::create_directories(dir_ / "keys");
  std::ofstream(dir_ / "keys/mechanics.pub") << server.public_key << "\n";
  std::ofstream(dir_ / "keys/me.key") << client.secret_key << "\n";
  const RunConfig c = load(
      "mechanics:\n  launch:\n    endpoint: 'tcp://10.0.0.2:5602'\n"
      "    curve: {server_public_key: keys/mechanics.pub, client_secret_key: keys/me.key}\n");
  const auto& l = c.mechanics_launch;
  EXPECT_EQ(l.curve.server_public, server.public_key);
  EXPECT_EQ(l.curve.client_secret, client.secret_key);
  EXPECT_EQ(l.curve.client_public, client.public_key);  // derived from the secret
  EXPECT_EQ(l.curve_server_public_key_file, (dir_ / "keys/mechanics.pub").string());
  // The resolved config names the files, never a key, and loads back to the same keys.
  const std::string yaml = resolved_yaml(c);
  EXPECT_EQ(yaml.find(client.secret_key), std::string::npos);
  EXPECT_NE(yaml.find((dir_ / "keys/me.key").string()), std::string::npos);
  const RunConfig again = load(yaml);
  EXPECT_EQ(again.mechanics_launch.curve.client_secret, client.secret_key);
  EXPECT_FALSE(c.growth_launch.curve.enabled());
}

TEST_F(ConfigTest, CurveMistakesAreNamed) {
  std::ofstream(dir_ / "bad.pub") << "short\n";
  auto p = problems("mechanics:\n  launch: {curve: {server_public_key: bad.pub}}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("mechanics.launch.curve: CurveZMQ keys are for a connection to a remote service"), std::string::npos) << p[0];
  p = problems("mechanics:\n  launch:\n    endpoint: 'tcp://10.0.0.2:1'\n    curve: {server_public_key: bad.pub}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind(path() + ":4:", 0), 0u) << p[0];
  EXPECT_NE(p[0].find("mechanics.launch.curve.server_public_key: " + (dir_ / "bad.pub").string() +
                      ": not a 40-character Z85 CURVE key"),
            std::string::npos)
      << p[0];
  p = problems("growth:\n  launch:\n    endpoint: 'tcp://10.0.0.2:1'\n    curve: {client_secret_key: x.key}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("growth.launch.curve.server_public_key: required"), std::string::npos) << p[0];
}

TEST_F(ConfigTest, PresetsAndExplicitBoundaries) {
  EXPECT_EQ(load("domain: {boundary: SAC}\n").domain.faces.at("y_min"), v1::FIXED);
  const auto unc = load("domain: {boundary: UNC}\n").domain.faces;
  for (const auto& [face, kind] : unc) EXPECT_NE(kind, v1::FIXED) << face;
  const RunConfig c = load("domain:\n  boundary: {z_min: fixed, x_max: symmetry}\n");
  EXPECT_EQ(c.domain.boundary, "explicit");
  EXPECT_EQ(c.domain.faces.at("z_min"), v1::FIXED);
  EXPECT_EQ(c.domain.faces.at("x_max"), v1::SYMMETRY);
  EXPECT_EQ(c.domain.faces.at("y_max"), v1::FREE);
  const auto p = problems("domain: {boundary: XYZ}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("unknown preset 'XYZ'"), std::string::npos);
}

TEST_F(ConfigTest, ResolvedConfigRoundTrips) {
  const RunConfig a = load(
      "run: {seed: 3, time_steps: fixed, dt: 0.25, end_time: 2}\n"
      "domain: {boundary: {x_min: fixed}}\ngrowth: {branch_rate: 0.1234567890123}\n");
  const std::string text = resolved_yaml(a);
  const RunConfig b = load(text);
  EXPECT_EQ(resolved_yaml(b), text);
  EXPECT_EQ(make_run_id(a), make_run_id(b));
  EXPECT_DOUBLE_EQ(b.growth.branch_rate(), 0.1234567890123);
  EXPECT_EQ(step_times(b.run).size(), 8u);
}

TEST_F(ConfigTest, RunIdFollowsPhysicsNotOutputDir) {
  const std::string base = "growth: {branch_rate: 0.1}\n";
  EXPECT_EQ(make_run_id(load(base, {"run.output_dir=a"})), make_run_id(load(base, {"run.output_dir=b"})));
  EXPECT_NE(make_run_id(load(base)), make_run_id(load(base, {"run.seed=2"})));
  EXPECT_NE(make_run_id(load(base)), make_run_id(load(base, {"growth.branch_rate=0.2"})));
  EXPECT_EQ(make_run_id(load(base)).size(), 16u);
}

// Symmetry planes of any orientation reach mechanics as normal·x = offset; planes that are not
// mutually orthogonal (here two parallel ones) are refused, naming both.
TEST_F(ConfigTest, TiltedSymmetryPlanesAndPlanesThatDoNotMeetAtRightAngles) {
  LoadOptions o;
  o.program_dir = dir_.string();
  const RunConfig c = load_config(std::string(ANGIO_CONFIG_DIR) + "/disc_turned.yaml", o);
  const auto init = mechanics_init(c, *c.domain.mesh);
  ASSERT_EQ(init.init().symmetry_planes_size(), 2);
  for (const auto& p : init.init().symmetry_planes()) {
    ASSERT_EQ(p.normal_size(), 3);
    const double angle = std::atan2(std::abs(p.normal(1)), std::abs(p.normal(0))) * 180 / M_PI;
    EXPECT_TRUE(std::abs(angle - 30) < 1e-9 || std::abs(angle - 60) < 1e-9) << angle;  // normals at 120° and 30°
    EXPECT_NEAR(p.normal(2), 0.0, 1e-12);
    EXPECT_NEAR(p.offset(), 0.0, 1e-9);  // both planes pass through the disc's axis
  }
  auto p = problems("domain: {boundary: {x_min: symmetry, x_max: symmetry}}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("the symmetry planes 'x_max' and 'x_min' meet at 0.0° (or are parallel): only mutually orthogonal"),
            std::string::npos) << p[0];
}

TEST_F(ConfigTest, ShippedConfigsAreValid) {
  LoadOptions o;
  o.program_dir = dir_.string();
  for (const char* name : {"lac.yaml", "unc.yaml", "sac.yaml", "small.yaml", "square_gel.yaml", "lac_angiofe2015.yaml",
                           "disc.yaml", "disc_turned.yaml", "anchored_strip.yaml", "lac_feb.yaml"}) {
    const std::string p = std::string(ANGIO_CONFIG_DIR) + "/" + name;
    RunConfig c;
    ASSERT_NO_THROW(c = load_config(p, o)) << p;
    if (std::string(name).rfind("lac", 0) == 0 || std::string(name) == "unc.yaml" || std::string(name) == "sac.yaml" ||
        std::string(name) == "square_gel.yaml") {
      EXPECT_EQ(c.domain.divisions[0] * c.domain.divisions[1] * c.domain.divisions[2], 784);
      EXPECT_EQ(step_times(c.run).size(), 46u);
    }
  }
}

// The reference-code profile is lac.yaml with every released-code rule switched, and nothing else
// (docs/validation.md, "Reference-code profile").
TEST_F(ConfigTest, ReferenceCodeProfileSwitchesTheReleasedCodesRulesAndNothingElse) {
  LoadOptions o;
  o.program_dir = dir_.string();
  RunConfig lac = load_config(std::string(ANGIO_CONFIG_DIR) + "/lac.yaml", o);
  RunConfig code = load_config(std::string(ANGIO_CONFIG_DIR) + "/lac_angiofe2015.yaml", o);
  EXPECT_EQ(code.density_scale.mode(), v1::RELEASED_CODE);
  auto& g = code.growth;
  EXPECT_EQ(g.anastomosis_distance(), 5.0);
  EXPECT_TRUE(g.anastomosis_to_segment_ends());
  EXPECT_FALSE(g.fibril_sign_follows_parent());
  EXPECT_TRUE(g.fibril_sign_by_tip_end());
  EXPECT_TRUE(g.branch_as_released_code());
  EXPECT_TRUE(g.initial_branch_or_draw());
  EXPECT_FALSE(g.boundary_segments_can_branch());
  EXPECT_EQ(g.fibril_update(), v1::TOTAL_F_COMPOUNDING);
  auto& a = *code.mechanics.mutable_active_stress();
  EXPECT_EQ(a.symmetry_image_rule(), v1::TRANSLATION_UNFLIPPED);
  EXPECT_TRUE(a.forward_fan());
  auto& ve = *code.mechanics.mutable_viscoelastic();
  EXPECT_EQ(ve.time_scheme(), v1::PUBLISHED);  // the code's fixed Δt per solve
  auto& fibres = *code.mechanics.mutable_fibres();
  EXPECT_EQ(fibres.quadrature_points(), 320u);  // the code's icosahedral rule, without its mirror image
  // Put the model's values back: then the sections equal lac.yaml's.
  const auto& m = lac.growth;
  g.set_anastomosis_distance(m.anastomosis_distance());
  g.set_anastomosis_to_segment_ends(m.anastomosis_to_segment_ends());
  g.set_fibril_sign_follows_parent(m.fibril_sign_follows_parent());
  g.set_fibril_sign_by_tip_end(m.fibril_sign_by_tip_end());
  g.set_branch_as_released_code(m.branch_as_released_code());
  g.set_initial_branch_or_draw(m.initial_branch_or_draw());
  g.set_boundary_segments_can_branch(m.boundary_segments_can_branch());
  g.set_fibril_update(m.fibril_update());
  a.set_symmetry_image_rule(lac.mechanics.active_stress().symmetry_image_rule());
  a.set_forward_fan(lac.mechanics.active_stress().forward_fan());
  ve.set_time_scheme(lac.mechanics.viscoelastic().time_scheme());
  fibres.set_quadrature_points(lac.mechanics.fibres().quadrature_points());
  code.density_scale.set_mode(lac.density_scale.mode());
  for (RunConfig* c : {&lac, &code}) {  // the sections as written, and the copies of density_scale
    c->growth.clear_config_yaml();
    c->mechanics.clear_config_yaml();
    c->growth.clear_density_scale();
    c->mechanics.mutable_active_stress()->clear_density_scale();
  }
  EXPECT_EQ(code.growth.SerializeAsString(), lac.growth.SerializeAsString());
  EXPECT_EQ(code.mechanics.SerializeAsString(), lac.mechanics.SerializeAsString());
  EXPECT_EQ(code.density_scale.SerializeAsString(), lac.density_scale.SerializeAsString());
}


// --- fidelity: {contraction_error: E} (orchestrator/fidelity/) ---------------------------------

// A table of three rows the tests control (the shipped one is a measurement and changes with it).
const char* kFidelityTable = R"({"format": "angiocosim fidelity table 1",
  "measured_on": {"scene": "TEST", "date": "2026-12-22", "solves": 3},
  "floor": {"contraction_error": 1e-6, "displacement_error": 1e-5},
  "rows": [
    {"name": "reference", "settings": ["fibres.quadrature_points=2560", "solver.residual_tolerance=1e-10"],
     "seconds_per_solve": 1.2, "contraction_error": 1e-6, "displacement_error": 1e-5},
    {"name": "default", "settings": ["fibres.quadrature_points=640", "solver.residual_tolerance=1e-8"],
     "seconds_per_solve": 0.5, "contraction_error": 3e-5, "displacement_error": 1e-3},
    {"name": "cheap", "settings": ["backend=small_strain", "fibres.quadrature_points=80", "solver.residual_tolerance=1e-6"],
     "seconds_per_solve": 0.4, "contraction_error": 6e-4, "displacement_error": 3e-2}]})";

class FidelityConfigTest : public ConfigTest {
 protected:
  void SetUp() override {
    ConfigTest::SetUp();
    std::ofstream(dir_ / "table.json") << kFidelityTable;
  }
};

TEST_F(FidelityConfigTest, TheChosenRowIsWrittenIntoMechanicsAndMadeAgainFromTheResolvedConfig) {
  const RunConfig c = load("fidelity: {contraction_error: 1e-3, table: table.json}\n");
  ASSERT_TRUE(c.fidelity);
  EXPECT_EQ(c.fidelity->chosen.name, "cheap");
  EXPECT_EQ(c.mechanics.backend(), "small_strain");
  EXPECT_EQ(c.mechanics.fibres().quadrature_points(), 80u);
  EXPECT_DOUBLE_EQ(c.mechanics.solver().residual_tolerance(), 1e-6);
  EXPECT_EQ(c.fidelity_table_file, (dir_ / "table.json").string());
  // The resolved config pins every value, the chosen row's too: the same choice, the same text.
  const std::string resolved = resolved_yaml(c);
  const RunConfig again = load(resolved);
  ASSERT_TRUE(again.fidelity);
  EXPECT_EQ(again.fidelity->chosen.name, "cheap");
  EXPECT_EQ(resolved_yaml(again), resolved);
  EXPECT_EQ(make_run_id(again), make_run_id(c));
  // The run id is the physics: the same values written by hand are the same run.
  EXPECT_EQ(make_run_id(load("mechanics: {backend: small_strain, fibres: {quadrature_points: 80}, solver: {residual_tolerance: 1e-6}}\n")),
            make_run_id(c));
}

TEST_F(FidelityConfigTest, WhatTheSceneWritesStandsAndTheRowThatWouldChangeItIsPassedOver) {
  const RunConfig c = load("fidelity: {contraction_error: 1e-3, table: table.json}\nmechanics:\n  backend: finite_strain\n");
  ASSERT_TRUE(c.fidelity);
  EXPECT_EQ(c.fidelity->chosen.name, "default");
  EXPECT_EQ(c.mechanics.backend(), "finite_strain");
  ASSERT_EQ(c.fidelity->passed_over.size(), 1u);
  EXPECT_NE(c.fidelity->passed_over[0].find(path() + ":3:12: mechanics.backend"), std::string::npos) << c.fidelity->passed_over[0];
  // A --set pins a key as the file does.
  EXPECT_EQ(load("fidelity: {contraction_error: 1e-3, table: table.json}\n", {"mechanics.fibres.quadrature_points=640"})
                .fidelity->chosen.name,
            "default");
}

TEST_F(FidelityConfigTest, AStrictTargetIsRefusedAtItsKeyAndNothingStarts) {
  const auto p = problems("fidelity:\n  contraction_error: 1e-9\n  table: table.json\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find(path() + ":2:22: fidelity.contraction_error: no setting of " + (dir_ / "table.json").string()),
            std::string::npos) << p[0];
  EXPECT_NE(p[0].find("the most accurate, 'reference', is known only to max |Δε| 1e-06"), std::string::npos) << p[0];
}

TEST_F(FidelityConfigTest, ABadSectionOrTableIsReportedWhereItIsWritten) {
  auto p = problems("fidelity: {contraction_error: -1}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find(":1:31: fidelity.contraction_error: must be > 0"), std::string::npos) << p[0];
  p = problems("fidelity: {table: table.json}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("fidelity: needs contraction_error"), std::string::npos) << p[0];
  p = problems("fidelity: {contraction_error: 1e-3, precision: 2}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("fidelity.precision: unknown key"), std::string::npos) << p[0];
  p = problems("fidelity: {contraction_error: 1e-3, table: missing.json}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("fidelity.table: " + (dir_ / "missing.json").string() + ": cannot be read"), std::string::npos) << p[0];
  std::ofstream(dir_ / "bad.json") << R"({"format": "angiocosim fidelity table 1", "measured_on": {"scene": "X"}, "rows": []})";
  p = problems("fidelity: {contraction_error: 1e-3, table: bad.json}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("floor.contraction_error: missing or not a number"), std::string::npos) << p[0];
}

TEST_F(FidelityConfigTest, ARowValueThisBuildRefusesIsReportedAsTheRowsNotTheFiles) {
  std::ofstream(dir_ / "odd.json") << R"({"format": "angiocosim fidelity table 1", "measured_on": {"scene": "X"},
    "floor": {"contraction_error": 0, "displacement_error": 0},
    "rows": [{"name": "odd", "settings": ["fibres.quadrature_points=7"], "seconds_per_solve": 0.1,
              "contraction_error": 0, "displacement_error": 0}]})";
  const auto p = problems("fidelity: {contraction_error: 1e-3, table: odd.json}\n");
  ASSERT_FALSE(p.empty());
  EXPECT_NE(p[0].find("fidelity 'odd':mechanics.fibres.quadrature_points"), std::string::npos) << p[0];
}

TEST_F(FidelityConfigTest, WithoutATableTheShippedOneIsUsedAndItsCheapestRowMeetsALooseTarget) {
  const FidelityTable& shipped = shipped_fidelity_table();
  const FidelityRow* cheapest = &shipped.rows.front();
  for (const auto& r : shipped.rows)
    if (r.seconds_per_solve < cheapest->seconds_per_solve) cheapest = &r;
  const RunConfig c = load("fidelity: {contraction_error: 1}\n");  // every row meets ε within 1
  ASSERT_TRUE(c.fidelity);
  EXPECT_EQ(c.fidelity->chosen.name, cheapest->name);
  EXPECT_EQ(c.fidelity->table_origin, "the shipped fidelity table");
  EXPECT_TRUE(c.fidelity_table_file.empty());
  EXPECT_EQ(resolved_yaml(c).find("table:"), std::string::npos);
}

}  // namespace

// docs/parameters.md is generated (angio-run --list-parameters > docs/parameters.md); a change to
// an annotation in messages.proto must come with the regenerated page.
TEST(ParameterReference, DocsParametersMdIsCurrent) {
  std::ifstream in(std::string(ANGIO_DOCS_DIR) + "/parameters.md");
  ASSERT_TRUE(in) << "docs/parameters.md is missing";
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), parameter_reference())
      << "docs/parameters.md is stale: regenerate it with build/bin/angio-run --list-parameters > docs/parameters.md";
}
