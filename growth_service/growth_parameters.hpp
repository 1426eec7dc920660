#pragma once
// Parameters of the growth model (docs/model.md §2-3) as plain data.
// The service layer fills them from v1::GrowthConfig; the library never sees the protocol.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "model/density_scale.hpp"
#include "model/growth_schedule.hpp"

namespace angio::growth {

// G(t) = y0 + A / (1 + exp(-(t - x0)/B)), µm, t in days: the measured mean vessel length.
struct GrowthCurve {
  double amplitude;  // A
  double width;      // B, days
  double midpoint;   // x0, days
  double offset;     // y0
  double operator()(double t) const;
  bool operator==(const GrowthCurve&) const = default;
};

enum class FibrilUpdate : std::uint8_t {
  TotalDeformation,  // θ = normalise(F θ0), ρ = ρ0/J (Eqs. 22-23)
  Compounding,       // θ ← normalise(F_inc θ), ρ ← ρ/J_inc with F_inc = F_n F_{n-1}^{-1}
  TotalFCompounding, // θ ← normalise(F θ) once per adjacent element, pairwise averaged; ρ = ρ0/J (2015 code)
};

// The two kinds of domain boundary of §2.5.
enum class BoundaryKind : std::uint8_t {
  Mesh = 0,       // symmetry plane or clamped face: cut the segment, stop the tip
  Construct = 1,  // free gel surface: cut, continue in the face plane, tip stays active
};

// No defaults here: every value comes from v1::GrowthConfig, whose annotated fields in
// messages.proto are the one home of the defaults, ranges and meaning (docs/parameters.md).
// Tests and benchmarks start from parameters_from_proto(protocol::default_growth_config()).
struct GrowthParameters {
  double initial_density;            // ρ0, mg/ml
  std::uint32_t fragment_count;      // 0: seeding_density_per_ml × gel volume
  double seeding_density_per_ml;     // 1 ml = 1e12 µm³
  double fragment_length;            // µm (= G(0))
  GrowthCurve growth_curve;
  double length_scale;               // λ
  model::DensityScaleParameters density_scale;
  double fibril_weight;              // w_θ
  double parent_weight;              // w_p
  bool fibril_sign_follows_parent;   // use ±θ with θ·u_parent >= 0
  double branch_rate;                // b0
  double initial_branch_probability;
  double anastomosis_distance;       // δ, µm; 0 switches anastomosis off
  double vessel_radius;              // r_v, µm
  bool wall_stopped_tips_keep_stress;
  FibrilUpdate fibril_update;
  std::array<double, 6> alignment_region;  // imaged box: xmin ymin zmin xmax ymax zmax
  double alignment_bin_width_deg;
  bool anastomosis_deactivates_target_tip;  // "any active growth tips involved"
  bool construct_boundary_keeps_length;     // false: the new segment is v_∥ itself (Eq. 5)
  // The 2015 code's rules (all false/true = the model.md default; messages.proto says what each does).
  bool anastomosis_to_segment_ends;         // node-to-node fusion, anastomosed segments excluded
  bool fibril_sign_by_tip_end;              // ±θ by the tip's sign (with fibril_sign_follows_parent false)
  bool branch_as_released_code;             // θ at node 1, weighted u, random sign
  bool initial_branch_or_draw;              // step 1: at most one branch per initial fragment
  bool boundary_segments_can_branch;        // false: BCdead segments never branch
  bool mirror_realisation_xy;               // seed, then reflect fibrils and fragments across x = y
  int threads;  // OpenMP threads of the coupled step's per-segment work; 0 = all; never changes a result
  bool operator==(const GrowthParameters&) const = default;
};

// Valid values are the service's business: it checks the GrowthConfig against the ranges and
// rules declared in messages.proto before mapping it here (protocol/parameters.hpp).

// The growth time steps live in model/growth_schedule.hpp (shared with the orchestrator).
using model::fixed_step_times;
using model::published_step_times;

}  // namespace angio::growth
