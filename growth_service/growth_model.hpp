#pragma once
// The growth half of the co-simulation as plain computation (model.md §2, §3, §6): it owns the
// mesh in its current configuration, the ECM field on its nodes and the vessel network, and
// advances growth one step at a time.
//
// Call order:
//   1. construct (mesh, boundary kind per face set, parameters, seed);
//   2. initialise() = seed_fibrils() + seed_fragments(); tests may instead set the ECM
//      (ecm().set_fibrils / set_density) and add_fragment() by hand; both only before step 1;
//   3. any sequence of apply_kinematics() (after each mechanics solve) and grow(t0, t1);
//   4. outputs at any time: statistics(), phi(), sprouts(), network_arrays();
//   5. checkpoint() / restore(): the sealed GrowthState (checkpoint.proto, format
//      angio-growth/kCheckpointVersion) with the caller's step in it; restore returns that step
//      and needs a model built with the same mesh and parameters.
// Failure rules: bad sizes, non-monotone times, points outside the mesh and corrupt checkpoints
// throw std::invalid_argument with the reason; the model is unchanged when a call throws, except
// for grow() failing half-way (not expected; a logic_error).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "geometry/hex_mesh.hpp"
#include "geometry/point_locator.hpp"
#include "growth_service/ecm_field.hpp"
#include "growth_service/growth_parameters.hpp"
#include "growth_service/random.hpp"
#include "growth_service/segment_index.hpp"
#include "growth_service/segment_tracer.hpp"
#include "growth_service/vessel_network.hpp"

namespace angio::growth {

// What a mechanics solve returns, per node (node-major, see messages.proto). Empty fields are
// absent: no displacement = no convection; no F = θ, ρ unchanged; no J = det F.
struct Kinematics {
  std::vector<double> displacement_increment;  // Δu, 3 per node
  std::vector<double> displacement;            // total u, 3 per node
  std::vector<double> deformation_gradient;    // total F, 9 per node (row-major)
  std::vector<double> jacobian;                // det F, 1 per node
};

struct Sprout {
  Vec3 position;
  Vec3 direction;
};

struct GrowthStatistics {
  double time = 0;
  std::uint32_t active_tips = 0;
  std::uint32_t stress_sprouts = 0;
  std::uint32_t segments = 0;
  double total_length = 0;
  std::uint32_t branch_points = 0;   // branching events so far
  std::uint32_t anastomoses = 0;     // fusions so far
  std::uint32_t free_ends = 0;       // points joined to exactly one segment
  double mean_phi = 0;               // vessel volume / gel volume (= volume-weighted mean φ)
  std::uint32_t fragments = 0;
  double alignment_bin_width_deg = 10;
  std::vector<double> alignment_histogram;
};

struct NetworkArrays {
  std::vector<double> points;            // 3 per point
  std::vector<std::uint32_t> segments;   // 2 per segment
  std::vector<std::uint32_t> vessel_id;
  std::vector<double> age;               // days
  std::vector<double> angle_to_x_deg;
};

// The GrowthState message version in checkpoints (2: protobuf; 1 was raw binary and no longer
// restores). CheckpointReply.format is "angio-growth/<version>".
inline constexpr std::uint32_t kCheckpointVersion = 2;

// Elements sharing each node (1 at a box corner, 8 inside a structured mesh).
std::vector<std::uint8_t> adjacent_element_counts(const geometry::HexMesh& mesh);

class GrowthModel {
 public:
  GrowthModel(geometry::HexMesh mesh, const std::map<std::string, BoundaryKind>& boundary,
              GrowthParameters parameters, std::uint64_t seed);
  GrowthModel(const GrowthModel&) = delete;
  GrowthModel& operator=(const GrowthModel&) = delete;

  // seed_fibrils() + seed_fragments(), then, with mirror_realisation_xy, the x <-> y mirror image
  // of both (the random stream is left where the unmirrored seeding leaves it).
  void initialise();
  void seed_fibrils();
  void seed_fragments();
  // One fragment a -> b (both ends inside the mesh); tips at both ends, or at b only.
  void add_fragment(const Vec3& a, const Vec3& b, bool both_tips = true);
  EcmField& ecm() { return ecm_; }
  const EcmField& ecm() const { return ecm_; }

  // Eq. (21) convection, Eqs. (22)-(23), new volumes and φ.
  void apply_kinematics(const Kinematics& k);
  // One growth step over [t_begin, t_end] (days); t_begin must be the model's time.
  void grow(double t_begin, double t_end);

  GrowthStatistics statistics() const;
  std::vector<double> alignment_histogram() const;
  std::vector<double> phi() const;  // per element
  std::vector<Sprout> sprouts() const;
  NetworkArrays network_arrays() const;

  std::string checkpoint(std::uint32_t step = 0) const;
  std::uint32_t restore(const std::string& bytes);

  double time() const { return time_; }
  std::uint32_t steps() const { return steps_; }
  std::size_t fragment_count_for_seeding() const;
  const VesselNetwork& network() const { return net_; }
  const geometry::HexMesh& mesh() const { return mesh_; }
  const geometry::PointLocator& locator() const { return *locator_; }
  const std::vector<double>& displacement() const { return u_; }
  const std::vector<double>& element_volumes() const { return volume_; }
  const std::vector<double>& element_vessel_length() const { return element_length_; }
  const GrowthParameters& parameters() const { return p_; }

 private:
  struct Extension {
    std::uint32_t point;
    std::int64_t segment = -1;  // last segment added, -1: none
    bool stopped = false;
  };
  Extension extend(std::uint32_t from, const Vec3& v, std::uint32_t vessel, int depth, const Vec3& previous_normal);
  using FragmentEnds = std::vector<std::pair<Vec3, Vec3>>;
  FragmentEnds draw_fragments();
  std::uint32_t add_point(const Vec3& x, const geometry::PointLocation& loc);
  std::uint32_t add_segment(std::uint32_t a, std::uint32_t b, std::uint32_t vessel, const TraceResult& tr,
                            double length);
  void elongate(std::uint32_t tip);
  void branch(std::uint32_t segment);
  void anastomose(std::uint32_t tip);
  // The 2015 code's variants (released_code_rules.cpp; docs/growth.md, "The released code's rules").
  void anastomose_to_segment_end(std::uint32_t tip);
  void branch_as_released_code(std::uint32_t segment);
  void orient_new_segments(std::uint32_t first, int sign);  // segments [first, end) grown by a tip of `sign`
  void mark_boundary_segment(std::int64_t segment);         // BCdead: may not branch (when configured)
  void start_branch_tip(const Extension& e, std::uint32_t vessel);
  double step_length(std::uint32_t point) const;            // λ[G(t) − G(t − dt)] s_ρ(ρ(x_point))
  std::uint32_t split(std::uint32_t segment, const SegmentHit& hit);
  double scale(double rho) const { return model::density_scale(rho, p_.density_scale); }
  geometry::Hex8Shape shape(std::uint32_t point) const;
  void recompute_geometry();  // volumes, element lengths, anastomosis index
  bool within_one_element(std::uint32_t segment) const;  // both ends strictly inside one element
  int thread_count() const;                               // GrowthParameters::threads, 0 = all cores
  void rebuild_index();
  SegmentView view() const { return {&net_.points, &net_.segments, &net_.vessel}; }
  void require_not_started(const char* what) const;

  geometry::HexMesh mesh_;
  GrowthParameters p_;
  Random rng_;
  std::vector<double> u_;  // total displacement
  std::unique_ptr<geometry::PointLocator> locator_;
  std::unique_ptr<SegmentTracer> tracer_;
  EcmField ecm_;
  VesselNetwork net_;
  SegmentIndex index_;
  std::vector<double> volume_, element_length_;
  double time_ = 0;
  std::uint32_t steps_ = 0;
  std::uint32_t branch_events_ = 0, anastomoses_ = 0;
  double step_begin_ = 0, step_end_ = 0;  // the step being grown
};

}  // namespace angio::growth
