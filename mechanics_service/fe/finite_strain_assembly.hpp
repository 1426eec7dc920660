#pragma once
// Total Lagrangian residual and tangent of the gel (Eq. 12: σ = σ_A + σ_P):
//   R_a = Σ_q (P_P + λ P_A)(F_q) G_a(q) w_q,  P_A = J σ_A(x_q) F⁻ᵀ
// with λ the continuation (cut-back) factor on the active load. Element matrices are computed in
// parallel into per-element storage and summed serially by the caller (ReducedTangent), so every
// result is identical whatever the thread count.
//
// Call order: construct → set_solve(φ, active scale, source, Δt) → begin_solve(u_committed) →
// evaluate(u, λ, …) any number of times → commit(u_converged) after a converged solve. The
// committed viscoelastic history is only changed by commit() and through history() (restore).
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "geometry/hex_mesh.hpp"
#include "mechanics_service/fe/active_stress_source.hpp"
#include "mechanics_service/fe/reference_element.hpp"
#include "mechanics_service/materials/maxwell_viscoelastic.hpp"
#include "mechanics_service/materials/passive_mixture.hpp"

namespace angio::mechanics {

using ElementMatrix = Eigen::Matrix<double, 24, 24>;
using ElementVector = Eigen::Matrix<double, 24, 1>;

struct AssemblyEvaluation {
  Eigen::VectorXd residual;        // 3 per node, all dofs (constrained ones included)
  Eigen::VectorXd magnitude;       // Σ |terms| per dof before they cancel: the roundoff scale
  double min_jacobian = 1;
  std::uint32_t min_jacobian_element = 0;
  bool inverted = false;           // some Gauss point has J ≤ 0 (min_jacobian_element names it)
  double active_seconds = 0, element_seconds = 0;
};

class FiniteStrainAssembly {
 public:
  FiniteStrainAssembly(const geometry::HexMesh& mesh, const PassiveMixtureParameters& passive,
                       const ViscoelasticParameters& viscoelastic, int threads);

  // φ per element; active_scale per Gauss point (S(t) s_ρ(ρ_q), element-major, 8 per element);
  // source may be null (no active stress) and is evaluated at the current Gauss points on every
  // evaluate() (the solver's speed-ups live in the source: linearised_active_stress.hpp); dt > 0
  // seconds when the wrapper is enabled.
  void set_solve(const std::vector<double>& phi, const std::vector<double>& active_scale,
                 const ActiveStressSource* source, double dt);
  void begin_solve(const std::vector<double>& u_committed);
  AssemblyEvaluation evaluate(const std::vector<double>& u, double load_factor, bool with_tangent);
  // Element matrices of the last evaluate(with_tangent = true).
  const std::vector<ElementMatrix>& element_matrices() const { return ke_; }
  void commit(const std::vector<double>& u);

  // Current Gauss-point positions x = X + u (element-major).
  std::vector<Eigen::Vector3d> gauss_point_positions(const std::vector<double>& u) const;
  // Cauchy σ_P (passive) and σ_A·λ at one Gauss point of u, for tests and outputs.
  Eigen::Matrix3d passive_cauchy_stress(const std::vector<double>& u, std::size_t element, int q) const;

  const std::vector<ReferenceElement>& reference() const { return reference_; }
  const geometry::HexMesh& mesh() const { return mesh_; }
  std::vector<ViscoelasticHistory>& history() { return history_; }
  const std::vector<ViscoelasticHistory>& history() const { return history_; }
  int threads() const { return threads_; }

 private:
  geometry::Hex8Coordinates element_displacement(const std::vector<double>& u, std::size_t e) const;
  MaterialPoint passive_response(const Eigen::Matrix3d& f, std::size_t e, int q, bool with_tangent) const;

  const geometry::HexMesh& mesh_;
  std::vector<ReferenceElement> reference_;
  PassiveMixture passive_;
  MaxwellViscoelastic viscoelastic_;
  int threads_;
  std::vector<double> phi_, active_scale_;
  const ActiveStressSource* source_ = nullptr;
  double dt_ = 1;
  std::vector<ViscoelasticHistory> history_;  // committed H_{n−1}, per Gauss point
  std::vector<Vec6> elastic_previous_;        // S_e(F_{n−1}) with this solve's φ, per Gauss point
  std::vector<ElementMatrix> ke_;
  std::vector<StressSample> samples_;
};

}  // namespace angio::mechanics
