#pragma once
// The mechanics half of the co-simulation behind one interface, so that a scene can pick the
// backend it needs (finite strain, the paper's; small strain; none) by name.
//
// Call order: initialise() once; then solve() once per mechanics solve (in time order),
// checkpoint() / restore() between solves. Failure rules:
//   * initialise() throws std::invalid_argument for a bad mesh, face set or parameter;
//   * solve() throws std::invalid_argument for loads that do not fit the mesh (sizes, φ ∉ [0,1],
//     non-finite values, zero sprout directions);
//   * a solve that does not converge returns report.converged = false (inverted = true when an
//     element turned inside out, with its id) and leaves the state as it was before the call;
//   * restore() throws std::invalid_argument, naming the reason, for bytes that are not a
//     checkpoint of this format version, a checksum mismatch, a state of another backend or
//     mesh size, or a non-finite value; the state is then as it was.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "geometry/hex_mesh.hpp"
#include "mechanics_service/active_stress/symmetry_sources.hpp"
#include "mechanics_service/fe/active_stress_source.hpp"
#include "mechanics_service/fe/dirichlet.hpp"
#include "mechanics_service/materials/maxwell_viscoelastic.hpp"
#include "mechanics_service/materials/passive_mixture.hpp"
#include "mechanics_service/solver/linear_solver.hpp"
#include "mechanics_service/solver/newton_solver.hpp"
#include "model/density_scale.hpp"

namespace angiocosim::v1 {
class MechanicsState;
}

namespace angio::mechanics {

struct MechanicsSetup {
  geometry::HexMesh mesh;
  std::vector<FaceCondition> faces;
  std::vector<PrescribedDisplacement> prescribed;  // tests and verification problems
  std::vector<MirrorPlane> mirror_planes;          // symmetry planes the sprout images reflect in
};

struct ActiveStressParameters {
  // Eq. (8) and the field's speed/accuracy knobs (a, b, N, cutoff, far field: docs/active_stress.md),
  // with SproutStressField's defaults unless set; far_field = !ActiveStress.exact_sum through the
  // protocol. Its mirror planes are ignored: the backend takes them from the setup.
  SproutStressParameters field;
  bool time_ramp = true;           // S(t)
  std::array<double, 4> ramp{-0.004, 1.0081, 3.0, 0.5436};
  bool symmetry_images = true;
  SymmetryImageRule image_rule = SymmetryImageRule::Reflection;  // the 2015 code: TranslationUnflipped
  bool forward_fan = false;                                      // the 2015 code: true
  model::DensityScaleParameters density_scale;
  bool operator==(const ActiveStressParameters&) const = default;
};

struct SolverParameters {
  NewtonSettings newton;  // iterations, tolerances, line search, cut-backs
  LinearSolverKind linear_solver = LinearSolverKind::automatic;
  int threads = 0;  // 0 = all cores
  // Evaluate σ_A once per Newton pass and expand it to first order in the positions (refreshed
  // until the true residual converges) instead of on every residual. Same converged answer,
  // fewer field evaluations (docs/mechanics.md, "Frozen active stress").
  bool frozen_active_stress = true;
  int max_active_stress_refreshes = 10;
  // Split σ_A = σ_near + σ_rest (frozen scheme only): the sources within near_radius are summed
  // exactly on every residual, only the smooth remainder is linearised. A pass then ends the
  // solve without refreshing the field when the expansion's error, measured against the true
  // field at linearisation_check_points Gauss points (half of them the farthest-moved), is at
  // most active_stress_tolerance (relative Frobenius over those points). Tolerance 0 = refresh
  // until the true residual converges (the strict scheme). docs/mechanics.md, "Split active
  // stress".
  bool split_active_stress = true;
  double active_stress_tolerance = 1e-5;
  double near_radius = 0;  // µm; 0 = 1.6/b (400 µm for the model's b), 400 µm if b = 0
  double near_taper = 0.5;  // share of near_radius over which σ_near tapers off (C¹)
  std::size_t linearisation_check_points = 512;
  // Start Newton from the committed state plus the previous solve's increment (scaled by the
  // ratio of the ramp factors S(t)): in the dashpot regime successive increments are nearly
  // equal. Tolerances keep their meaning (measured from the committed state). Frozen scheme only;
  // the small-strain backend never warm-starts.
  bool warm_start = true;
  bool operator==(const SolverParameters&) const = default;
};

struct MechanicsParameters {
  PassiveMixtureParameters passive;
  ViscoelasticParameters viscoelastic;
  ActiveStressParameters active;
  SolverParameters solver;
  bool operator==(const MechanicsParameters&) const = default;
};

struct MechanicsLoads {
  double time_days = 0;
  std::vector<Sprout> sprouts;
  std::vector<double> phi;      // per element (empty = 0 everywhere)
  std::vector<double> density;  // ρ per node, mg/ml (empty = the reference density everywhere)
  bool include_stress = false;  // fill MechanicsResult::element_cauchy_stress (output frames)
};

struct SolverReport {
  bool converged = false;
  bool roundoff_converged = false;  // ended at the roundoff floor, not within residual_tolerance
  int newton_iterations = 0;
  int cutbacks = 0;
  std::vector<double> residual_norms, displacement_norms, energy_norms;
  std::string linear_solver;
  double min_jacobian = 1;
  std::uint32_t min_jacobian_element = 0;
  bool inverted = false;
  std::string message;
  std::uint32_t sprouts = 0;
  std::uint64_t sprout_pairs = 0;  // source × integration point pairs in the last residual
  int field_evaluations = 0;       // batch evaluations of σ_A (with the frozen scheme: passes)
  int gradient_evaluations = 0;    // of which with ∂σ_A/∂x
  bool warm_started = false;       // Newton started from the predicted increment
  bool exact_active_stress_fallback = false;  // the split σ_A failed; redone with the exact one
  // Measured relative error of the frozen expansion the solve ended on (Frobenius over the checked
  // Gauss points); 0 when the solve ended on a refresh (the true field) or did not freeze σ_A.
  double active_stress_linearisation_error = 0;
};

struct PhaseTimes {  // seconds
  double active_stress = 0, assembly = 0, factorisation = 0, linear_solve = 0, total = 0;
};

struct MechanicsResult {
  std::vector<double> displacement_increment;  // 3 per node, since the previous solve
  std::vector<double> displacement;            // 3 per node, total
  std::vector<double> deformation_gradient;    // 9 per node, row-major, total F (nodal average)
  std::vector<double> jacobian;                // per node, det of that average
  std::vector<double> element_active_stress;   // per element, ‖σ_A‖ (Frobenius) at the centre
  std::vector<double> element_jacobian;        // per element, J at the centre
  // Per element, 9 values row-major (MPa), if asked for: σ_P averaged over the Gauss points plus
  // S(t) s_ρ σ_A at the centre (Eq. 12); empty otherwise.
  std::vector<double> element_cauchy_stress;
  SolverReport report;
  PhaseTimes times;
};

class MechanicsBackend {
 public:
  virtual ~MechanicsBackend() = default;
  virtual std::string name() const = 0;
  virtual void initialise(const MechanicsSetup& setup, const MechanicsParameters& parameters) = 0;
  virtual MechanicsResult solve(const MechanicsLoads& loads, double dt_seconds) = 0;
  // The committed state as a message (checkpoint.proto) and back. load() validates everything
  // (sizes, finite values) before it changes anything.
  virtual void save(angiocosim::v1::MechanicsState& state) const = 0;
  virtual void load(const angiocosim::v1::MechanicsState& state) = 0;

  // The sealed bytes of the state (protocol/checkpoint_blob.hpp, format kCheckpointFormat) with
  // the caller's step in them, and back: restore() returns that step.
  std::string checkpoint(std::uint32_t step = 0) const;
  std::uint32_t restore(const std::string& bytes);
};

// "finite_strain" (default), "small_strain" (one linearised step per solve), "none".
// Throws std::invalid_argument for another name.
std::unique_ptr<MechanicsBackend> make_backend(const std::string& name, ActiveStressFactory factory);

// The checkpoint's kind and version (CheckpointBlob) and their name, CheckpointReply.format.
// 3: a MechanicsState message (1 and 2 were raw binary; they no longer restore).
inline constexpr const char* kCheckpointKind = "angio-mechanics";
inline constexpr std::uint32_t kCheckpointVersion = 3;
inline constexpr const char* kCheckpointFormat = "angio-mechanics/3";

}  // namespace angio::mechanics
