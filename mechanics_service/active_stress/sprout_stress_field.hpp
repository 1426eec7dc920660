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
  int axis;           // the plane x_axis = coordinate
  double coordinate;  // µm
};

struct SproutStressParameters {
  double magnitude = 3.72e-12;    // a, MPa
  double decay = 0.004;           // b, 1/µm
  double angular_exponent = 2.0;  // N
  double cutoff_radius = 0.0;     // µm; 0 = sum every pair
  std::vector<MirrorPlane> mirror_planes;  // up to 3; images = all 2^k − 1 reflections
};

struct StressSample {
  Mat3 stress = Mat3::Zero();                  // σ_A(x) without S(t) s_ρ
  std::array<Mat3, 3> gradient{Mat3::Zero(), Mat3::Zero(), Mat3::Zero()};  // ∂σ/∂x_k
  std::uint64_t pairs = 0;                     // source points summed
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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// S(t) = r0 + r1 / (1 + exp(−(t − r2)/r3)), the released code's time ramp (model.md §4).
double active_stress_ramp(double t_days, const std::array<double, 4>& r);

}  // namespace angio::mechanics
