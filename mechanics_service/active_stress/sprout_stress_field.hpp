#pragma once
// The sprouts' active stress field, Eq. (8) summed over all sprouts and their symmetry images
// (Eq. 9, as a true reflection: model.md §4):
//
//   σ_A(x) = Σ_s Σ_images  a · e^(−b‖r‖) · cos^N(ψ/2) · r̂⊗r̂,   r = x_s − x,  cos ψ = v̂_s·r̂
//
// The scalar factors that do not depend on the sprout, the time ramp S(t) and the density scale
// s_ρ(ρ(x)), are applied by the caller per integration point. Sprout positions are fixed during a
// mechanics solve (they are convected afterwards), so σ_A depends on the current position x of
// the matrix point only, and its consistent tangent needs ∂σ_A/∂x, which evaluate() returns.
//
// Call order: construct once per mechanics solve from the sprouts at the solve's start (the
// constructor copies them, adds the images and builds a uniform-grid index), then evaluate() as
// often as needed. Failure rules: the constructor throws std::invalid_argument naming the first
// bad input (non-finite or zero direction, non-finite position, non-finite a, negative
// b/N/r_c, a taper or far-field knob out of range, a mirror axis outside 0..2 or repeated);
// evaluate() throws std::invalid_argument for a non-finite point (the batch call checks every
// point before it starts). Design, accuracy and measured speed: docs/active_stress.md.
//
// Conventions that are decisions, not physics:
// - r → 0: r̂ is undefined, so a source closer than kCoincidentRadius to x contributes nothing.
// - N not an even integer: cos^N(ψ/2) = ((1+c)/2)^(N/2); where the base is 0 and N < 2 the
//   derivative is infinite, we return 0 there (a set of measure zero).
// - cutoff: the radial factor is multiplied by a C¹ taper T(‖r‖) that falls from 1 at
//   r_c(1 − cutoff_taper) to 0 at r_c (cubic smoothstep); cutoff_taper = 0 is a hard cut.
// - far field: cells of the index whose centre is farther than far_field_opening·h from x are
//   replaced by one cell aggregate (centroid, direction moments, position covariance); cells in
//   the next shell (width far_field_blend·h) are blended smoothly (C¹ in x) between exact and
//   aggregate; sources beyond far_field_reach/b are dropped as by a cutoff. The aggregate needs cos^N(ψ/2) as a polynomial in v̂·û: for an even integer
//   N ≤ 8 it is one (exact); for any other N ≤ 16 it is the Chebyshev interpolant of degree
//   clamp(⌈N/2⌉, 4, 8), whose error is measured per N in docs/active_stress.md. Beyond N = 16
//   every cell is summed exactly and far_field_active() is false.
//
// Pure computation: no sockets, no global state. Thread-safe for concurrent evaluate() calls.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Dense>

namespace angio::mechanics {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct Sprout {
  Vec3 position;   // tip, current configuration, µm
  Vec3 direction;  // unit growth direction v̂_s
};

struct MirrorPlane {
  int axis;                    // the plane x_axis = coordinate; −1: the plane normal·x = coordinate
  double coordinate;           // µm
  Vec3 normal = Vec3::Zero();  // unit, when axis = −1 (a plane of any orientation)
  bool operator==(const MirrorPlane& o) const {
    return axis == o.axis && coordinate == o.coordinate && normal == o.normal;
  }
  Vec3 unit_normal() const { return axis >= 0 ? Vec3::Unit(axis) : normal; }
  // x and a direction v reflected in the plane.
  void reflect(Vec3& x, Vec3& v) const;
};

struct SproutStressParameters {
  double magnitude = 3.72e-12;    // a, MPa
  double decay = 0.004;           // b, 1/µm
  double angular_exponent = 2.0;  // N
  double cutoff_radius = 0.0;     // µm; 0 = sum every pair
  std::vector<MirrorPlane> mirror_planes;  // up to 3, mutually orthogonal; images = all 2^k − 1 reflections
  // Speed/accuracy knobs (added after the physical ones so positional initialisers still work).
  // Defaults = the recommendation of docs/active_stress.md: no cutoff, far field with 500 µm cells
  // and an exact zone of 3 cells, sources beyond 16/b dropped: σ_A error 2.2e-4, ∂σ_A/∂x error
  // 6.8e-4 (Frobenius over the Gauss points, 20k sprouts), 5× cheaper than the exact sum and
  // cheaper and more accurate than the exact sum cut at r_c = 2800 µm. far_field = false gives
  // the exact sum.
  double cutoff_taper = 0.1;       // share of r_c over which the C¹ taper runs, [0, 1); 0 = hard cut
  bool far_field = true;           // aggregate far cells (N ≤ 16; else exact)
  double far_field_opening = 3.0;  // exact within this many cell sizes of a cell centre, ≥ 1.5
  double far_field_blend = 1.0;    // width of the exact→aggregate blend shell, cell sizes, (0, 1]
  double cell_size = 0.0;          // µm, index cell edge h; 0 = automatic: 2/b with the far
                                   // field, 1/b without (enlarged if the grid would be huge)
  // With the far field, sources beyond this many decay lengths 1/b are dropped (through the
  // cutoff's taper, so r_c = min(r_c, reach/b)); 0 = none. At 16, e^(−bρ) < 1.2e-7 and a uniform
  // density loses a share of σ_A of 1.6e-5: below the far field's own error, and it removes most
  // far cells of a gel ten decay lengths across. The exact sum (far_field = false) never truncates.
  double far_field_reach = 16.0;
  bool operator==(const SproutStressParameters&) const = default;
};

struct StressSample {
  Mat3 stress = Mat3::Zero();                  // σ_A(x) without S(t) s_ρ
  std::array<Mat3, 3> gradient{Mat3::Zero(), Mat3::Zero(), Mat3::Zero()};  // ∂σ/∂x_k
  std::uint64_t pairs = 0;  // kernel evaluations: sources summed exactly + far cell aggregates
};

class SproutStressField {
 public:
  SproutStressField(const std::vector<Sprout>& sprouts, const SproutStressParameters& parameters);
  ~SproutStressField();
  SproutStressField(SproutStressField&&) noexcept;
  SproutStressField& operator=(SproutStressField&&) noexcept;

  StressSample evaluate(const Vec3& x, bool with_gradient) const;
  // Many points at once, parallel over points, results independent of the thread count.
  void evaluate(const std::vector<Vec3>& points, bool with_gradient,
                std::vector<StressSample>& out) const;

  std::size_t source_count() const;  // sprouts × (1 + images)
  double cell_size() const;           // the index cell edge actually used, µm
  bool far_field_active() const;      // far_field requested and applicable to N

  // Below this distance a source contributes 0 (r̂ undefined), µm.
  static constexpr double kCoincidentRadius = 1e-9;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// S(t) = r0 + r1 / (1 + exp(−(t − r2)/r3)), the released code's time ramp (model.md §4).
double active_stress_ramp(double t_days, const std::array<double, 4>& r);

}  // namespace angio::mechanics
