#pragma once
// Parameters of the growth model (model.md §2-3) as plain data, with the defaults of model.md.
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
  double amplitude = 1900;     // A
  double width = 1.4549;       // B, days
  double midpoint = 4.9474;    // x0, days
  double offset = -19.1278;    // y0
  double operator()(double t) const;
  bool operator==(const GrowthCurve&) const = default;
};

enum class FibrilUpdate : std::uint8_t {
  TotalDeformation,  // θ = normalise(F θ0), ρ = ρ0/J (Eqs. 22-23)
  Compounding,       // θ ← normalise(F_inc θ), ρ ← ρ/J_inc with F_inc = F_n F_{n-1}^{-1}
};

// The two kinds of domain boundary of §2.5.
enum class BoundaryKind : std::uint8_t {
  Mesh = 0,       // symmetry plane or clamped face: cut the segment, stop the tip
  Construct = 1,  // free gel surface: cut, continue in the face plane, tip stays active
};

struct GrowthParameters {
  double initial_density = 3.0;            // ρ0, mg/ml
  std::uint32_t fragment_count = 0;        // 0: seeding_density_per_ml × gel volume
  double seeding_density_per_ml = 50000;   // 1 ml = 1e12 µm³
  double fragment_length = 42.20;          // µm (= G(0))
  GrowthCurve growth_curve;
  double length_scale = 0.6;               // λ
  model::DensityScaleParameters density_scale;
  double fibril_weight = 10;               // w_θ
  double parent_weight = 100;              // w_p
  bool fibril_sign_follows_parent = true;  // use ±θ with θ·u_parent >= 0
  double branch_rate = 0.1;                // b0
  double initial_branch_probability = 0.2697;
  double anastomosis_distance = 25;        // δ, µm; 0 switches anastomosis off
  double vessel_radius = 3.5;              // r_v, µm
  bool wall_stopped_tips_keep_stress = true;
  FibrilUpdate fibril_update = FibrilUpdate::TotalDeformation;
  // Imaged region for the alignment histogram: xmin ymin zmin xmax ymax zmax (model.md §7).
  std::array<double, 6> alignment_region{10250 - 1274, 2750 - 1274, 1500 - 150, 10250, 2750, 1500};
  double alignment_bin_width_deg = 10;
  // Our choices where the paper is silent (docs/growth.md): both default to the paper's reading.
  bool anastomosis_deactivates_target_tip = true;  // "any active growth tips involved"
  bool construct_boundary_keeps_length = false;    // false: the new segment is v_∥ itself (Eq. 5)
  bool operator==(const GrowthParameters&) const = default;
};

// Valid values are the service's business: it checks the GrowthConfig against the ranges and
// rules declared in messages.proto before mapping it here (protocol/parameters.hpp).

// The growth time steps live in model/growth_schedule.hpp (shared with the orchestrator).
using model::fixed_step_times;
using model::published_step_times;

}  // namespace angio::growth
