// angio-trace replay --remesh: the fields carried over to another mesh of the same box. A nested
// refinement takes φ element by element and ρ exactly (trilinear on the recorded elements); a
// field linear in x is reproduced exactly on any mesh; the Init's mesh becomes the new box.
#include <gtest/gtest.h>

#include <cmath>

#include "orchestrator/trace_tool/mesh_transfer.hpp"
#include "protocol/mesh_codec.hpp"

using namespace angio;
using angio::geometry::Vec3;

namespace {

const Vec3 kLo(0, 0, 0), kHi(4000, 2000, 1000);

double linear(const Vec3& x) { return 3.0 + 1e-3 * x.x() - 2e-3 * x.y() + 4e-4 * x.z(); }

// A trilinear (not linear) nodal field: reproduced exactly only where the new nodes lie in the
// recorded elements' own trilinear space, i.e. by nested refinement.
double bilinear(const Vec3& x) { return 1.0 + 1e-7 * x.x() * x.y() - 3e-7 * x.y() * x.z(); }

}  // namespace

TEST(MeshTransfer, ANestedRefinementCarriesPhiPerElementAndRhoExactly) {
  const auto from = geometry::make_box_mesh(kLo, kHi, {2, 2, 1});
  const auto to = geometry::make_box_mesh(kLo, kHi, {4, 6, 3});
  const trace_tool::MeshTransfer t(from, to);
  std::vector<double> phi(from.element_count());
  for (std::size_t e = 0; e < phi.size(); ++e) phi[e] = 0.01 * double(e + 1);
  const auto phi_to = t.per_element(phi);
  ASSERT_EQ(phi_to.size(), to.element_count());
  for (std::size_t e = 0; e < to.element_count(); ++e) {
    Vec3 c = Vec3::Zero();
    for (auto n : to.elements[e]) c += to.nodes[n] / 8.0;
    const int ix = int(c.x() / 2000), iy = int(c.y() / 1000);  // the recorded element holding c
    EXPECT_DOUBLE_EQ(phi_to[e], 0.01 * double(ix + 2 * iy + 1)) << "element " << e;
  }
  std::vector<double> rho;
  for (const auto& x : from.nodes) rho.push_back(bilinear(x));
  const auto rho_to = t.per_node(rho);
  for (std::size_t n = 0; n < to.node_count(); ++n) EXPECT_NEAR(rho_to[n], bilinear(to.nodes[n]), 1e-12) << "node " << n;
}

TEST(MeshTransfer, ALinearFieldIsReproducedOnAnyMeshAndWrongSizesAreRefused) {
  const auto from = geometry::make_box_mesh(kLo, kHi, {3, 2, 2});
  const auto to = geometry::make_box_mesh(kLo, kHi, {5, 3, 2});  // not nested
  const trace_tool::MeshTransfer t(from, to);
  std::vector<double> rho;
  for (const auto& x : from.nodes) rho.push_back(linear(x));
  const auto rho_to = t.per_node(rho);
  for (std::size_t n = 0; n < to.node_count(); ++n) EXPECT_NEAR(rho_to[n], linear(to.nodes[n]), 1e-12);
  EXPECT_THROW(t.per_node({1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(t.per_element(std::vector<double>(from.element_count() + 1, 0.0)), std::invalid_argument);
  const auto bigger = geometry::make_box_mesh(kLo, kHi * 1.5, {2, 2, 2});
  EXPECT_THROW(trace_tool::MeshTransfer(from, bigger), std::invalid_argument);
}

TEST(Remesher, TheInitGetsTheNewBoxAndEachSolveItsFields) {
  const auto from = geometry::make_box_mesh(kLo, kHi, {2, 1, 1});
  trace_tool::Remesher r({4, 2, 2});
  trace_tool::v1::Envelope solve;
  solve.mutable_mechanics_solve()->add_phi(0.1);
  EXPECT_THROW(r.rewrite(solve), std::invalid_argument);  // before the Init
  trace_tool::v1::Envelope init;
  *init.mutable_init()->mutable_mesh() = protocol::to_proto(from);
  r.rewrite(init);
  const auto box = protocol::from_proto(init.init().mesh());
  EXPECT_EQ(box.element_count(), 16u);
  EXPECT_EQ(geometry::box_divisions(box), (std::array<int, 3>{4, 2, 2}));
  ASSERT_NE(box.find_face_set("x_min"), nullptr);  // the boundary conditions name the same sets
  solve.mutable_mechanics_solve()->add_phi(0.2);
  for (std::size_t n = 0; n < from.node_count(); ++n) solve.mutable_mechanics_solve()->add_density(3.0);
  r.rewrite(solve);
  ASSERT_EQ(solve.mechanics_solve().phi_size(), 16);
  EXPECT_DOUBLE_EQ(solve.mechanics_solve().phi(0), 0.1);   // x < 2000: the first recorded element
  EXPECT_DOUBLE_EQ(solve.mechanics_solve().phi(3), 0.2);   // x > 2000: the second
  ASSERT_EQ(solve.mechanics_solve().density_size(), int(box.node_count()));
  for (double v : solve.mechanics_solve().density()) EXPECT_NEAR(v, 3.0, 1e-12);
  EXPECT_THROW(trace_tool::Remesher({0, 1, 1}), std::invalid_argument);
}
