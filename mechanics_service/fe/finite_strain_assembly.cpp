#include "mechanics_service/fe/finite_strain_assembly.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mechanics_service/fe/element_tangent_kernel.hpp"
#include "mechanics_service/materials/first_piola.hpp"

namespace angio::mechanics {

namespace {

// The [a][i][k][b] sum of add_point_tangent as the element's 24×24 K_(ai)(bk).
ElementMatrix element_matrix(const ElementTangentSum& k) {
  ElementMatrix m;
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i)
      for (int kk = 0; kk < 3; ++kk)
        for (int b = 0; b < 8; ++b) m(3 * a + i, 3 * b + kk) = k[tangent_sum_index(a, i, kk, b)];
  return m;
}
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

FiniteStrainAssembly::FiniteStrainAssembly(const geometry::HexMesh& mesh,
                                           const PassiveMixtureParameters& passive,
                                           const ViscoelasticParameters& viscoelastic, int threads)
    : mesh_(mesh),
      reference_(make_reference_elements(mesh)),
      passive_(passive),
      viscoelastic_(viscoelastic),
      threads_(threads < 1 ? 1 : threads) {
  const std::size_t ngp = kGaussPoints * mesh.element_count();
  phi_.assign(mesh.element_count(), 0.0);
  active_scale_.assign(ngp, 0.0);
  history_.assign(ngp, ViscoelasticHistory{});
  elastic_previous_.assign(ngp, Vec6::Zero());
  ke_.resize(mesh.element_count());
}

void FiniteStrainAssembly::set_solve(const std::vector<double>& phi, const std::vector<double>& active_scale,
                                     const ActiveStressSource* source, double dt) {
  if (phi.size() != mesh_.element_count()) throw std::invalid_argument("assembly: φ needs one value per element");
  if (active_scale.size() != kGaussPoints * mesh_.element_count())
    throw std::invalid_argument("assembly: active scale needs one value per Gauss point");
  if (viscoelastic_.enabled() && !(dt >= 0)) throw std::invalid_argument("assembly: Δt must be >= 0");
  phi_ = phi;
  active_scale_ = active_scale;
  source_ = source;
  dt_ = dt;
}

geometry::Hex8Coordinates FiniteStrainAssembly::element_displacement(const std::vector<double>& u,
                                                                   std::size_t e) const {
  geometry::Hex8Coordinates ue;
  const auto& nodes = mesh_.elements[e];
  for (int a = 0; a < 8; ++a)
    for (int c = 0; c < 3; ++c) ue(a, c) = u[3 * nodes[a] + c];
  return ue;
}

std::vector<Eigen::Vector3d> FiniteStrainAssembly::gauss_point_positions(const std::vector<double>& u) const {
  std::vector<Eigen::Vector3d> x(kGaussPoints * mesh_.element_count());
  for (std::size_t e = 0; e < mesh_.element_count(); ++e) {
    const geometry::Hex8Coordinates xe = mesh_.element_coordinates(e, u);
    for (int q = 0; q < kGaussPoints; ++q) x[kGaussPoints * e + q] = xe.transpose() * reference_[e].shape[q];
  }
  return x;
}

MaterialPoint FiniteStrainAssembly::passive_response(const Eigen::Matrix3d& f, std::size_t e, int q,
                                                     bool with_tangent) const {
  const Mat3 c = f.transpose() * f;
  const MaterialPoint elastic = passive_.response(c, phi_[e], with_tangent);
  const std::size_t g = kGaussPoints * e + q;
  return viscoelastic_.response(elastic, elastic_previous_[g], history_[g], dt_, with_tangent);
}

void FiniteStrainAssembly::begin_solve(const std::vector<double>& u) {
  if (!viscoelastic_.enabled()) return;
  // S_e,n−1 re-evaluated with this solve's φ: a change of φ between solves is then not mistaken
  // for an elastic stress increment (docs/mechanics.md, "Viscoelastic reference").
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (std::size_t e = 0; e < mesh_.element_count(); ++e) {
    const auto ue = element_displacement(u, e);
    for (int q = 0; q < kGaussPoints; ++q) {
      const Mat3 f = deformation_gradient(ue, reference_[e].gradient[q]);
      elastic_previous_[kGaussPoints * e + q] = passive_.response(f.transpose() * f, phi_[e], false).stress;
    }
  }
}

void FiniteStrainAssembly::commit(const std::vector<double>& u) {
  if (!viscoelastic_.enabled()) return;
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (std::size_t e = 0; e < mesh_.element_count(); ++e) {
    const auto ue = element_displacement(u, e);
    for (int q = 0; q < kGaussPoints; ++q) {
      const std::size_t g = kGaussPoints * e + q;
      const Mat3 f = deformation_gradient(ue, reference_[e].gradient[q]);
      const Vec6 se = passive_.response(f.transpose() * f, phi_[e], false).stress;
      history_[g] = viscoelastic_.advance(se, elastic_previous_[g], history_[g], dt_);
      elastic_previous_[g] = se;
    }
  }
}

Eigen::Matrix3d FiniteStrainAssembly::passive_cauchy_stress(const std::vector<double>& u, std::size_t e,
                                                            int q) const {
  const Mat3 f = deformation_gradient(element_displacement(u, e), reference_[e].gradient[q]);
  const Mat3 s = from_voigt(passive_response(f, e, q, false).stress);
  return f * s * f.transpose() / f.determinant();
}

AssemblyEvaluation FiniteStrainAssembly::evaluate(const std::vector<double>& u, double load_factor,
                                                  bool with_tangent) {
  const std::size_t ne = mesh_.element_count();
  AssemblyEvaluation out;
  const bool active = source_ != nullptr && load_factor != 0;
  auto t0 = std::chrono::steady_clock::now();
  if (active) source_->evaluate(gauss_point_positions(u), with_tangent, samples_);
  out.active_seconds = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();

  std::vector<ElementVector> re(ne), me(ne);
  std::vector<double> min_j(ne);
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (std::size_t e = 0; e < ne; ++e) {
    const auto ue = element_displacement(u, e);
    const ReferenceElement& ref = reference_[e];
    ElementVector r = ElementVector::Zero(), m = ElementVector::Zero();
    ElementTangentSum k;  // 4.6 kB: cleared only when a tangent is summed into it
    if (with_tangent) k.fill(0.0);
    double jmin = std::numeric_limits<double>::infinity();
    for (int q = 0; q < kGaussPoints; ++q) {
      const auto& g = ref.gradient[q];
      const Mat3 f = deformation_gradient(ue, g);
      const double j = f.determinant();
      jmin = std::min(jmin, j);
      if (!(j > 0)) continue;  // reported through min_j; no stress at an inverted point
      FirstPiolaPoint p;
      const MaterialPoint passive = passive_response(f, e, q, with_tangent);
      add_passive_first_piola(f, passive, with_tangent, p);
      // |P| before cancellation, the roundoff scale of this point's forces: |F| |S| for the
      // passive terms (P = F S), plus |P_A|.
      Mat3 p_scale = f.cwiseAbs() * from_voigt(passive.scale);
      const std::size_t gp = kGaussPoints * e + q;
      if (active) {
        const double c = load_factor * active_scale_[gp];
        const StressSample& s = samples_[gp];
        const Mat3 p_passive = p.stress;
        add_active_first_piola(f, c * s.stress, {c * s.gradient[0], c * s.gradient[1], c * s.gradient[2]},
                               with_tangent, p);
        p_scale += (p.stress - p_passive).cwiseAbs();
      }
      const double w = ref.weight[q];
      // R_ai = Σ_J P_iJ G_aJ w
      const Eigen::Matrix<double, 8, 3> ra = g * p.stress.transpose() * w;
      const Eigen::Matrix<double, 8, 3> ma = g.cwiseAbs() * p_scale.transpose() * w;
      for (int a = 0; a < 8; ++a)
        for (int i = 0; i < 3; ++i) {
          r(3 * a + i) += ra(a, i);
          m(3 * a + i) += ma(a, i);
        }
      if (with_tangent) add_point_tangent(g, ref.shape[q], p.tangent, p.position_tangent, w, k);
    }
    re[e] = r;
    me[e] = m;
    min_j[e] = jmin;
    if (with_tangent) ke_[e] = element_matrix(k);
  }
  out.residual = Eigen::VectorXd::Zero(3 * mesh_.node_count());
  out.magnitude = Eigen::VectorXd::Zero(3 * mesh_.node_count());
  out.min_jacobian = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < ne; ++e) {
    const auto& nodes = mesh_.elements[e];
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 3; ++i) {
        out.residual(3 * nodes[a] + i) += re[e](3 * a + i);
        out.magnitude(3 * nodes[a] + i) += me[e](3 * a + i);
      }
    if (min_j[e] < out.min_jacobian) {
      out.min_jacobian = min_j[e];
      out.min_jacobian_element = std::uint32_t(e);
    }
  }
  out.inverted = !(out.min_jacobian > 0);
  out.element_seconds = seconds_since(t0);
  return out;
}

}  // namespace angio::mechanics
