// The finite-strain FE backend against closed forms, patch tests, finite differences, symmetry and
// convergence rates. Active stress comes from the independent direct sum (direct_sum_source.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "fe_helpers.hpp"
#include "mechanics_service/fe/finite_strain_assembly.hpp"
#include "mechanics_service/materials/neo_hookean.hpp"
#include "protocol/checkpoint_blob.hpp"

using namespace angio::mechanics;
using namespace angio::mechanics::testing;
using angio::geometry::make_box_mesh;

namespace {

// Uniaxial stress in x on the unit cube: symmetry at the min faces, x_max moved to λ.
MechanicsSetup uniaxial_setup(double lambda, int n) {
  MechanicsSetup s;
  s.mesh = make_box_mesh({0, 0, 0}, {1, 1, 1}, {n, n, n});
  s.faces = faces({{"x_min", FaceConstraint::symmetry},
                   {"y_min", FaceConstraint::symmetry},
                   {"z_min", FaceConstraint::symmetry}});
  for (auto node : s.mesh.find_face_set("x_max")->nodes) s.prescribed.push_back({node, 0, lambda - 1});
  return s;
}

// Closed-form uniaxial Cauchy stress of the compressible neo-Hookean: find the lateral stretch
// with σ_yy = 0, i.e. μ(λt² − 1) + Λ ln(λ λt²) = 0 (bisection: independent of the FE Newton).
struct Uniaxial {
  double lateral, sxx;
};
Uniaxial uniaxial_closed_form(double e, double nu, double l) {
  const double mu = e / (2 * (1 + nu)), lam = e * nu / ((1 + nu) * (1 - 2 * nu));
  double lo = 0.2, hi = 3.0;
  auto g = [&](double t) { return mu * (t * t - 1) + lam * std::log(l * t * t); };
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0 ? hi : lo) = mid;
  }
  const double t = 0.5 * (lo + hi), j = l * t * t;
  return {t, (mu * (l * l - 1) + lam * std::log(j)) / j};
}

std::unique_ptr<FiniteStrainBackend> make(const MechanicsSetup& s, const MechanicsParameters& p) {
  auto b = std::make_unique<FiniteStrainBackend>(direct_sum_factory());
  b->initialise(s, p);
  return b;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

TEST(FiniteStrainBlock, UniaxialStretchAndCompressionMatchClosedForm) {
  const double e = 3.452e-5;
  for (double nu : {0.0, 0.3})
    for (double lambda : {1.5, 0.7}) {
      auto b = make(uniaxial_setup(lambda, 2), elastic_parameters(e, nu));
      const MechanicsResult r = b->solve({}, 1.0);
      ASSERT_TRUE(r.report.converged) << r.report.message;
      const Uniaxial cf = uniaxial_closed_form(e, nu, lambda);
      for (std::size_t el = 0; el < 8; ++el)
        for (int q = 0; q < 8; ++q) {
          const auto sigma = b->passive_cauchy_stress(el, q);
          EXPECT_NEAR(sigma(0, 0) / cf.sxx, 1.0, 1e-8) << "nu " << nu << " lambda " << lambda;
          EXPECT_LT(std::abs(sigma(1, 1)), 1e-8 * std::abs(cf.sxx));
          EXPECT_LT(std::abs(sigma(0, 1)), 1e-8 * std::abs(cf.sxx));
        }
      const auto& u = b->displacement();
      const auto& mesh = make_box_mesh({0, 0, 0}, {1, 1, 1}, {2, 2, 2});
      for (std::size_t n = 0; n < mesh.node_count(); ++n)
        EXPECT_NEAR(u[3 * n + 1], (cf.lateral - 1) * mesh.nodes[n].y(), 1e-10);
      // Nodal F and J (corner averages) are exact for the homogeneous state.
      for (std::size_t n = 0; n < mesh.node_count(); ++n) {
        EXPECT_NEAR(r.deformation_gradient[9 * n], lambda, 1e-10);
        EXPECT_NEAR(r.deformation_gradient[9 * n + 4], cf.lateral, 1e-10);
        EXPECT_NEAR(r.deformation_gradient[9 * n + 1], 0.0, 1e-10);
        EXPECT_NEAR(r.jacobian[n], lambda * cf.lateral * cf.lateral, 1e-10);
      }
    }
}

TEST(FiniteStrainBlock, PatchTestOnDistortedMesh) {
  MechanicsSetup s;
  s.mesh = make_box_mesh({0, 0, 0}, {1, 1, 1}, {3, 3, 3});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-0.08, 0.08);
  std::vector<bool> boundary(s.mesh.node_count(), false);
  for (const auto& f : s.mesh.face_sets)
    for (auto n : f.nodes) boundary[n] = true;
  for (std::size_t n = 0; n < s.mesh.node_count(); ++n)
    if (!boundary[n]) s.mesh.nodes[n] += Vec3(d(rng), d(rng), d(rng));
  Mat3 a;
  a << 0.10, 0.05, 0.0, 0.02, -0.05, 0.03, 0.0, 0.04, 0.08;
  for (std::size_t n = 0; n < s.mesh.node_count(); ++n)
    if (boundary[n]) {
      const Vec3 u = a * s.mesh.nodes[n];
      for (int c = 0; c < 3; ++c) s.prescribed.push_back({std::uint32_t(n), c, u(c)});
    }
  const auto p = elastic_parameters(1.0, 0.3);
  auto b = make(s, p);
  const MechanicsResult r = b->solve({}, 1.0);
  ASSERT_TRUE(r.report.converged) << r.report.message;
  for (std::size_t n = 0; n < s.mesh.node_count(); ++n) {
    const Vec3 exact = a * s.mesh.nodes[n];
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(b->displacement()[3 * n + c], exact(c), 1e-11);
  }
  const Mat3 f = Mat3::Identity() + a;
  const Mat3 sm = from_voigt(NeoHookean(p.passive.matrix).response(f.transpose() * f, false).stress);
  const Mat3 sigma = f * sm * f.transpose() / f.determinant();
  for (std::size_t e = 0; e < s.mesh.element_count(); ++e)
    for (int q = 0; q < 8; ++q) EXPECT_LT((b->passive_cauchy_stress(e, q) - sigma).norm(), 1e-9 * sigma.norm());
}

TEST(FiniteStrainAssembly, TangentMatchesFiniteDifferencesOfResidual) {
  // Every ingredient at once: mixture (φ), fibres, viscoelastic wrapper with history, and the
  // position-dependent active stress with images.
  const auto mesh = make_box_mesh({0, 0, 0}, {200, 150, 100}, {2, 2, 1});
  PassiveMixtureParameters pm;
  pm.matrix = {1e-5, 0.2};
  pm.vessel = {1e-3, 0.0};
  pm.fibres = {1e-4, 2.5, 80};
  FiniteStrainAssembly a(mesh, pm, {true, 1.0, 0.3, 0.7}, 2);
  SproutStressParameters sp{2e-4, 0.004, 2.0, 0.0, {{0, 200}, {1, 150}}};
  const std::vector<Sprout> sprouts{{Vec3(120, 60, 40), Vec3(1, 0.3, 0).normalized()},
                                    {Vec3(30, 140, 70), Vec3(0, -1, 0.2).normalized()}};
  DirectSumSource src(sprouts, sp);
  std::vector<double> scale(8 * mesh.element_count(), 0.8), phi{0.0, 0.1, 0.3, 0.05};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-4, 4);
  std::vector<double> u_prev(3 * mesh.node_count()), u(3 * mesh.node_count());
  for (auto& v : u_prev) v = d(rng);
  for (auto& v : u) v = d(rng) * 2;
  a.set_solve(phi, scale, &src, 0.5);
  a.begin_solve(u_prev);
  a.commit(u_prev);  // some history
  a.begin_solve(u_prev);
  const double load = 0.9;
  a.evaluate(u, load, true);
  const std::size_t n = u.size();
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n), ka = k;
  for (std::size_t e = 0; e < mesh.element_count(); ++e)
    for (int p = 0; p < 24; ++p)
      for (int q = 0; q < 24; ++q)
        k(3 * mesh.elements[e][p / 3] + p % 3, 3 * mesh.elements[e][q / 3] + q % 3) += a.element_matrices()[e](p, q);
  Eigen::MatrixXd fd(n, n);
  const double h = 1e-3;
  for (std::size_t j = 0; j < n; ++j) {
    auto up = u, um = u;
    up[j] += h;
    um[j] -= h;
    fd.col(j) = (a.evaluate(up, load, false).residual - a.evaluate(um, load, false).residual) / (2 * h);
  }
  // The active part alone must be a sizeable share, or the check would not see it.
  a.set_solve(phi, scale, nullptr, 0.5);
  a.begin_solve(u_prev);
  a.evaluate(u, load, true);
  for (std::size_t e = 0; e < mesh.element_count(); ++e)
    for (int p = 0; p < 24; ++p)
      for (int q = 0; q < 24; ++q)
        ka(3 * mesh.elements[e][p / 3] + p % 3, 3 * mesh.elements[e][q / 3] + q % 3) += a.element_matrices()[e](p, q);
  const double active_share = (k - ka).norm() / k.norm();
  std::printf("active share of the tangent %.3f, tangent vs FD relative error %.3e\n", active_share,
              (k - fd).norm() / fd.norm());
  EXPECT_GT(active_share, 0.05);
  EXPECT_GT((k - k.transpose()).norm(), 1e-3 * k.norm());  // the active tangent is non-symmetric
  EXPECT_LT((k - fd).norm() / fd.norm(), 1e-6);
}

TEST(NewtonSolver, ConvergesQuadraticallyOnHyperelasticProblem) {
  auto p = elastic_parameters(1.0, 0.3);
  p.solver.newton.residual_tolerance = 1e-13;  // finite strain: no small-strain roundoff floor here
  p.solver.newton.displacement_tolerance = 1e-12;
  auto b = make(uniaxial_setup(1.6, 3), p);
  const MechanicsResult r = b->solve({}, 1.0);
  ASSERT_TRUE(r.report.converged) << r.report.message;
  EXPECT_EQ(r.report.cutbacks, 0);
  const auto& res = r.report.residual_norms;
  std::printf("Newton relative residuals:");
  for (double v : res) std::printf(" %.3e", v);
  std::printf("\n");
  ASSERT_GE(res.size(), 3u);
  // Quadratic: in the asymptotic range log r_{k+1} / log r_k ≈ 2 (asserted ≥ 1.8).
  int checked = 0;
  for (std::size_t k = 0; k + 1 < res.size(); ++k)
    if (res[k] < 1e-2 && res[k + 1] > 1e-15) {
      EXPECT_GT(std::log(res[k + 1]) / std::log(res[k]), 1.8) << "iteration " << k + 1;
      ++checked;
    }
  EXPECT_GE(checked, 1);
}

TEST(NewtonSolver, TooLargeStepCutsBackAndSucceeds) {
  auto p = elastic_parameters(1.0, 0.3);
  p.solver.newton.max_iterations = 8;
  // Moving the x_max face to 4× the length in one step stretches the last element layer 13-fold
  // on the first trial state: Newton cannot get back from there in 8 iterations.
  const double lambda = 4.0;
  auto b = make(uniaxial_setup(lambda, 4), p);
  const MechanicsResult r = b->solve({}, 1.0);
  ASSERT_TRUE(r.report.converged) << r.report.message;
  EXPECT_GE(r.report.cutbacks, 1);
  std::printf("cut-backs %d: %s\n", r.report.cutbacks, r.report.message.c_str());
  const Uniaxial cf = uniaxial_closed_form(1.0, 0.3, lambda);
  EXPECT_NEAR(b->passive_cauchy_stress(0, 0)(0, 0) / cf.sxx, 1.0, 1e-8);

  p.solver.newton.max_cutbacks = 0;
  auto c = make(uniaxial_setup(0.2, 4), p);  // compression past the first node layer: inverted
  const MechanicsResult f = c->solve({}, 1.0);
  EXPECT_FALSE(f.report.converged);
  EXPECT_TRUE(f.report.inverted);
  EXPECT_LT(f.report.min_jacobian_element, 64u);
  EXPECT_LE(f.report.min_jacobian, 0.0);
  EXPECT_EQ(max_abs(c->displacement()), 0.0);  // a failed solve leaves the state untouched
}

TEST(ActiveStress, OneSproutGivesTheSymmetricFan) {
  // A sprout at the centre of a block clamped far away, pointing +x: the deformation is
  // mirror-symmetric in y and z, pulls matrix towards the tip, and is stronger behind the tip
  // (r = x_s − x along v̂, where cos(ψ/2) = 1) than ahead of it.
  MechanicsSetup s;
  const int n = 8;
  s.mesh = make_box_mesh({-1200, -1200, -1200}, {1200, 1200, 1200}, {n, n, n});
  s.faces = faces({{"x_min", FaceConstraint::fixed}, {"x_max", FaceConstraint::fixed},
                   {"y_min", FaceConstraint::fixed}, {"y_max", FaceConstraint::fixed},
                   {"z_min", FaceConstraint::fixed}, {"z_max", FaceConstraint::fixed}});
  auto p = elastic_parameters(1e-5, 0.2);
  p.active.field.magnitude = 2e-7;
  p.active.symmetry_images = false;
  auto b = make(s, p);
  MechanicsLoads l;
  l.sprouts = {{Vec3(50, 0, 0), Vec3(1, 0, 0)}};  // off the nodes, on the axis
  const MechanicsResult r = b->solve(l, 1.0);
  ASSERT_TRUE(r.report.converged) << r.report.message;
  const auto& u = r.displacement;
  auto id = [&](int i, int j, int k) { return std::size_t(i + (n + 1) * (j + (n + 1) * k)); };
  const double scale = max_abs(u);
  ASSERT_GT(scale, 1e-3);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k) {
        const auto a = id(i, j, k), my = id(i, n - j, k), mz = id(i, j, n - k), sw = id(i, k, j);
        EXPECT_NEAR(u[3 * a], u[3 * my], 1e-8 * scale);
        EXPECT_NEAR(u[3 * a + 1], -u[3 * my + 1], 1e-8 * scale);
        EXPECT_NEAR(u[3 * a + 2], -u[3 * mz + 2], 1e-8 * scale);
        EXPECT_NEAR(u[3 * a + 1], u[3 * sw + 2], 1e-8 * scale);  // axisymmetric: y ↔ z
      }
  // Node (n/2 ± 1, n/2, n/2): 300 µm behind / 300 µm ahead of the origin on the axis. The fan
  // (cos^N(ψ/2) = 1 for r̂ = v̂) lies behind the tip, so the matrix there moves more.
  const double behind = u[3 * id(n / 2 - 1, n / 2, n / 2)], ahead = u[3 * id(n / 2 + 1, n / 2, n / 2)];
  std::printf("u_x behind the tip %.4e, ahead %.4e\n", behind, ahead);
  EXPECT_GT(std::abs(behind), 1.5 * std::abs(ahead));
  // Eq. (8) is a radial tension f(r) r̂⊗r̂: its divergence (f' + 2f/r) points away from the tip for
  // r < 2/b = 500 µm, so the near field is pushed outwards; a lateral node 300 µm off the axis
  // moves away from it.
  EXPECT_GT(u[3 * id(n / 2, n / 2 + 1, n / 2) + 1], 0);
  // The clamped far boundary keeps the block in place: the displacement decays away from the tip.
  EXPECT_LT(std::abs(u[3 * id(1, n / 2, n / 2)]), 0.5 * std::abs(behind));
}

TEST(ActiveStress, ImagesMakeTheEighthModelMatchTheFullGel) {
  const Vec3 half(400, 300, 200);
  const std::vector<Sprout> sprouts{{Vec3(150, 290, 60), Vec3(0.2, 1, 0).normalized()},   // 10 µm from y = 300
                                    {Vec3(330, 120, 185), Vec3(1, 0, 0.5).normalized()},  // near x, z planes
                                    {Vec3(60, 80, 110), Vec3(-1, 1, 1).normalized()}};
  auto p = elastic_parameters(1e-5, 0.25);
  p.passive.fibres = {1e-4, 2.5, 80};
  p.active.field.magnitude = 5e-8;
  MechanicsSetup eighth;
  eighth.mesh = make_box_mesh({0, 0, 0}, half, {4, 3, 2});
  eighth.faces = faces({{"x_min", FaceConstraint::fixed}, {"x_max", FaceConstraint::symmetry},
                        {"y_max", FaceConstraint::symmetry}, {"z_max", FaceConstraint::symmetry}});
  eighth.mirror_planes = {{0, half.x()}, {1, half.y()}, {2, half.z()}};
  MechanicsSetup full;
  full.mesh = make_box_mesh({0, 0, 0}, 2 * half, {8, 6, 4});
  full.faces = faces({{"x_min", FaceConstraint::fixed}, {"x_max", FaceConstraint::fixed}});
  auto be = make(eighth, p), bf = make(full, p);
  MechanicsLoads le, lf;
  le.sprouts = sprouts;
  lf.sprouts = with_images(sprouts, eighth.mirror_planes);  // the mirror sprouts, explicitly
  const MechanicsResult re = be->solve(le, 1.0), rf = bf->solve(lf, 1.0);
  ASSERT_TRUE(re.report.converged && rf.report.converged);
  const double scale = max_abs(re.displacement);
  ASSERT_GT(scale, 1e-2);
  double worst = 0;
  for (int k = 0; k <= 2; ++k)
    for (int j = 0; j <= 3; ++j)
      for (int i = 0; i <= 4; ++i) {
        const std::size_t a = i + 5 * (j + 4 * k), b = i + 9 * (j + 7 * k);
        for (int c = 0; c < 3; ++c)
          worst = std::max(worst, std::abs(re.displacement[3 * a + c] - rf.displacement[3 * b + c]));
      }
  std::printf("1/8 model vs full gel: max |Δu| / max |u| = %.3e\n", worst / scale);
  EXPECT_LT(worst / scale, 1e-6);
}

TEST(FiniteStrainBlock, MeshRefinementIsSecondOrder) {
  // Smooth problem: rollers on the three min faces (no clamped-edge singularities), the sprout
  // outside the block with its images in those planes (so the mirrored problem is smooth too).
  // Errors estimated from three nested meshes at the coarse nodes: ‖u_h − u_{h/2}‖ ∝ h² ⇒ ratio 4.
  auto run = [](int n) {
    MechanicsSetup s;
    s.mesh = make_box_mesh({0, 0, 0}, {200, 200, 200}, {n, n, n});
    s.faces = faces({{"x_min", FaceConstraint::symmetry}, {"y_min", FaceConstraint::symmetry},
                     {"z_min", FaceConstraint::symmetry}});
    s.mirror_planes = {{0, 0.0}, {1, 0.0}, {2, 0.0}};
    auto p = elastic_parameters(1e-5, 0.3);
    p.active.field.magnitude = 3e-8;
    auto b = make(s, p);
    MechanicsLoads l;
    l.sprouts = {{Vec3(480, 130, 85), Vec3(-1, 0.2, 0.1).normalized()}};
    const auto r = b->solve(l, 1.0);
    EXPECT_TRUE(r.report.converged);
    return r.displacement;
  };
  const int n0 = 2;
  const auto u1 = run(n0), u2 = run(2 * n0), u4 = run(4 * n0);
  double e12 = 0, e24 = 0;
  for (int k = 0; k <= n0; ++k)
    for (int j = 0; j <= n0; ++j)
      for (int i = 0; i <= n0; ++i) {
        const std::size_t a = i + (n0 + 1) * (j + (n0 + 1) * k);
        const std::size_t b = 2 * i + (2 * n0 + 1) * (2 * j + (2 * n0 + 1) * 2 * k);
        const std::size_t c = 4 * i + (4 * n0 + 1) * (4 * j + (4 * n0 + 1) * 4 * k);
        for (int d = 0; d < 3; ++d) {
          e12 += std::pow(u1[3 * a + d] - u2[3 * b + d], 2);
          e24 += std::pow(u2[3 * b + d] - u4[3 * c + d], 2);
        }
      }
  const double ratio = std::sqrt(e12 / e24);
  std::printf("refinement: ‖u_h − u_h/2‖ / ‖u_h/2 − u_h/4‖ = %.3f (O(h²) → 4)\n", ratio);
  EXPECT_GT(ratio, 3.3);
  EXPECT_LT(ratio, 4.8);
}

TEST(Contraction, UncIsSymmetricUnderTheXYSwap) {
  // A square-in-xy UNC gel loaded by sprouts that are symmetric under x ↔ y: ε_xx = ε_yy and
  // u_x(x, y, z) = u_y(y, x, z).
  MechanicsSetup s;
  const int n = 5;
  s.mesh = make_box_mesh({0, 0, 0}, {1000, 1000, 400}, {n, n, 2});
  s.faces = faces({{"x_max", FaceConstraint::symmetry}, {"y_max", FaceConstraint::symmetry},
                   {"z_max", FaceConstraint::symmetry}});
  s.mirror_planes = {{0, 1000}, {1, 1000}, {2, 400}};
  auto p = gel_parameters();
  p.passive.fibres.quadrature_points = 80;
  p.active.time_ramp = false;
  p.active.field.magnitude = 3.72e-12;
  auto b = std::make_unique<FiniteStrainBackend>(direct_sum_factory());
  b->initialise(s, p);
  auto sp = random_sprouts(15, {0, 0, 0}, {1000, 1000, 400}, 11);
  const std::size_t m = sp.size();
  for (std::size_t i = 0; i < m; ++i) {
    Sprout t = sp[i];
    std::swap(t.position(0), t.position(1));
    std::swap(t.direction(0), t.direction(1));
    sp.push_back(t);
  }
  MechanicsLoads l;
  l.sprouts = sp;
  const auto r = b->solve(l, kPublishedDt);
  ASSERT_TRUE(r.report.converged) << r.report.message;
  const auto c = contraction(s, r);
  std::printf("UNC: exx %.6e eyy %.6e ezz %.6e\n", c.exx, c.eyy, c.ezz);
  EXPECT_GT(c.exx, 0);
  EXPECT_GT(c.ezz, 0);
  EXPECT_NEAR(c.exx, c.eyy, 1e-9 * c.exx);
  const double scale = max_abs(r.displacement);
  for (int k = 0; k <= 2; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const std::size_t a = i + (n + 1) * (j + (n + 1) * k), t = j + (n + 1) * (i + (n + 1) * k);
        EXPECT_NEAR(r.displacement[3 * a], r.displacement[3 * t + 1], 1e-9 * scale);
        EXPECT_NEAR(r.displacement[3 * a + 2], r.displacement[3 * t + 2], 1e-9 * scale);
      }
}

TEST(Viscoelastic, PublishedRatioAccumulatesContractionLikeADashpot) {
  // τ/Δt = 1e-4: each solve under the same sprouts adds about the same displacement increment
  // (the gel flows), unlike an elastic gel, which would stay put after the first solve.
  auto s = lac_setup({7, 2, 1});
  auto p = gel_parameters();
  p.passive.fibres.quadrature_points = 80;
  p.active.time_ramp = false;
  auto b = std::make_unique<FiniteStrainBackend>(direct_sum_factory());
  b->initialise(s, p);
  MechanicsLoads l;
  l.sprouts = random_sprouts(40, {0, 0, 0}, {10250, 2750, 1500}, 5);
  std::vector<double> eyy;
  for (int i = 0; i < 3; ++i) {
    const auto r = b->solve(l, kPublishedDt);
    ASSERT_TRUE(r.report.converged) << r.report.message;
    eyy.push_back(contraction(s, r).eyy);
  }
  std::printf("dashpot: eyy after solves 1-3: %.4e %.4e %.4e\n", eyy[0], eyy[1], eyy[2]);
  EXPECT_GT(eyy[0], 0);
  EXPECT_NEAR((eyy[1] - eyy[0]) / eyy[0], 1.0, 0.2);
  EXPECT_NEAR((eyy[2] - eyy[1]) / eyy[0], 1.0, 0.2);
  EXPECT_EQ(s.mesh.node_count() * 3, b->displacement().size());
}

TEST(Backend, WarmStartReachesTheColdAnswerWithFewerIterations) {
  // Dashpot regime, S(t) ramping: solves 2 and 3 start from the scaled previous increment. The
  // answer must be the cold start's to the solver tolerances, with fewer Newton iterations.
  auto s = lac_setup({7, 2, 1});
  auto p = gel_parameters();
  p.passive.fibres.quadrature_points = 80;
  MechanicsLoads l;
  l.time_days = 3.0;
  l.sprouts = random_sprouts(40, {0, 0, 0}, {10250, 2750, 1500}, 5);
  auto warm = std::make_unique<FiniteStrainBackend>(direct_sum_factory());
  warm->initialise(s, p);
  p.solver.warm_start = false;
  auto cold = std::make_unique<FiniteStrainBackend>(direct_sum_factory());
  cold->initialise(s, p);
  int warm_its = 0, cold_its = 0;
  for (int i = 0; i < 3; ++i, l.time_days += 0.125) {
    const auto rw = warm->solve(l, kPublishedDt), rc = cold->solve(l, kPublishedDt);
    ASSERT_TRUE(rw.report.converged && rc.report.converged);
    EXPECT_EQ(rw.report.warm_started, i > 0);
    EXPECT_FALSE(rc.report.warm_started);
    if (i > 0) warm_its += rw.report.newton_iterations, cold_its += rc.report.newton_iterations;
    double du = 0, inc = 0;
    for (std::size_t d = 0; d < rw.displacement.size(); ++d) {
      du = std::max(du, std::abs(rw.displacement[d] - rc.displacement[d]));
      inc = std::max(inc, std::abs(rc.displacement_increment[d]));
    }
    std::printf("warm start: solve %d, its warm %d cold %d, max |u_warm - u_cold| / max |Δu| = %.2e\n", i + 1,
                rw.report.newton_iterations, rc.report.newton_iterations, du / inc);
    EXPECT_LT(du / inc, 1e-5);  // both meet ‖δu‖/‖Δu‖ ≤ 1e-6 (and the 1e-8 residual)
  }
  EXPECT_LT(warm_its, cold_its);
}

namespace {
// A checkpointed backend and a fresh one restored from it solve the next loads bit for bit alike.
void expect_restore_continues_bit_identically(std::array<int, 3> divisions, const char* linear_solver) {
  auto s = lac_setup(divisions);
  auto p = gel_parameters();
  p.passive.fibres.quadrature_points = 80;
  MechanicsLoads l;
  l.time_days = 3.0;
  l.sprouts = random_sprouts(30, {0, 0, 0}, {10250, 2750, 1500}, 9);
  l.phi.assign(s.mesh.element_count(), 0.01);
  l.density.assign(s.mesh.node_count(), 2.8);
  auto a = std::make_unique<FiniteStrainBackend>(direct_sum_factory());
  a->initialise(s, p);
  ASSERT_TRUE(a->solve(l, kPublishedDt).report.converged);
  const std::string state = a->checkpoint(7);
  const auto ra = a->solve(l, kPublishedDt);
  // The continuation is warm-started from the checkpointed increment: restore must carry it.
  EXPECT_TRUE(ra.report.warm_started);
  p.solver.threads = 1;
  auto b = std::make_unique<FiniteStrainBackend>(direct_sum_factory());
  b->initialise(s, p);
  EXPECT_EQ(b->restore(state), 7u);
  const auto rb = b->solve(l, kPublishedDt);
  ASSERT_TRUE(ra.report.converged && rb.report.converged);
  ASSERT_EQ(ra.displacement.size(), rb.displacement.size());
  EXPECT_EQ(0, std::memcmp(ra.displacement.data(), rb.displacement.data(), ra.displacement.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(ra.displacement_increment.data(), rb.displacement_increment.data(),
                           ra.displacement_increment.size() * sizeof(double)));
  EXPECT_TRUE(rb.report.warm_started);
  EXPECT_EQ(ra.report.newton_iterations, rb.report.newton_iterations);
  EXPECT_EQ(a->checkpoint(), b->checkpoint());
  EXPECT_NE(rb.report.linear_solver.find(linear_solver), std::string::npos) << rb.report.linear_solver;
  EXPECT_THROW(b->restore("angio-growth/1\n"), std::invalid_argument);
  EXPECT_THROW(b->restore(state.substr(0, state.size() - 3)), std::invalid_argument);
}
}  // namespace

TEST(Backend, CheckpointRestoreContinuesBitIdenticallyAndThreadsDoNotMatter) {
  expect_restore_continues_bit_identically({7, 2, 1}, "bicgstab, kept cholmod");
}

// The Krylov solver keeps its factorisation within a solve; each solve starts on a fresh one, so
// a restored backend (which has none) solves as the running one did, on a refined mesh too.
TEST(Backend, RestoreOnARefinedMeshContinuesBitIdenticallyDespiteTheKeptFactorisation) {
  expect_restore_continues_bit_identically({24, 10, 9}, "bicgstab, kept cholmod");
}

namespace {
// The reason restore() gave for refusing `bytes` ("" when it accepted them).
std::string refusal(MechanicsBackend& b, const std::string& bytes) {
  try {
    b.restore(bytes);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Backend, CheckpointsRefuseCorruptionOtherVersionsAndNonFiniteValuesWithTheReason) {
  auto s = lac_setup({7, 2, 1});
  auto p = gel_parameters();
  p.passive.fibres.quadrature_points = 80;
  MechanicsLoads l;
  l.time_days = 3.0;
  l.sprouts = random_sprouts(30, {0, 0, 0}, {10250, 2750, 1500}, 9);
  auto a = make(s, p), b = make(s, p);
  ASSERT_TRUE(a->solve(l, kPublishedDt).report.converged);
  const std::string state = a->checkpoint(3), untouched = b->checkpoint();
  // Every single flipped byte is refused (mostly by the checksum; header bytes by kind, version
  // or structure), and the refused restores leave the state as it was.
  int checksum_refusals = 0;
  for (std::size_t i = 0; i < state.size(); ++i) {
    std::string bad = state;
    bad[i] = char(bad[i] ^ 0x10);
    const std::string why = refusal(*b, bad);
    ASSERT_NE(why, "") << "byte " << i << " of " << state.size();
    checksum_refusals += why.find("checksum mismatch") != std::string::npos;
  }
  EXPECT_GT(checksum_refusals, int(state.size()) * 9 / 10);
  EXPECT_EQ(b->checkpoint(), untouched);
  // A well-sealed state with a NaN, another format version, kind or backend: refused by name.
  auto resealed = [&](auto change, angio::checkpoint::Format f = {kCheckpointKind, kCheckpointVersion}) {
    angiocosim::v1::MechanicsState m;
    angio::checkpoint::open(state, {kCheckpointKind, kCheckpointVersion}, m);
    change(m);
    return angio::checkpoint::seal(m, f);
  };
  const auto same = [](angiocosim::v1::MechanicsState&) {};
  EXPECT_EQ(refusal(*b, resealed(same)), "");
  EXPECT_EQ(refusal(*b, resealed([](auto& m) { m.set_displacement(5, std::nan("")); })),
            "checkpoint: displacement[5] is not finite");
  EXPECT_EQ(refusal(*b, resealed([](auto& m) { m.set_viscoelastic_history(0, HUGE_VAL); })),
            "checkpoint: viscoelastic_history[0] is not finite");
  EXPECT_EQ(refusal(*b, resealed([](auto& m) { m.set_last_ramp(std::nan("")); })), "checkpoint: last_ramp is not finite");
  EXPECT_EQ(refusal(*b, resealed(same, {kCheckpointKind, 2})),
            "checkpoint: format version 2, this build reads only angio-mechanics/3");
  EXPECT_EQ(refusal(*b, resealed(same, {"angio-growth", 2})),
            "checkpoint: a 'angio-growth' state, this service reads 'angio-mechanics'");
  EXPECT_NE(refusal(*b, resealed([](auto& m) { m.set_backend("small_strain"); })).find("'small_strain' backend"),
            std::string::npos);
  EXPECT_NE(refusal(*b, resealed([](auto& m) { m.mutable_displacement()->RemoveLast(); })).find("displacement values"),
            std::string::npos);
}

TEST(Backend, BadLoadsAreRejected) {
  auto s = lac_setup({7, 2, 1});
  auto b = std::make_unique<FiniteStrainBackend>(direct_sum_factory());
  b->initialise(s, gel_parameters());
  MechanicsLoads l;
  l.phi.assign(3, 0.0);
  EXPECT_THROW(b->solve(l, kPublishedDt), std::invalid_argument);
  l.phi.assign(s.mesh.element_count(), 2.0);
  EXPECT_THROW(b->solve(l, kPublishedDt), std::invalid_argument);
  l.phi.clear();
  l.sprouts = {{Vec3(1, 1, 1), Vec3::Zero()}};
  EXPECT_THROW(b->solve(l, kPublishedDt), std::invalid_argument);
  EXPECT_THROW(make_backend("spectral", direct_sum_factory()), std::invalid_argument);
}

TEST(Backend, SmallStrainAndNoMechanicsBackends) {
  auto s = lac_setup({7, 2, 1});
  auto p = gel_parameters();
  p.passive.fibres.quadrature_points = 80;
  p.active.time_ramp = false;
  MechanicsLoads l;
  l.sprouts = random_sprouts(40, {0, 0, 0}, {10250, 2750, 1500}, 5);
  auto fs = make_backend("finite_strain", direct_sum_factory());
  auto ss = make_backend("small_strain", direct_sum_factory());
  fs->initialise(s, p);
  ss->initialise(s, p);
  const auto rf = fs->solve(l, kPublishedDt), rs = ss->solve(l, kPublishedDt);
  ASSERT_TRUE(rf.report.converged && rs.report.converged);
  const double es = contraction(s, rs).eyy, ef = contraction(s, rf).eyy, err = std::abs(es - ef) / ef;
  std::printf("small strain vs finite strain: eyy %.5e vs %.5e (relative difference %.2e)\n", es, ef, err);
  EXPECT_LT(err, 0.05);
  auto none = make_backend("none", direct_sum_factory());
  none->initialise(s, p);
  const auto rn = none->solve(l, kPublishedDt);
  EXPECT_TRUE(rn.report.converged);
  EXPECT_EQ(max_abs(rn.displacement), 0.0);
  EXPECT_EQ(rn.jacobian[0], 1.0);
  EXPECT_EQ(rn.deformation_gradient[4], 1.0);
}

// BiCGSTAB preconditioned by CHOLMOD of the symmetric part (AUTO's choice for non-symmetric
// tangents) solves a non-symmetric system as accurately as the direct LU, small or large.
TEST(LinearSolver, BicgstabMatchesLuOnNonSymmetricSystemsAndAutoPicksItAtEverySize) {
  auto system = [](int n) {
    // A 1D Laplacian (SPD) plus a small skew part: the structure of the loaded tangent.
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < n; ++i) {
      t.emplace_back(i, i, 2.5);
      if (i + 1 < n) t.emplace_back(i, i + 1, -1.0 + 0.05), t.emplace_back(i + 1, i, -1.0 - 0.05);
    }
    Eigen::SparseMatrix<double> k(n, n);
    k.setFromTriplets(t.begin(), t.end());
    k.makeCompressed();
    return k;
  };
  for (int n : {200, int(kDirectCholeskyEquations) + 1}) {
    const auto k = system(n);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1, 1).array().sin();
    LinearSolver lu(LinearSolverKind::sparse_lu), krylov(LinearSolverKind::bicgstab), automatic(LinearSolverKind::automatic);
    ASSERT_TRUE(lu.factorize(k, false));
    ASSERT_TRUE(krylov.factorize(k, false));
    ASSERT_TRUE(automatic.factorize(k, false));
    const Eigen::VectorXd x_lu = lu.solve(b), x_krylov = krylov.solve(b);
    EXPECT_EQ(krylov.method(), "bicgstab, kept cholmod of the symmetric part");
    EXPECT_LT((k * x_krylov - b).norm() / b.norm(), 1e-11);
    EXPECT_LT((x_krylov - x_lu).norm() / x_lu.norm(), 1e-10);
    automatic.solve(b);
    EXPECT_EQ(automatic.method(), "bicgstab, kept cholmod of the symmetric part");
  }
}

// The Krylov paths keep their factorisation as the preconditioner of later tangents: a tangent
// that moved a little is solved to the same tolerance on the old factor (no new factorisation),
// one that moved a lot gets a fresh factor, and so does the first after forget_kept_factorisation();
// symmetric systems take conjugate gradients.
TEST(LinearSolver, KeptFactorisationSolvesLaterTangentsAndIsRefreshedWhenItNoLongerServes) {
  const int n = int(kDirectCholeskyEquations) + 100;
  auto system = [n](double diagonal, double skew) {
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < n; ++i) {
      t.emplace_back(i, i, diagonal + 0.3 * std::sin(0.01 * i));
      if (i + 1 < n) t.emplace_back(i, i + 1, -1.0 + skew), t.emplace_back(i + 1, i, -1.0 - skew);
    }
    Eigen::SparseMatrix<double> k(n, n);
    k.setFromTriplets(t.begin(), t.end());
    k.makeCompressed();
    return k;
  };
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1, 1).array().cos();
  for (const bool symmetric : {false, true}) {
    const double skew = symmetric ? 0.0 : 0.05;
    LinearSolver solver(LinearSolverKind::automatic);
    Eigen::SparseMatrix<double> k = system(2.5, skew);
    ASSERT_TRUE(solver.factorize(k, symmetric));
    EXPECT_EQ(solver.method(), symmetric ? "cg, kept cholmod" : "bicgstab, kept cholmod of the symmetric part");
    Eigen::VectorXd x = solver.solve(b);
    EXPECT_LT((k * x - b).norm() / b.norm(), 1e-11);
    EXPECT_EQ(solver.factorisations(), 1);
    // A nearby tangent: solved on the kept factor, to the same tolerance.
    k = system(2.52, skew);
    ASSERT_TRUE(solver.factorize(k, symmetric));
    x = solver.solve(b);
    EXPECT_LT((k * x - b).norm() / b.norm(), 1e-11);
    EXPECT_EQ(solver.factorisations(), 1);
    EXPECT_EQ(solver.kept_factor_solves(), 1);
    // A tangent far from the kept one: the kept factor no longer serves, a fresh one is made.
    k = system(8.0, skew);
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(solver.factorize(k, symmetric));
      x = solver.solve(b);
      EXPECT_LT((k * x - b).norm() / b.norm(), 1e-11) << "solve " << i;
    }
    EXPECT_EQ(solver.factorisations(), 2) << (symmetric ? "cg" : "bicgstab");
    // A new solve of the backend forgets the kept factor: the same K is factorised afresh.
    solver.forget_kept_factorisation();
    ASSERT_TRUE(solver.factorize(k, symmetric));
    x = solver.solve(b);
    EXPECT_LT((k * x - b).norm() / b.norm(), 1e-11);
    EXPECT_EQ(solver.factorisations(), 3);
  }
}

// The inexact-Newton forcing term (NewtonSettings::krylov_forcing): quadratic in ‖R‖ far from
// the solution, never tighter than a hundredth of what the tolerance (or the roundoff floor, when
// larger) needs, within [kKrylovTolerance, c]; off (c = 0) every Krylov solve goes to 1e-12.
TEST(NewtonSolver, ForcingTermFollowsTheResidualAndStopsAtWhatTheToleranceNeeds) {
  NewtonSettings s;
  s.residual_tolerance = 1e-10;
  s.krylov_forcing = 0.1;
  EXPECT_DOUBLE_EQ(krylov_forcing_term(s, 1.0, 1.0, 0), 0.1);         // at the start: c
  EXPECT_DOUBLE_EQ(krylov_forcing_term(s, 1e-3, 1.0, 0), 1e-4);       // c‖R‖/‖R0‖
  EXPECT_DOUBLE_EQ(krylov_forcing_term(s, 1e-8, 1.0, 0), 0.01 * 1e-10 / 1e-8);  // the goal's margin
  EXPECT_DOUBLE_EQ(krylov_forcing_term(s, 1e-8, 1.0, 1e-7), 0.1);     // a floor above the goal
  EXPECT_DOUBLE_EQ(krylov_forcing_term(s, 2.0, 1.0, 0), 0.1);         // never looser than c
  s.residual_tolerance = 1e-24;
  EXPECT_DOUBLE_EQ(krylov_forcing_term(s, 1e-12, 1.0, 0), kKrylovTolerance);  // never tighter
  s.krylov_forcing = 0;
  EXPECT_DOUBLE_EQ(krylov_forcing_term(s, 1.0, 1.0, 0), kKrylovTolerance);
}

// A block large enough for AUTO's conjugate gradients (clamped at x = 0, pulled 5 % at x = 1):
// with the forcing term, Newton reaches the same state as with every CG solve to 1e-12, in the
// same number of iterations, and a Krylov solve stops at the tolerance it is given.
TEST(NewtonSolver, InexactKrylovSolvesReachTheExactlySolvedStateInAsManyIterations) {
  MechanicsSetup s;
  s.mesh = make_box_mesh({0, 0, 0}, {1, 1, 1}, {13, 13, 13});
  s.faces = faces({{"x_min", FaceConstraint::fixed}});
  for (auto node : s.mesh.find_face_set("x_max")->nodes) s.prescribed.push_back({node, 0, 0.05});
  auto solve = [&](double forcing) {
    auto p = elastic_parameters(1.0, 0.3);
    p.solver.newton.residual_tolerance = 1e-12;
    p.solver.newton.displacement_tolerance = 1e-12;
    p.solver.newton.krylov_forcing = forcing;
    auto b = make(s, p);
    const MechanicsResult r = b->solve({}, 1.0);
    EXPECT_TRUE(r.report.converged) << r.report.message;
    EXPECT_EQ(r.report.linear_solver, "cg, kept cholmod");
    return std::pair{b->displacement(), r.report};
  };
  const auto [u_exact, exact] = solve(0);
  const auto [u_inexact, inexact] = solve(0.1);
  EXPECT_EQ(inexact.newton_iterations, exact.newton_iterations);
  EXPECT_LE(inexact.residual_norms.back(), 1e-12);
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < u_exact.size(); ++i)
    diff = std::max(diff, std::abs(u_exact[i] - u_inexact[i])), scale = std::max(scale, std::abs(u_exact[i]));
  std::printf("Newton iterations %d (exact CG) and %d (forcing 0.1); max |Δu| / max |u| = %.2e\n", exact.newton_iterations,
              inexact.newton_iterations, diff / scale);
  EXPECT_LT(diff / scale, 1e-11);  // ten times Newton's displacement tolerance
  EXPECT_GT(diff, 0.0);  // the solves did stop earlier (else the test shows nothing)
}

TEST(LinearSolver, KrylovSolvesStopAtTheToleranceGivenAndDirectOnesIgnoreIt) {
  const int n = int(kDirectCholeskyEquations) + 100;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.5 + 0.3 * std::sin(0.01 * i));
    if (i + 1 < n) t.emplace_back(i, i + 1, -1.0), t.emplace_back(i + 1, i, -1.0);
  }
  Eigen::SparseMatrix<double> k(n, n);
  k.setFromTriplets(t.begin(), t.end());
  k.makeCompressed();
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1, 1).array().cos();
  LinearSolver cg(LinearSolverKind::automatic), direct(LinearSolverKind::cholmod);
  // A nearby K on the kept factor, so that CG has iterations to stop.
  ASSERT_TRUE(cg.factorize(k, true));
  ASSERT_EQ(cg.method(), "cg, kept cholmod");
  cg.solve(b);
  Eigen::SparseMatrix<double> k2 = k;
  k2.diagonal().array() += 0.2;
  ASSERT_TRUE(cg.factorize(k2, true));
  ASSERT_TRUE(direct.factorize(k2, true));
  const double loose = (k2 * cg.solve(b, 1e-4) - b).norm() / b.norm();
  const double tight = (k2 * cg.solve(b) - b).norm() / b.norm();
  std::printf("relative residuals: CG to 1e-4 %.2e, to the default %.2e\n", loose, tight);
  EXPECT_LE(loose, 1e-4);
  EXPECT_GT(loose, 1e-11);
  EXPECT_LE(tight, kKrylovTolerance);
  EXPECT_LT((k2 * direct.solve(b, 1e-2) - b).norm() / b.norm(), 1e-13);
}

// Symmetry planes of any orientation: the LAC eighth turned by a rotation R (its x_max, y_max
// and, for the oblique turn, z_max planes tilted; the sprouts turned with it) must give the
// turned solution, u'(R X) = R u(X), node by node. The tilted planes' constraints (local frames
// at their nodes, Tᵀ K T in the tangent) and the sprouts' mirror images in them are what is
// tested; without fibres (whose sphere rule is fixed in space) and with the exact σ_A sum the
// problem is exactly equivariant, so what differs is the Newton tolerance.
namespace {
MechanicsResult solve_turned(const Mat3& r, std::vector<Sprout> sprouts) {
  MechanicsSetup s = lac_setup({7, 2, 2});
  for (auto& x : s.mesh.nodes) x = r * x;
  for (auto& f : s.mesh.face_sets) {
    const Vec3 n = r * Vec3::Unit(f.normal_axis);
    const bool still_axis = n.cwiseAbs().maxCoeff() > 1 - 1e-15;
    f.normal_axis = still_axis ? f.normal_axis : -1;  // a turned face is a tilted plane
  }
  const Vec3 hi = r * Vec3(10250, 2750, 1500);
  s.mirror_planes.clear();
  for (int a = 0; a < 3; ++a) {
    const Vec3 n = r * Vec3::Unit(a);
    if (n.cwiseAbs().maxCoeff() > 1 - 1e-15) s.mirror_planes.push_back({a, hi(a)});
    else s.mirror_planes.push_back({-1, n.dot(hi), n});
  }
  for (auto& sp : sprouts) sp.position = r * sp.position, sp.direction = r * sp.direction;
  auto p = elastic_parameters(3.452e-5, 0.0);
  p.active.field.magnitude = 1.5e-5;  // MPa: about 70 µm from 30 sprouts, well into the nonlinear range
  auto b = std::make_unique<FiniteStrainBackend>(direct_sum_factory());
  b->initialise(s, p);
  MechanicsLoads l;
  l.sprouts = sprouts;
  auto out = b->solve(l, kPublishedDt);
  EXPECT_TRUE(out.report.converged) << out.report.message;
  return out;
}
}  // namespace

TEST(TiltedSymmetry, ATurnedGelGivesTheTurnedSolution) {
  const auto sprouts = random_sprouts(30, {0, 0, 0}, {10250, 2750, 1500}, 17);
  const MechanicsResult ref = solve_turned(Mat3::Identity(), sprouts);
  const double scale = max_abs(ref.displacement);
  ASSERT_GT(scale, 0.1);
  const Mat3 about_z = Eigen::AngleAxisd(0.5236, Vec3::UnitZ()).toRotationMatrix();  // 30°: x, y planes tilt
  const Mat3 oblique = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();  // all three
  for (const Mat3& r : {about_z, oblique}) {
    const MechanicsResult turned = solve_turned(r, sprouts);
    double worst = 0;
    for (std::size_t n = 0; n < ref.displacement.size() / 3; ++n) {
      const Vec3 u(ref.displacement[3 * n], ref.displacement[3 * n + 1], ref.displacement[3 * n + 2]);
      const Vec3 v(turned.displacement[3 * n], turned.displacement[3 * n + 1], turned.displacement[3 * n + 2]);
      worst = std::max(worst, (v - r * u).norm());
    }
    std::printf("turned gel: max |u' - R u| = %.2e of max |u| = %.3g µm, Newton %d\n", worst, scale,
                turned.report.newton_iterations);
    EXPECT_LT(worst, 1e-7 * scale);
  }
}

TEST(TiltedSymmetry, ConstraintsRefuseWhatTheyCannotHold) {
  MechanicsSetup s = lac_setup({2, 1, 1});
  const Mat3 r = Eigen::AngleAxisd(0.4, Vec3::UnitZ()).toRotationMatrix();
  for (auto& x : s.mesh.nodes) x = r * x;
  for (auto& f : s.mesh.face_sets) f.normal_axis = f.normal_axis == 2 ? 2 : -1;
  // A grip on a node of a tilted symmetry plane: the frame and the value would fight.
  const auto& xmax = s.mesh.find_face_set("x_max")->nodes;
  std::vector<PrescribedDisplacement> grip{{xmax.front(), 0, 5.0}};
  EXPECT_THROW(DirichletConstraints(s.mesh, s.faces, grip), std::invalid_argument);
  // A curved "symmetry plane".
  s.mesh.nodes[xmax.front()] += Vec3(0, 0, 0) + r * Vec3(50, 0, 0);
  EXPECT_THROW(DirichletConstraints(s.mesh, s.faces), std::invalid_argument);
}
