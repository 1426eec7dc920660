// VTK XML output, checked by an independent reader (check_vtk.py: Python's XML parser, base64
// and struct) that parses the files back: structure, array sizes, values and time values.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "geometry/hex_mesh.hpp"
#include "orchestrator/output/vtk_writer.hpp"
#include "orchestrator/observers/checkpoints.hpp"
#include "orchestrator/observers/frames.hpp"

namespace fs = std::filesystem;
using namespace angio::orchestrator;

namespace {

std::string run_checker(const std::string& dir, const std::string& args, int& status) {
  const std::string cmd = std::string("/usr/bin/python3 ") + ANGIO_CHECK_VTK + " " + dir + " " + args + " 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, p)) out.append(buffer, n);
  status = ::pclose(p);
  return out;
}

TEST(Base64, MatchesRfc4648Vectors) {
  auto enc = [](const std::string& s) {
    return base64_encode(reinterpret_cast<const unsigned char*>(s.data()), s.size());
  };
  EXPECT_EQ(enc(""), "");
  EXPECT_EQ(enc("f"), "Zg==");
  EXPECT_EQ(enc("fo"), "Zm8=");
  EXPECT_EQ(enc("foo"), "Zm9v");
  EXPECT_EQ(enc("foob"), "Zm9vYg==");
  EXPECT_EQ(enc("foobar"), "Zm9vYmFy");
}

TEST(VtkWriter, RejectsArraysOfTheWrongSize) {
  EXPECT_THROW(write_vtu("/tmp/never.vtu", 0, {0, 0, 0}, {}, {{"u", 3, {1, 2}}}, {}),
               std::invalid_argument);
  EXPECT_THROW(write_vtp("/tmp/never.vtp", 0, {0, 0, 0}, {0, 1}, {}, {}), std::invalid_argument);
}

// Two frames of a 2×1×1 mesh through FrameWriter; the checker must read back the same sums.
TEST(VtkWriter, FramesReadBackWithArraysAndTimes) {
  const fs::path dir = fs::temp_directory_path() / ("angio-vtk-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto mesh = angio::geometry::make_box_mesh({0, 0, 0}, {2, 1, 1}, {2, 1, 1});
  const std::size_t nodes = mesh.node_count(), elements = mesh.element_count();
  ASSERT_EQ(nodes, 12u);
  FrameWriter frames(dir.string(), mesh, 3.5);
  for (int f = 0; f < 2; ++f) {
    v1::GrowthReply g;
    v1::MechanicsReply m;
    for (std::size_t e = 0; e < elements; ++e) g.add_phi(0.01 * (f + 1));
    for (std::size_t n = 0; n < nodes; ++n) {
      g.add_density(3.0);
      for (int c = 0; c < 3; ++c) m.mutable_kinematics()->add_displacement(f * 0.5);
      m.mutable_kinematics()->add_jacobian(1.0);
      // F = diag(1 + 0.1 f, 1, 1): E_xx = ½((1 + 0.1 f)² − 1), every other component 0.
      for (int c = 0; c < 9; ++c)
        m.mutable_kinematics()->add_deformation_gradient(c == 0 ? 1 + 0.1 * f : (c % 4 == 0 ? 1.0 : 0.0));
    }
    // A network of 3 points and 2 segments, with per-segment ages.
    for (double x : {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0}) g.mutable_network()->add_points(x);
    for (unsigned s : {0u, 1u, 1u, 2u}) g.mutable_network()->add_segments(s);
    g.mutable_network()->add_age(f);
    g.mutable_network()->add_age(f + 0.5);
    frames.write(f * 0.75, g, m);
  }
  int status = 0;
  const std::string out = run_checker(dir.string(), "--frames 2 --require-mesh-arrays displacement,J,phi,rho", status);
  ASSERT_EQ(status, 0) << out;
  const auto r = nlohmann::json::parse(out);
  EXPECT_EQ(r["mesh"]["times"], nlohmann::json::array({0.0, 0.75}));
  EXPECT_EQ(r["vessels"]["times"], nlohmann::json::array({0.0, 0.75}));
  const auto& last = r["mesh"]["last"];
  EXPECT_EQ(last["points"], 12);
  EXPECT_EQ(last["cells"], 2);
  EXPECT_DOUBLE_EQ(last["point_data"]["displacement"]["sum"].get<double>(), 0.5 * 36);
  EXPECT_EQ(last["point_data"]["displacement"]["components"], 3);
  EXPECT_DOUBLE_EQ(last["cell_data"]["phi"]["sum"].get<double>(), 0.04);
  EXPECT_DOUBLE_EQ(last["point_data"]["rho"]["sum"].get<double>(), 36.0);
  EXPECT_EQ(last["point_data"]["green_lagrange_strain"]["components"], 9);
  EXPECT_NEAR(last["point_data"]["green_lagrange_strain"]["sum"].get<double>(), 12 * 0.5 * (1.21 - 1), 1e-12);
  EXPECT_NEAR(last["point_data"]["deformation_gradient"]["sum"].get<double>(), 12 * 3.1, 1e-12);
  const auto& vessels = r["vessels"]["last"];
  EXPECT_EQ(vessels["points"], 3);
  EXPECT_EQ(vessels["cells"], 2);
  EXPECT_DOUBLE_EQ(vessels["cell_data"]["age"]["sum"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(vessels["cell_data"]["radius"]["sum"].get<double>(), 2 * 3.5);  // for the Tube filter
  // Not sent: not written (no guessed fibril field).
  EXPECT_FALSE(last["point_data"].contains("fibril_direction"));
  fs::remove_all(dir);
}

// The run's FrameObserver writes in the background: the files must be the same bytes as when
// written in line, and a frame that could not be written must surface at the next call (the run
// then fails) without the series listing it.
namespace {
std::pair<v1::GrowthReply, v1::MechanicsReply> small_frame(const angio::geometry::HexMesh& mesh, int f) {
  v1::GrowthReply g;
  v1::MechanicsReply m;
  for (std::size_t e = 0; e < mesh.element_count(); ++e) g.add_phi(0.01 * (f + 1));
  for (std::size_t n = 0; n < mesh.node_count(); ++n)
    for (int c = 0; c < 3; ++c) m.mutable_kinematics()->add_displacement(0.1 * f * (c + 1));
  for (double x : {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0}) g.mutable_network()->add_points(x + f);
  for (unsigned s : {0u, 1u, 1u, 2u}) g.mutable_network()->add_segments(s);
  return {g, m};
}
std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST(VtkWriter, BackgroundFramesAreTheSameBytesAndAFailedOneSurfacesAtTheNextCall) {
  const fs::path root = fs::temp_directory_path() / ("angio-vtk-async-" + std::to_string(::getpid()));
  fs::remove_all(root);
  const auto mesh = angio::geometry::make_box_mesh({0, 0, 0}, {2, 1, 1}, {2, 1, 1});
  for (const bool background : {false, true}) {
    FrameWriter frames((root / (background ? "async" : "sync")).string(), mesh, 3.5, background);
    for (int f = 0; f < 3; ++f) {
      const auto [g, m] = small_frame(mesh, f);
      frames.write(0.5 * f, g, m);
      EXPECT_EQ(frames.frames(), std::size_t(f + 1));
    }
    frames.finish();
  }
  for (const char* file : {"mesh.pvd", "vessels.pvd", "frames/mesh_0002.vtu", "frames/vessels_0000.vtp",
                           "frames/vessels_0002.vtp"}) {
    ASSERT_TRUE(fs::exists(root / "async" / file)) << file;
    EXPECT_EQ(bytes_of(root / "async" / file), bytes_of(root / "sync" / file)) << file;
  }

  const fs::path dir = root / "failing";
  FrameWriter frames(dir.string(), mesh, 3.5, true);
  const auto [g, m] = small_frame(mesh, 0);
  frames.write(0, g, m);
  frames.finish();
  fs::create_directories(dir / "frames" / "vessels_0001.vtp");  // frame 1's file cannot be written
  frames.write(1, g, m);  // returns: the write runs in the background
  EXPECT_THROW(frames.finish(), std::exception);
  EXPECT_EQ(bytes_of(dir / "vessels.pvd").find("vessels_0001"), std::string::npos);  // not listed
  frames.finish();  // reported once; the writer is usable again
  fs::remove_all(root);
}

// A checkpoint says "the run up to step k is on disk": the frames written in the background must
// be flushed before the services are asked for their states, for an interval and a signal one.
TEST(CheckpointObserver, FlushesTheBackgroundOutputsBeforeItAsksForTheStates) {
  const fs::path dir = fs::temp_directory_path() / ("angio-ckpt-flush-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<std::string> calls;
  CheckpointObserver checkpoints(
      dir.string(), 2,
      [&](Origin service, std::uint32_t step) {
        calls.push_back(std::string(service == Origin::kGrowth ? "growth " : "mechanics ") + std::to_string(step));
        v1::CheckpointReply r;
        r.set_state("state");
        r.set_format("fake/1");
        return r;
      },
      [] { return std::uint64_t{0}; }, [&] { calls.push_back("flush"); });
  const v1::GrowthReply growth;
  const std::vector<v1::MechanicsReply> solves;
  const Step interval{StepKind::kCoupled, 2, 0.0, 1.0}, other{StepKind::kCoupled, 3, 1.0, 2.0};
  checkpoints.step_completed({interval, growth, solves}, {});
  checkpoints.step_completed({other, growth, solves}, {});  // not an interval step: nothing
  checkpoints.write_on_signal(other);
  EXPECT_EQ(calls, (std::vector<std::string>{"flush", "growth 2", "mechanics 2", "flush", "growth 3", "mechanics 3"}));
  EXPECT_TRUE(fs::exists(dir / "checkpoints" / "step_0002" / "checkpoint.json"));
  fs::remove_all(dir);
}

TEST(VtkWriter, CheckerRejectsACorruptFile) {
  const fs::path dir = fs::temp_directory_path() / ("angio-vtk-bad-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "frames");
  const auto mesh = angio::geometry::make_box_mesh({0, 0, 0}, {1, 1, 1}, {1, 1, 1});
  FrameWriter frames(dir.string(), mesh, 3.5);
  frames.write(0, v1::GrowthReply(), v1::MechanicsReply());
  // Cut the mesh file short: the independent reader must notice.
  const auto vtu = dir / "frames" / "mesh_0000.vtu";
  fs::resize_file(vtu, fs::file_size(vtu) / 2);
  int status = 0;
  run_checker(dir.string(), "", status);
  EXPECT_NE(status, 0);
  fs::remove_all(dir);
}

}  // namespace
