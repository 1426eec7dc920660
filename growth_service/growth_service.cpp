#include "growth_service/growth_service.hpp"

#include <cmath>
#include <stdexcept>

#include "protocol/boundary_conditions.hpp"
#include "protocol/mesh_codec.hpp"
#include "protocol/parameters.hpp"
#include "protocol/reply_checks.hpp"

namespace angio::growth {

using protocol::ProtocolError;

namespace {
[[noreturn]] void invalid(const std::string& reason) { throw ProtocolError(v1::INVALID_ARGUMENT, reason); }

model::DensityScaleParameters density_scale_from_proto(const v1::DensityScale& d) {
  model::DensityScaleParameters p;
  p.c0 = d.c0();
  p.c1 = d.c1();
  p.c2 = d.c2();
  p.reference_density = d.reference_density();
  p.released_code = d.mode() == v1::RELEASED_CODE;
  return p;
}

std::vector<double> to_vector(const google::protobuf::RepeatedField<double>& f) { return {f.begin(), f.end()}; }
}  // namespace

// Ranges and cross-field rules come from the annotations in messages.proto, checked by the same
// code the orchestrator runs on the YAML (protocol/parameters.hpp); this is only the mapping.
GrowthParameters parameters_from_proto(const v1::GrowthConfig& c) {
  protocol::require_valid_parameters(c, "growth");
  GrowthParameters p{};
  p.initial_density = c.initial_density();
  p.fragment_count = c.fragment_count();
  p.seeding_density_per_ml = c.seeding_density_per_ml();
  p.fragment_length = c.fragment_length();
  const auto& g = c.growth_curve();
  p.growth_curve = {g.amplitude(), g.width(), g.midpoint(), g.offset()};
  p.length_scale = c.length_scale();
  p.density_scale = density_scale_from_proto(c.density_scale());
  p.fibril_weight = c.fibril_weight();
  p.parent_weight = c.parent_weight();
  p.fibril_sign_follows_parent = c.fibril_sign_follows_parent();
  p.branch_rate = c.branch_rate();
  p.initial_branch_probability = c.initial_branch_probability();
  p.anastomosis_distance = c.anastomosis_distance();
  p.vessel_radius = c.vessel_radius();
  p.wall_stopped_tips_keep_stress = c.wall_stopped_tips_keep_stress();
  p.fibril_update = c.fibril_update() == v1::COMPOUNDING           ? FibrilUpdate::Compounding
                    : c.fibril_update() == v1::TOTAL_F_COMPOUNDING ? FibrilUpdate::TotalFCompounding
                                                                    : FibrilUpdate::TotalDeformation;
  for (int i = 0; i < 6; ++i) p.alignment_region[i] = c.alignment_region(i);
  p.alignment_bin_width_deg = c.alignment_bin_width_deg();
  p.anastomosis_deactivates_target_tip = c.anastomosis_deactivates_target_tip();
  p.construct_boundary_keeps_length = c.construct_boundary_keeps_length();
  p.anastomosis_to_segment_ends = c.anastomosis_to_segment_ends();
  p.fibril_sign_by_tip_end = c.fibril_sign_by_tip_end();
  p.branch_as_released_code = c.branch_as_released_code();
  p.initial_branch_or_draw = c.initial_branch_or_draw();
  p.boundary_segments_can_branch = c.boundary_segments_can_branch();
  p.mirror_realisation_xy = c.mirror_realisation_xy();
  p.threads = int(c.threads());
  return p;
}

std::map<std::string, BoundaryKind> boundary_from_proto(
    const google::protobuf::RepeatedPtrField<v1::BoundaryCondition>& list, const geometry::HexMesh& mesh) {
  protocol::check_boundary_conditions(list);
  std::map<std::string, BoundaryKind> kinds;
  for (const auto& bc : list) {
    if (!mesh.find_face_set(bc.face_set())) invalid("init.boundary: no face set '" + bc.face_set() + "' in the mesh");
    BoundaryKind k;
    switch (bc.kind()) {
      case v1::FREE: k = BoundaryKind::Construct; break;
      case v1::SYMMETRY:
      case v1::FIXED:
      case v1::DISPLACED: k = BoundaryKind::Mesh; break;
      default: invalid("init.boundary['" + bc.face_set() + "'].kind: FREE, SYMMETRY or FIXED");  // checked above
    }
    kinds.emplace(bc.face_set(), k);
  }
  return kinds;
}

Kinematics kinematics_from_proto(const v1::Kinematics& k) {
  return {to_vector(k.displacement_increment()), to_vector(k.displacement()), to_vector(k.deformation_gradient()),
          to_vector(k.jacobian())};
}

v1::GrowthStatistics statistics_to_proto(const GrowthStatistics& s) {
  v1::GrowthStatistics p;
  p.set_time(s.time);
  p.set_active_tips(s.active_tips);
  p.set_stress_sprouts(s.stress_sprouts);
  p.set_segments(s.segments);
  p.set_total_length(s.total_length);
  p.set_branch_points(s.branch_points);
  p.set_anastomoses(s.anastomoses);
  p.set_free_ends(s.free_ends);
  p.set_mean_phi(s.mean_phi);
  p.set_fragments(s.fragments);
  p.set_alignment_bin_width_deg(s.alignment_bin_width_deg);
  for (double h : s.alignment_histogram) p.add_alignment_histogram(h);
  return p;
}

namespace {
// float32 on the wire: the frame files store the network in single precision anyway.
void add_as_float(const std::vector<double>& from, google::protobuf::RepeatedField<float>& to) {
  to.Reserve(int(from.size()));
  for (double v : from) to.AddAlreadyReserved(float(v));
}
}  // namespace

v1::VesselNetwork network_to_proto(const NetworkArrays& n) {
  v1::VesselNetwork p;
  add_as_float(n.points, *p.mutable_points());
  p.mutable_segments()->Add(n.segments.begin(), n.segments.end());
  p.mutable_vessel_id()->Add(n.vessel_id.begin(), n.vessel_id.end());
  add_as_float(n.age, *p.mutable_age());
  add_as_float(n.angle_to_x_deg, *p.mutable_angle_to_x_deg());
  return p;
}

v1::Envelope GrowthService::handle(const v1::Envelope& request) {
  switch (request.body_case()) {
    case v1::Envelope::kInit: return init(request.init());
    case v1::Envelope::kGrowthStep: return growth_step(request);
    case v1::Envelope::kCheckpoint: return checkpoint();
    case v1::Envelope::kRestore: return restore(request.restore());
    case v1::Envelope::kShutdown: {
      v1::Envelope reply;
      reply.mutable_shutdown_reply();
      return reply;
    }
    default:
      throw ProtocolError(v1::UNEXPECTED_MESSAGE,
                          "angio-growth does not take '" + protocol::body_kind(request) + "' requests");
  }
}

GrowthModel& GrowthService::require_model() const {
  if (!model_) throw ProtocolError(v1::NOT_INITIALISED, "angio-growth: Init first");
  return *model_;
}

v1::Envelope GrowthService::init(const v1::Init& init) {
  // A valid Init is a new run (the last one's orchestrator may have died without a Shutdown); a
  // refused one changes nothing, so the session the host keeps goes on as it was.
  if (init.section_case() != v1::Init::kGrowth) invalid("init: needs the growth config section");
  geometry::HexMesh mesh = protocol::from_proto(init.mesh());
  const auto kinds = boundary_from_proto(init.boundary(), mesh);
  const GrowthParameters p = parameters_from_proto(init.growth());
  try {
    auto model = std::make_unique<GrowthModel>(std::move(mesh), kinds, p, init.seed());
    model->initialise();
    model_ = std::move(model);
  } catch (const std::invalid_argument& e) {
    invalid(std::string("init: ") + e.what());
  }
  v1::Envelope reply;
  auto* r = reply.mutable_init_reply();
  r->set_service_name("angio-growth");
  r->set_service_version(ANGIO_GROWTH_VERSION);
  r->set_backend("agent-based growth (angio3d rules, model.md §3)");
  for (const char* c : {"kinematics", "checkpoint", "network", "fibril_direction"}) r->add_capabilities(c);
  r->set_node_count(std::uint32_t(model_->mesh().node_count()));
  r->set_element_count(std::uint32_t(model_->mesh().element_count()));
  return reply;
}

v1::Envelope GrowthService::growth_step(const v1::Envelope& request) {
  GrowthModel& m = require_model();
  const v1::GrowthStep& step = request.growth_step();
  const double t0 = step.time_begin(), t1 = step.time_end();
  // Check the times before the kinematics change anything: a rejected request changes nothing.
  if (!std::isfinite(t0) || !std::isfinite(t1) || t1 < t0)
    invalid("growth_step: needs finite times with time_end >= time_begin");
  // The network's ages go out as float32: a time beyond this would become inf there (the message
  // fuzzer's 1e300-day steps), so it is refused here, where the request is at fault.
  constexpr double kLatestDay = 1e30;
  if (std::abs(t0) > kLatestDay || std::abs(t1) > kLatestDay)
    invalid("growth_step: times beyond 1e30 days cannot be represented in the network's ages");
  if (std::abs(t0 - m.time()) > 1e-9 * std::max(1.0, std::abs(m.time())))
    invalid("growth_step.time_begin: " + std::to_string(t0) + " is not the growth time " + std::to_string(m.time()));
  try {
    if (step.has_kinematics()) m.apply_kinematics(kinematics_from_proto(step.kinematics()));
    m.grow(t0, t1);
  } catch (const std::invalid_argument& e) {
    invalid(std::string("growth_step: ") + e.what());
  }
  last_step_ = request.step();
  v1::Envelope reply;
  auto* r = reply.mutable_growth_reply();
  for (const auto& s : m.sprouts()) {
    for (int d = 0; d < 3; ++d) r->mutable_sprouts()->add_positions(s.position(d));
    for (int d = 0; d < 3; ++d) r->mutable_sprouts()->add_directions(s.direction(d));
  }
  for (double v : m.phi()) r->add_phi(v);
  r->mutable_density()->Add(m.ecm().density().begin(), m.ecm().density().end());
  *r->mutable_statistics() = statistics_to_proto(m.statistics());
  if (step.include_network()) *r->mutable_network() = network_to_proto(m.network_arrays());
  if (step.include_fields())
    for (const auto& t : m.ecm().fibrils())
      for (int d = 0; d < 3; ++d) r->add_fibril_direction(t(d));
  // Checked as the orchestrator will check it: a φ or a length that is not a number is our failure.
  const std::string problem = protocol::growth_reply_problem(*r, m.mesh().node_count(), m.mesh().element_count());
  if (!problem.empty()) throw ProtocolError(v1::INTERNAL, "growth: the step produced invalid values: " + problem);
  return reply;
}

v1::Envelope GrowthService::checkpoint() const {
  const GrowthModel& m = require_model();
  v1::Envelope reply;
  reply.mutable_checkpoint_reply()->set_format(kCheckpointFormat);
  reply.mutable_checkpoint_reply()->set_state(m.checkpoint(last_step_));
  return reply;
}

v1::Envelope GrowthService::restore(const v1::Restore& restore) {
  GrowthModel& m = require_model();
  if (restore.format() != kCheckpointFormat)
    invalid("restore.format: '" + restore.format() + "', this service reads '" + kCheckpointFormat + "'");
  try {
    last_step_ = m.restore(restore.state());
  } catch (const std::invalid_argument& e) {
    invalid(std::string("restore.state: ") + e.what());
  }
  v1::Envelope reply;
  reply.mutable_restore_reply()->set_step(last_step_);
  return reply;
}

}  // namespace angio::growth
