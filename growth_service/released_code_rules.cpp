// The released 2015 AngioFE code's growth rules where they differ from model.md's decisions, each
// behind its own GrowthConfig option (messages.proto; docs/growth.md, "The released code's rules").
// They are members of GrowthModel kept apart so that the model's own rules stay readable.
#include <cmath>

#include "growth_service/growth_model.hpp"

namespace angio::growth {

namespace {
constexpr double kMinLength = 1e-9;  // µm, as in growth_model.cpp
}  // namespace

std::vector<std::uint8_t> adjacent_element_counts(const geometry::HexMesh& mesh) {
  std::vector<std::uint8_t> count(mesh.node_count(), 0);
  for (const auto& element : mesh.elements)
    for (auto node : element) ++count[node];
  return count;
}

double GrowthModel::step_length(std::uint32_t point) const {
  const auto& conn = mesh_.elements[net_.locations[point].element];
  return p_.length_scale * (p_.growth_curve(step_end_) - p_.growth_curve(step_begin_)) *
         scale(ecm_.density_at(conn, shape(point)));
}

void GrowthModel::orient_new_segments(std::uint32_t first, int sign) {
  for (std::uint32_t s = first; s < net_.segments.size(); ++s)
    net_.flags[s] = std::uint8_t(sign < 0 ? net_.flags[s] | kReversed : net_.flags[s] & ~kReversed);
}

// The code's BCdead: a segment cut at a wall, or continued in a free face, never branches.
void GrowthModel::mark_boundary_segment(std::int64_t s) {
  if (s >= 0 && !p_.boundary_segments_can_branch) net_.can_branch[std::size_t(s)] = 0;
}

// Eq. (3) as the 2015 code evaluates it: θ is the fibril at the parent's node 1 (also for a branch
// from node 0), u the weighted direction normalise(w_θ θ + w_p u_p) with u_p the parent's node 0 →
// node 1 vector, neither sign-aligned; the branch leaves node 1 along +u_b or node 0 along −u_b,
// at random, and its tip has that sign.
void GrowthModel::branch_as_released_code(std::uint32_t s) {
  const std::uint32_t n1 = net_.node1(s);
  const std::uint32_t n0 = net_.segments[s][0] == n1 ? net_.segments[s][1] : net_.segments[s][0];
  const Vec3 up = (net_.points[n1] - net_.points[n0]).normalized();
  const Vec3 theta = ecm_.fibril_at(mesh_.elements[net_.locations[n1].element], shape(n1));
  const Vec3 u = (p_.fibril_weight * theta + p_.parent_weight * up).normalized();
  const Vec3 ub = theta - 0.5 * u.dot(theta) * u;
  const int sign = rng_.uniform() < 0.5 ? 1 : -1;
  const std::uint32_t node = sign > 0 ? n1 : n0;
  const double length = step_length(node);
  if (!(ub.norm() > 0) || !up.allFinite() || !u.allFinite() || !(length > 0)) return;
  const std::uint32_t vessel = net_.vessel[s];
  const auto first = std::uint32_t(net_.segments.size());
  const Extension e = extend(node, double(sign) * length * ub.normalized(), vessel, 0, Vec3::Zero());
  orient_new_segments(first, sign);
  start_branch_tip(e, vessel);
}

// The code's fusion: the tip joins the nearest END NODE of a segment of another vessel that has
// not taken part in an anastomosis yet; the link, the tip's segment and the matched segment are
// flagged (no more branching, no longer targets); the tip stops, and so does a tip at the matched
// node (anastomosis_deactivates_target_tip).
void GrowthModel::anastomose_to_segment_end(std::uint32_t i) {
  const Tip tip = net_.tips[i];
  const Vec3 p = net_.points[tip.point];
  const auto hit = index_.closest_end(p, p_.anastomosis_distance, tip.vessel, view(), net_.flags, kAnastomosed);
  if (!hit) return;
  const std::uint32_t target = net_.segments[hit->segment][hit->end];
  for (std::uint32_t s : {hit->segment, tip.segment}) {
    net_.flags[s] |= kAnastomosed;
    net_.can_branch[s] = 0;
  }
  if (hit->distance > kMinLength) {
    const TraceResult tr = tracer_->trace(p, net_.locations[tip.point], net_.points[target]);
    const std::uint32_t link = add_segment(tip.point, target, tip.vessel, tr, hit->distance);
    net_.can_branch[link] = 0;
    net_.flags[link] |= kAnastomosed;
  }
  net_.tips[i].state = TipState::Anastomosed;
  const std::int32_t other = net_.tip_at_point[target];
  if (p_.anastomosis_deactivates_target_tip && other >= 0) net_.tips[other].state = TipState::Anastomosed;
  ++anastomoses_;
}

}  // namespace angio::growth
