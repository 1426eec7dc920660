#pragma once
// σ_A as the finite-strain Newton passes see it: a decorator around one solve's true field that
// owns the active-stress speed-ups of docs/mechanics.md ("Frozen active stress", "Split active
// stress"), so that a solver only asks "is the model exact enough, else refresh it".
//
//   * Until linearise() it is the true field, evaluated on every call (the small-strain backend
//     and the finite-strain one with the speed-ups off never leave this state).
//   * After linearise(x_a) it is the first-order model about the Gauss points x_a:
//       without a near part  σ_A(x) ≈ σ_A(x_a) + ∂σ_A/∂x (x − x_a)
//       with a near part     σ_A(x) ≈ σ_near(x) + σ_rest(x_a) + ∂σ_rest/∂x (x − x_a),
//                            σ_rest = σ_A − σ_near, σ_near evaluated exactly on every call.
//     The split linearises only the smooth remainder (its error is ~½(b d)² instead of the near
//     sources' (d/r)²). The model is exact at x_a and its gradient is consistent for it.
//   * refresh(x) re-expands the value at x and keeps the gradient of the last linearise() (half
//     the cost; the tangent is then that of the earlier point).
//   * exact_enough(x) measures the model against the true field at a sample of the points and
//     compares with the tolerance (never exact enough at tolerance 0: the strict scheme).
//
// It also counts the true-field evaluations for the SolverReport. Call order: construct once
// per solve (the sources are fixed during a solve); evaluate() any number of times; linearise()
// before refresh() and exact_enough(). Points are the current Gauss-point positions, always the
// same number of them. Not for concurrent calls: evaluate() updates counters and scratch.
#include <cstdint>
#include <memory>
#include <vector>

#include "mechanics_service/fe/active_stress_source.hpp"

namespace angio::mechanics {

struct ActiveStressLinearisation {
  bool enabled = true;             // linearise at all (SolverParameters::frozen_active_stress)
  bool split = true;               // σ_near exact, only σ_rest linearised (split_active_stress)
  double near_radius = 400;        // µm, > 0
  double near_taper = 0.5;         // share of near_radius over which σ_near tapers off
  double tolerance = 1e-5;         // relative Frobenius error exact_enough() accepts; 0 = none
  std::size_t check_points = 512;  // Gauss points the error is measured at
};

struct ActiveStressCounts {
  int field_evaluations = 0;     // batch evaluations of the true σ_A (linearised: expansions)
  int gradient_evaluations = 0;  // of which with ∂σ_A/∂x (expansions only)
  std::uint64_t pairs = 0;       // source × point pairs of the last one
};

class LinearisedActiveStress final : public ActiveStressSource {
 public:
  // Builds the near part from field->near_part() when settings ask for a split (a source that
  // cannot split is linearised whole).
  LinearisedActiveStress(std::unique_ptr<ActiveStressSource> field, const ActiveStressLinearisation& settings);

  void evaluate(const std::vector<Vec3>& points, bool with_gradient, std::vector<StressSample>& out) const override;

  bool linearising() const { return settings_.enabled; }
  void linearise(const std::vector<Vec3>& points);
  void refresh(const std::vector<Vec3>& points);
  bool exact_enough(const std::vector<Vec3>& points);
  double error() const { return error_; }  // measured by the last exact_enough(), 0 before

  const ActiveStressSource& field() const { return *field_; }  // the true σ_A (uncounted)
  const ActiveStressCounts& counts() const { return counts_; }
  double seconds() const { return seconds_; }  // spent building, expanding and checking

 private:
  void expand(const std::vector<Vec3>& points, bool with_gradient);
  double measure_error(const std::vector<Vec3>& points) const;
  const std::vector<StressSample>& near_at(const std::vector<Vec3>& points, bool with_gradient) const;

  std::unique_ptr<ActiveStressSource> field_, near_;
  ActiveStressLinearisation settings_;
  bool linearised_ = false;
  std::vector<Vec3> anchors_;           // x_a, where the expansion's value was evaluated
  std::vector<StressSample> expansion_;  // σ_A (σ_rest with a near part) there, and the gradient
  mutable std::vector<StressSample> near_scratch_;
  // σ_near at the anchors as expand() evaluated it: Newton's first residual of a pass is at the
  // anchors, and reads it from here instead of evaluating it again (the same bits).
  std::vector<StressSample> near_at_anchors_;
  bool near_at_anchors_gradient_ = false;
  mutable ActiveStressCounts counts_;
  double error_ = 0, seconds_ = 0;
};

}  // namespace angio::mechanics
