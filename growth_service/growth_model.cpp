#include "growth_service/growth_model.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>

#include "angiocosim/v1/checkpoint.pb.h"
#include "growth_service/alignment.hpp"
#include "protocol/checkpoint_blob.hpp"

namespace angio::growth {

namespace {
// Segments shorter than this are not worth storing (a tip sitting on a face growing into it).
constexpr double kMinLength = 1e-9;  // µm
constexpr int kMaxBoundaryDepth = 3;  // face, edge, corner

Vec3 swap_xy(const Vec3& v) { return {v(1), v(0), v(2)}; }

// image[j] = the node at node j's position with x and y swapped. Positions are matched on a grid
// of 1e-8 of the mesh's extent (and its neighbouring cells, so a point on a cell border is found):
// gmsh places a circle's nodes to about 2e-9 of its radius, so a disc's mirror nodes differ by that.
std::vector<std::uint32_t> xy_mirror_nodes(const geometry::HexMesh& mesh) {
  Vec3 lo = mesh.nodes.front(), hi = lo;
  for (const auto& x : mesh.nodes) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const double cell = 1e-8 * (hi - lo).maxCoeff();
  auto key = [&](const Vec3& x) {
    return std::array<long long, 3>{std::llround(x(0) / cell), std::llround(x(1) / cell), std::llround(x(2) / cell)};
  };
  std::map<std::array<long long, 3>, std::uint32_t> at;
  for (std::uint32_t j = 0; j < mesh.node_count(); ++j) at.emplace(key(mesh.nodes[j]), j);
  std::vector<std::uint32_t> image(mesh.node_count());
  for (std::uint32_t j = 0; j < mesh.node_count(); ++j) {
    const Vec3 m = swap_xy(mesh.nodes[j]);
    const auto k = key(m);
    std::int64_t found = -1;
    for (int d = 0; d < 27 && found < 0; ++d) {
      const auto it = at.find({k[0] + d % 3 - 1, k[1] + d / 3 % 3 - 1, k[2] + d / 9 - 1});
      if (it != at.end() && (mesh.nodes[it->second] - m).norm() <= 2 * cell) found = it->second;
    }
    if (found < 0)
      throw std::invalid_argument("growth.mirror_realisation_xy: the mesh is not the same under x <-> y (node " +
                                  std::to_string(j) + " has no mirror node)");
    image[j] = std::uint32_t(found);
  }
  return image;
}
}  // namespace

GrowthModel::GrowthModel(geometry::HexMesh mesh, const std::map<std::string, BoundaryKind>& boundary,
                         GrowthParameters parameters, std::uint64_t seed)
    : mesh_(std::move(mesh)), p_(parameters), rng_(seed) {
  geometry::validate(mesh_);
  for (const auto& [name, kind] : boundary) {
    (void)kind;
    if (!mesh_.find_face_set(name)) throw std::invalid_argument("growth boundary: no face set '" + name + "'");
  }
  u_.assign(3 * mesh_.node_count(), 0.0);
  locator_ = std::make_unique<geometry::PointLocator>(mesh_, u_);
  tracer_ = std::make_unique<SegmentTracer>(*locator_, classify_faces(mesh_, boundary));
  ecm_ = EcmField(mesh_.node_count(), p_.initial_density);
  recompute_geometry();
}

void GrowthModel::require_not_started(const char* what) const {
  if (steps_ > 0) throw std::invalid_argument(std::string(what) + ": only before the first growth step");
}

void GrowthModel::initialise() {
  seed_fibrils();
  if (!p_.mirror_realisation_xy) return seed_fragments();
  FragmentEnds ends = draw_fragments();
  ecm_.mirror_fibrils_xy(xy_mirror_nodes(mesh_));
  for (auto& [a, b] : ends) add_fragment(swap_xy(a), swap_xy(b));
}

void GrowthModel::seed_fibrils() {
  require_not_started("seed_fibrils");
  ecm_.seed_random_fibrils(rng_);
}

std::size_t GrowthModel::fragment_count_for_seeding() const {
  if (p_.fragment_count > 0) return p_.fragment_count;
  double v = 0;
  for (double ve : volume_) v += ve;
  return std::size_t(std::llround(p_.seeding_density_per_ml * v / 1e12));  // 1 ml = 1e12 µm³
}

void GrowthModel::seed_fragments() {
  require_not_started("seed_fragments");
  for (const auto& [a, b] : draw_fragments()) add_fragment(a, b);
}

GrowthModel::FragmentEnds GrowthModel::draw_fragments() {
  FragmentEnds ends;
  const std::size_t n = fragment_count_for_seeding();
  const Vec3 lo = locator_->lower(), hi = locator_->upper();
  const double half = 0.5 * p_.fragment_length;
  for (std::size_t f = 0; f < n; ++f) {
    // Rejection sampling: uniform in the gel, and the whole fragment inside it.
    for (int attempt = 0;; ++attempt) {
      if (attempt > 10000) throw std::invalid_argument("seed_fragments: fragments do not fit into the mesh");
      Vec3 x;
      for (int d = 0; d < 3; ++d) x(d) = lo(d) + rng_.uniform() * (hi(d) - lo(d));
      const auto loc = locator_->locate(x);
      if (!loc) continue;
      Vec3 theta = ecm_.fibril_at(mesh_.elements[loc->element], geometry::hex8_shape(loc->xi));
      if (theta.isZero()) theta = rng_.unit_vector();
      const Vec3 a = x - half * theta, b = x + half * theta;
      if (!locator_->locate(a, loc->element) || !locator_->locate(b, loc->element)) continue;
      ends.emplace_back(a, b);
      break;
    }
  }
  return ends;
}

void GrowthModel::add_fragment(const Vec3& a, const Vec3& b, bool both_tips) {
  require_not_started("add_fragment");
  if (net_.segments.size() != net_.fragments)
    throw std::invalid_argument("add_fragment: fragments come before any other segment");
  const auto la = locator_->locate(a);
  if (!la) throw std::invalid_argument("add_fragment: start point outside the mesh");
  const TraceResult tr = tracer_->trace(a, *la, b);
  if (tr.exits) throw std::invalid_argument("add_fragment: fragment leaves the mesh");
  const double len = (b - a).norm();
  if (!(len > kMinLength)) throw std::invalid_argument("add_fragment: fragment of zero length");
  const std::uint32_t vessel = net_.fragments;
  const std::uint32_t pa = add_point(a, *la), pb = add_point(b, tr.end);
  const std::uint32_t s = add_segment(pa, pb, vessel, tr, len);
  net_.birth[s] = time_;
  ++net_.fragments;
  if (both_tips) {
    net_.tip_at_point[pa] = std::int32_t(net_.tips.size());
    net_.tips.push_back({pa, s, vessel, TipState::Active});
  }
  net_.tip_at_point[pb] = std::int32_t(net_.tips.size());
  net_.tips.push_back({pb, s, vessel, TipState::Active});
}

std::uint32_t GrowthModel::add_point(const Vec3& x, const geometry::PointLocation& loc) {
  net_.points.push_back(x);
  net_.locations.push_back(loc);
  net_.tip_at_point.push_back(-1);
  return std::uint32_t(net_.points.size() - 1);
}

std::uint32_t GrowthModel::add_segment(std::uint32_t a, std::uint32_t b, std::uint32_t vessel,
                                       const TraceResult& tr, double length) {
  const auto s = std::uint32_t(net_.segments.size());
  net_.segments.push_back({a, b});
  net_.vessel.push_back(vessel);
  net_.birth.push_back(step_end_);
  net_.can_branch.push_back(1);
  net_.flags.push_back(0);
  for (const auto& piece : tr.pieces) element_length_[piece.element] += (piece.t1 - piece.t0) * length;
  if (p_.anastomosis_distance > 0) index_.insert(s, vessel, net_.points[a], net_.points[b]);
  return s;
}

geometry::Hex8Shape GrowthModel::shape(std::uint32_t point) const {
  return geometry::hex8_shape(net_.locations[point].xi);
}

// Grows v from point `from`, applying the domain boundaries (§2.5, Eqs. 4-6).
GrowthModel::Extension GrowthModel::extend(std::uint32_t from, const Vec3& v, std::uint32_t vessel, int depth,
                                           const Vec3& previous_normal) {
  Extension out{from};
  const double len = v.norm();
  if (!(len > kMinLength)) return out;
  const Vec3 p = net_.points[from];
  const Vec3 q = p + v;
  const TraceResult tr = tracer_->trace(p, net_.locations[from], q);
  if (!tr.exits) {
    out.point = add_point(q, tr.end);
    out.segment = add_segment(from, out.point, vessel, tr, len);
    if (depth > 0) mark_boundary_segment(out.segment);  // the continuation in a free face
    return out;
  }
  const double inside = tr.t_exit * len;  // Eq. (4): v = v_i + v_o
  if (inside > kMinLength) {
    out.point = add_point(tr.exit_point, tr.end);
    out.segment = add_segment(from, out.point, vessel, tr, len);
  }
  if (depth > 0 || tr.kind == BoundaryKind::Mesh) mark_boundary_segment(out.segment);
  if (tr.kind == BoundaryKind::Mesh) {
    out.stopped = true;
    return out;
  }
  if (depth >= kMaxBoundaryDepth) return out;
  const Vec3 vo = q - tr.exit_point;
  Vec3 parallel = vo - tr.normal.dot(vo) * tr.normal;  // Eq. (5)
  if (p_.construct_boundary_keeps_length && parallel.norm() > 0) parallel *= vo.norm() / parallel.norm();
  if (!(parallel.norm() > kMinLength)) return out;
  const std::uint32_t start = out.point;
  if (depth > 0 && inside <= kMinLength && tr.normal.dot(previous_normal) > 0.999) {
    // A curved (deformed) face: the tangent step left the same face again. Put the end onto the
    // face instead of projecting for ever.
    const auto& e = tr.end.element;
    auto xi = locator_->natural_coordinates(e, net_.points[start] + parallel);
    if (!xi) return out;
    const Vec3 clamped = xi->cwiseMax(-1.0).cwiseMin(1.0);
    const Vec3 target = locator_->position(e, clamped);
    const double l = (target - net_.points[start]).norm();
    if (!(l > kMinLength)) return out;
    const TraceResult onface = tracer_->trace(net_.points[start], net_.locations[start], target);
    out.point = add_point(target, {e, clamped});
    out.segment = add_segment(start, out.point, vessel, onface, l);
    mark_boundary_segment(out.segment);
    return out;
  }
  Extension rest = extend(start, parallel, vessel, depth + 1, tr.normal);
  if (rest.segment < 0) rest.segment = out.segment;
  return rest;
}

void GrowthModel::elongate(std::uint32_t i) {
  Tip& tip = net_.tips[i];
  const std::uint32_t x = tip.point;
  const auto& conn = mesh_.elements[net_.locations[x].element];
  const auto n = shape(x);
  const double length = p_.length_scale * (p_.growth_curve(step_end_) - p_.growth_curve(step_begin_)) *
                        scale(ecm_.density_at(conn, n));
  const Vec3 up = net_.direction(tip);
  Vec3 theta = ecm_.fibril_at(conn, n);
  const int sign = net_.sign(tip);
  if (p_.fibril_sign_by_tip_end && sign < 0) theta = -theta;  // the 2015 code grows −1 tips along −u
  if (p_.fibril_sign_follows_parent && theta.dot(up) < 0) theta = -theta;  // a fibril is an axis
  const Vec3 u = p_.fibril_weight * theta + p_.parent_weight * up;
  if (!(u.norm() > 0) || !(length > 0)) return;
  const auto first = std::uint32_t(net_.segments.size());
  const Extension e = extend(x, length * u.normalized(), tip.vessel, 0, Vec3::Zero());
  orient_new_segments(first, sign);
  Tip& t = net_.tips[i];
  if (e.segment >= 0) {
    net_.tip_at_point[t.point] = -1;
    t.point = e.point;
    t.segment = std::uint32_t(e.segment);
    net_.tip_at_point[t.point] = std::int32_t(i);
  }
  if (e.stopped) t.state = TipState::StoppedAtWall;
}

void GrowthModel::branch(std::uint32_t s) {
  if (p_.branch_as_released_code) return branch_as_released_code(s);
  const auto seg = net_.segments[s];
  // The branch point: either end, at random; the branch leaves the segment through that end.
  const bool at_b = rng_.uniform() < 0.5;
  const std::uint32_t node = at_b ? seg[1] : seg[0];
  const Vec3 out_dir = (net_.points[node] - net_.points[at_b ? seg[0] : seg[1]]).normalized();
  const auto& conn = mesh_.elements[net_.locations[node].element];
  const auto n = shape(node);
  Vec3 theta = ecm_.fibril_at(conn, n);
  if (theta.dot(out_dir) < 0) theta = -theta;
  const Vec3 ub = theta - 0.5 * out_dir.dot(theta) * out_dir;  // Eq. (3), (I - ½ v̂⊗v̂)·θ
  const double length = p_.length_scale * (p_.growth_curve(step_end_) - p_.growth_curve(step_begin_)) *
                        scale(ecm_.density_at(conn, n));
  if (!(ub.norm() > 0) || !out_dir.allFinite() || !(length > 0)) return;
  const std::uint32_t vessel = net_.vessel[s];
  start_branch_tip(extend(node, length * ub.normalized(), vessel, 0, Vec3::Zero()), vessel);
}

void GrowthModel::start_branch_tip(const Extension& e, std::uint32_t vessel) {
  if (e.segment < 0) return;
  const auto t = std::uint32_t(net_.tips.size());
  net_.tips.push_back({e.point, std::uint32_t(e.segment), vessel,
                       e.stopped ? TipState::StoppedAtWall : TipState::Active});
  net_.tip_at_point[e.point] = std::int32_t(t);
  ++branch_events_;
}

std::uint32_t GrowthModel::split(std::uint32_t s, const SegmentHit& hit) {
  const auto [a, b] = net_.segments[s];
  auto loc = locator_->locate(hit.point, net_.locations[a].element);
  if (!loc) {
    const auto xi = locator_->natural_coordinates(net_.locations[a].element, hit.point);
    loc = geometry::PointLocation{net_.locations[a].element, xi.value_or(net_.locations[a].xi)};
  }
  const std::uint32_t c = add_point(hit.point, *loc);
  // a -> c keeps the id; c -> b is new. The parts are collinear: element lengths are unchanged.
  net_.segments[s] = {a, c};
  const auto s2 = std::uint32_t(net_.segments.size());
  net_.segments.push_back({c, b});
  net_.vessel.push_back(net_.vessel[s]);
  net_.birth.push_back(net_.birth[s]);
  net_.can_branch.push_back(net_.can_branch[s]);
  net_.flags.push_back(net_.flags[s]);
  index_.insert(s2, net_.vessel[s2], net_.points[c], net_.points[b]);
  const std::int32_t tb = net_.tip_at_point[b];
  if (tb >= 0 && net_.tips[tb].segment == s) net_.tips[tb].segment = s2;
  return c;
}

void GrowthModel::anastomose(std::uint32_t i) {
  if (p_.anastomosis_to_segment_ends) return anastomose_to_segment_end(i);
  const Tip tip = net_.tips[i];
  const Vec3 p = net_.points[tip.point];
  const auto hit = index_.closest(p, p_.anastomosis_distance, tip.vessel, view());
  if (!hit) return;
  const std::uint32_t s = hit->segment;
  const auto [a, b] = net_.segments[s];
  // Tips of the target that grow from this very segment are "involved" (model.md §3).
  std::vector<std::int32_t> involved;
  for (std::uint32_t end : {a, b}) {
    const std::int32_t t = net_.tip_at_point[end];
    if (t >= 0 && net_.tips[t].segment == s && net_.tips[t].state == TipState::Active) involved.push_back(t);
  }
  std::uint32_t target;
  if (hit->parameter <= 1e-12) target = a;
  else if (hit->parameter >= 1 - 1e-12) target = b;
  else target = split(s, *hit);
  net_.can_branch[s] = 0;
  if (target != a && target != b) net_.can_branch.back() = 0;
  net_.can_branch[tip.segment] = 0;
  if (hit->distance > kMinLength) {
    const TraceResult tr = tracer_->trace(p, net_.locations[tip.point], net_.points[target]);
    const std::uint32_t link = add_segment(tip.point, target, tip.vessel, tr, hit->distance);
    net_.can_branch[link] = 0;
  }
  net_.tips[i].state = TipState::Anastomosed;
  if (p_.anastomosis_deactivates_target_tip)
    for (auto t : involved) net_.tips[t].state = TipState::Anastomosed;
  ++anastomoses_;
}

void GrowthModel::grow(double t_begin, double t_end) {
  if (!std::isfinite(t_begin) || !std::isfinite(t_end) || t_end < t_begin)
    throw std::invalid_argument("grow: needs finite times with time_end >= time_begin");
  if (std::abs(t_begin - time_) > 1e-9 * std::max(1.0, std::abs(time_)))
    throw std::invalid_argument("grow: time_begin " + std::to_string(t_begin) + " is not the model time " +
                                std::to_string(time_));
  if (t_end == t_begin) return;
  step_begin_ = time_;
  step_end_ = t_end;
  const double dt = t_end - time_;
  const auto segments_at_start = std::uint32_t(net_.segments.size());
  const auto tips_at_start = std::uint32_t(net_.tips.size());

  // 1. Elongation of every tip active at the start of the step.
  for (std::uint32_t i = 0; i < tips_at_start; ++i)
    if (net_.tips[i].state == TipState::Active) elongate(i);

  // 2. Branching of the segments that existed at the start (P = s_ρ(ρ_mid) b0 dt/t), plus the
  // initial fragments' one-off branching on step 1. The density scale is only evaluated when the
  // draw could succeed at the largest s_ρ (f is decreasing in ρ >= 0): an exact shortcut.
  const double rate = p_.branch_rate * dt / t_end;
  const double s_max = std::max(1.0, scale(0.0));
  for (std::uint32_t s = 0; s < segments_at_start; ++s) {
    if (!net_.can_branch[s]) continue;
    bool branched = false;
    const double draw = rng_.uniform();
    if (draw < s_max * rate) {
      const auto [a, b] = net_.segments[s];
      const Vec3 mid = 0.5 * (net_.points[a] + net_.points[b]);
      const auto loc = locator_->locate(mid, net_.locations[a].element);
      const double rho = loc ? ecm_.density_at(mesh_.elements[loc->element], geometry::hex8_shape(loc->xi))
                             : ecm_.density_at(mesh_.elements[net_.locations[a].element], shape(a));
      if (draw < scale(rho) * rate) {
        branch(s);
        branched = true;
      }
    }
    // The 2015 code tests "draw OR initial flag": one branch at most (initial_branch_or_draw).
    if (steps_ == 0 && s < net_.fragments && rng_.uniform() < p_.initial_branch_probability &&
        !(p_.initial_branch_or_draw && branched))
      branch(s);
  }

  // 3. Anastomosis of the tips still active, in tip order.
  if (p_.anastomosis_distance > 0)
    for (std::uint32_t i = 0; i < net_.tips.size(); ++i)
      if (net_.tips[i].state == TipState::Active) anastomose(i);

  time_ = t_end;
  ++steps_;
}

namespace {

// Δu convects the vessels and u is the new total: they must tell the same story, u = u_prev + Δu,
// up to the roundoff of summing a step's solves (relative 1e-9 of the largest displacement).
void check_increment_agrees(const std::vector<double>& du, const std::vector<double>& u,
                            const std::vector<double>& u_prev) {
  if (du.empty() || u.empty()) return;
  double scale = 0;
  for (std::size_t i = 0; i < u.size(); ++i) scale = std::max({scale, std::abs(u[i]), std::abs(u_prev[i]), std::abs(du[i])});
  const double tolerance = 1e-9 * scale;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double gap = u_prev[i] + du[i] - u[i];
    if (std::abs(gap) <= tolerance) continue;
    char why[160];
    std::snprintf(why, sizeof why, " (previous u + Δu − u = %.3g µm, beyond %.3g)", gap, tolerance);
    throw std::invalid_argument("kinematics.displacement_increment: disagrees with the displacement at node " +
                                std::to_string(i / 3) + why);
  }
}

}  // namespace

void GrowthModel::apply_kinematics(const Kinematics& k) {
  const std::size_t nn = mesh_.node_count();
  auto check = [&](const std::vector<double>& f, std::size_t per, const char* name) {
    if (!f.empty() && f.size() != per * nn)
      throw std::invalid_argument(std::string("kinematics.") + name + ": needs " + std::to_string(per) +
                                  " values per node (" + std::to_string(per * nn) + "), got " +
                                  std::to_string(f.size()));
    for (double v : f)
      if (!std::isfinite(v)) throw std::invalid_argument(std::string("kinematics.") + name + ": not finite");
  };
  check(k.displacement_increment, 3, "displacement_increment");
  check(k.displacement, 3, "displacement");
  check(k.deformation_gradient, 9, "deformation_gradient");
  check(k.jacobian, 1, "jacobian");
  if (!k.jacobian.empty() && k.deformation_gradient.empty())
    throw std::invalid_argument("kinematics.jacobian: given without deformation_gradient");
  check_increment_agrees(k.displacement_increment, k.displacement, u_);
  std::vector<double> du = k.displacement_increment;
  if (du.empty() && !k.displacement.empty()) {
    du.resize(3 * nn);
    for (std::size_t i = 0; i < du.size(); ++i) du[i] = k.displacement[i] - u_[i];
  }
  std::vector<double> jac = k.jacobian;
  if (jac.empty() && !k.deformation_gradient.empty()) {
    jac.resize(nn);
    for (std::size_t j = 0; j < nn; ++j)
      jac[j] = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&k.deformation_gradient[9 * j])
                   .determinant();
  }
  EcmField ecm = ecm_;
  if (!k.deformation_gradient.empty())
    ecm.deform(k.deformation_gradient, jac, p_.fibril_update,
               p_.fibril_update == FibrilUpdate::TotalFCompounding ? adjacent_element_counts(mesh_)
                                                                  : std::vector<std::uint8_t>{});
  std::vector<double> u = u_;
  if (!k.displacement.empty()) u = k.displacement;
  else if (!du.empty()) for (std::size_t i = 0; i < u.size(); ++i) u[i] += du[i];
  // Validate the new configuration before anything changes.
  for (std::size_t e = 0; e < mesh_.element_count(); ++e)
    if (!(geometry::hex8_volume(mesh_.element_coordinates(e, u)) > 0))
      throw std::invalid_argument("kinematics: element " + std::to_string(e) + " is inverted (volume <= 0)");
  ecm_ = std::move(ecm);
  if (!du.empty()) {
    // Eq. (21): x <- x + Σ N_j(x) Δu_j. A point keeps its element and ξ: it moves with the matrix.
    const auto points = std::int64_t(net_.points.size());
#pragma omp parallel for schedule(static) num_threads(thread_count())
    for (std::int64_t i = 0; i < points; ++i) {
      const auto& loc = net_.locations[std::size_t(i)];
      const auto n = geometry::hex8_shape(loc.xi);
      const auto& conn = mesh_.elements[loc.element];
      for (int a = 0; a < 8; ++a)
        for (int d = 0; d < 3; ++d) net_.points[std::size_t(i)](d) += n(a) * du[3 * conn[a] + d];
    }
  }
  u_ = std::move(u);
  locator_->update(u_);
  recompute_geometry();
}

void GrowthModel::recompute_geometry() {
  volume_.resize(mesh_.element_count());
  for (std::size_t e = 0; e < mesh_.element_count(); ++e) volume_[e] = geometry::hex8_volume(locator_->element_coordinates(std::uint32_t(e)));
  element_length_.assign(mesh_.element_count(), 0.0);
  // Segments are short against an element (tens of µm against hundreds), so most have both ends
  // in one element and lie in it whole: its length needs no trace. Points keep their element and
  // ξ under convection (Eq. 21), so this holds on the deformed mesh too. The others are traced
  // in parallel (the tracer is const), then every length is summed in segment order, so the sums
  // are the same bits on any number of threads.
  std::vector<std::uint32_t> crossing;
  for (std::uint32_t s = 0; s < net_.segments.size(); ++s)
    if (!within_one_element(s) && net_.length(s) > 0) crossing.push_back(s);  // the cheap test first
  std::vector<TraceResult> traces(crossing.size());
  const auto traced = std::int64_t(crossing.size());
#pragma omp parallel for schedule(dynamic, 64) num_threads(thread_count())
  for (std::int64_t i = 0; i < traced; ++i) {
    const auto [a, b] = net_.segments[crossing[std::size_t(i)]];
    traces[std::size_t(i)] = tracer_->trace(net_.points[a], net_.locations[a], net_.points[b]);
  }
  std::size_t next = 0;
  for (std::uint32_t s = 0; s < net_.segments.size(); ++s) {
    const double len = net_.length(s);
    if (!(len > 0)) continue;
    if (next < crossing.size() && crossing[next] == s) {
      for (const auto& piece : traces[next++].pieces) element_length_[piece.element] += (piece.t1 - piece.t0) * len;
    } else {
      element_length_[net_.locations[net_.segments[s][0]].element] += len;
    }
  }
  rebuild_index();
}

bool GrowthModel::within_one_element(std::uint32_t s) const {
  const auto& la = net_.locations[net_.segments[s][0]];
  const auto& lb = net_.locations[net_.segments[s][1]];
  return la.element == lb.element && la.xi.cwiseAbs().maxCoeff() < 1 - 1e-9 && lb.xi.cwiseAbs().maxCoeff() < 1 - 1e-9;
}

int GrowthModel::thread_count() const { return p_.threads > 0 ? p_.threads : omp_get_num_procs(); }

void GrowthModel::rebuild_index() {
  if (!(p_.anastomosis_distance > 0)) return;
  const Vec3 margin = Vec3::Constant(p_.anastomosis_distance);
  index_.reset(locator_->lower() - margin, locator_->upper() + margin, p_.anastomosis_distance);
  for (std::uint32_t s = 0; s < net_.segments.size(); ++s)
    index_.insert(s, net_.vessel[s], net_.points[net_.segments[s][0]], net_.points[net_.segments[s][1]]);
}

std::vector<double> GrowthModel::phi() const {
  std::vector<double> phi(mesh_.element_count());
  const double area = std::numbers::pi * p_.vessel_radius * p_.vessel_radius;
  for (std::size_t e = 0; e < phi.size(); ++e) phi[e] = area * element_length_[e] / volume_[e];
  return phi;
}

std::vector<Sprout> GrowthModel::sprouts() const {
  std::vector<Sprout> out;
  for (const auto& t : net_.tips)
    if (t.state == TipState::Active || (t.state == TipState::StoppedAtWall && p_.wall_stopped_tips_keep_stress))
      out.push_back({net_.points[t.point], net_.direction(t)});
  return out;
}

std::vector<double> GrowthModel::alignment_histogram() const {
  const auto& r = p_.alignment_region;
  return growth::alignment_histogram(net_.points, net_.segments, Vec3(r[0], r[1], r[2]), Vec3(r[3], r[4], r[5]),
                                     p_.alignment_bin_width_deg);
}

GrowthStatistics GrowthModel::statistics() const {
  GrowthStatistics s;
  s.time = time_;
  for (const auto& t : net_.tips) {
    if (t.state == TipState::Active) ++s.active_tips;
  }
  s.stress_sprouts = std::uint32_t(sprouts().size());
  s.segments = std::uint32_t(net_.segments.size());
  std::vector<std::uint32_t> degree(net_.points.size(), 0);
  for (std::uint32_t k = 0; k < net_.segments.size(); ++k) {
    s.total_length += net_.length(k);
    ++degree[net_.segments[k][0]];
    ++degree[net_.segments[k][1]];
  }
  for (auto d : degree) s.free_ends += d == 1;
  s.branch_points = branch_events_;
  s.anastomoses = anastomoses_;
  double vessel = 0, gel = 0;
  const double area = std::numbers::pi * p_.vessel_radius * p_.vessel_radius;
  for (std::size_t e = 0; e < volume_.size(); ++e) {
    vessel += area * element_length_[e];
    gel += volume_[e];
  }
  s.mean_phi = vessel / gel;
  s.fragments = net_.fragments;
  s.alignment_bin_width_deg = p_.alignment_bin_width_deg;
  s.alignment_histogram = alignment_histogram();
  return s;
}

NetworkArrays GrowthModel::network_arrays() const {
  NetworkArrays n;
  n.points.reserve(3 * net_.points.size());
  for (const auto& x : net_.points) n.points.insert(n.points.end(), {x(0), x(1), x(2)});
  for (std::uint32_t s = 0; s < net_.segments.size(); ++s) {
    const auto [a, b] = net_.segments[s];
    n.segments.insert(n.segments.end(), {a, b});
    n.vessel_id.push_back(net_.vessel[s]);
    n.age.push_back(time_ - net_.birth[s]);
    n.angle_to_x_deg.push_back(angle_to_x_deg(net_.points[b] - net_.points[a]));
  }
  return n;
}

// Checkpoints: a GrowthState sealed in a CheckpointBlob (checkpoint.proto; docs/growth.md).
// Everything that influences later steps is stored bit for bit; the locator, tracer and
// anastomosis index are rebuilt (their answers do not depend on their construction history).
namespace {

namespace v1 = ::angiocosim::v1;
constexpr checkpoint::Format kFormat{"angio-growth", kCheckpointVersion};

[[noreturn]] void refuse(const std::string& reason) { throw std::invalid_argument("restore: " + reason); }

template <class Field>
void require_count(const Field& f, std::size_t n, const char* name) {
  if (std::size_t(f.size()) != n)
    refuse(std::string(name) + ": " + std::to_string(f.size()) + " values, expected " + std::to_string(n));
}

void save_network(const VesselNetwork& net, v1::GrowthState& s) {
  s.set_fragments(net.fragments);
  for (std::size_t i = 0; i < net.points.size(); ++i) {
    for (int d = 0; d < 3; ++d) s.add_point_position(net.points[i](d));
    s.add_point_element(net.locations[i].element);
    for (int d = 0; d < 3; ++d) s.add_point_xi(net.locations[i].xi(d));
    s.add_tip_at_point(net.tip_at_point[i]);
  }
  for (std::size_t k = 0; k < net.segments.size(); ++k) {
    s.add_segment_points(net.segments[k][0]);
    s.add_segment_points(net.segments[k][1]);
    s.add_segment_vessel(net.vessel[k]);
    s.add_segment_birth(net.birth[k]);
    s.add_segment_can_branch(net.can_branch[k]);
    s.add_segment_flags(net.flags[k]);
  }
  for (const auto& t : net.tips) {
    s.add_tip_point(t.point);
    s.add_tip_segment(t.segment);
    s.add_tip_vessel(t.vessel);
    s.add_tip_state(std::uint32_t(t.state));
  }
}

void load_points(const v1::GrowthState& s, std::size_t elements, VesselNetwork& net) {
  const std::size_t np = std::size_t(s.point_element_size());
  require_count(s.point_position(), 3 * np, "point_position");
  require_count(s.point_xi(), 3 * np, "point_xi");
  require_count(s.tip_at_point(), np, "tip_at_point");
  checkpoint::require_finite(s.point_position(), "point_position");
  checkpoint::require_finite(s.point_xi(), "point_xi");
  for (std::size_t i = 0; i < np; ++i) {
    geometry::PointLocation loc;
    loc.element = s.point_element(int(i));
    if (loc.element >= elements) refuse("point in a missing element");
    loc.xi = Vec3(s.point_xi(int(3 * i)), s.point_xi(int(3 * i + 1)), s.point_xi(int(3 * i + 2)));
    net.points.push_back(Vec3(s.point_position(int(3 * i)), s.point_position(int(3 * i + 1)),
                              s.point_position(int(3 * i + 2))));
    net.locations.push_back(loc);
    net.tip_at_point.push_back(s.tip_at_point(int(i)));
  }
}

void load_segments(const v1::GrowthState& s, VesselNetwork& net) {
  const std::size_t ns = std::size_t(s.segment_vessel_size()), np = net.points.size();
  require_count(s.segment_points(), 2 * ns, "segment_points");
  require_count(s.segment_birth(), ns, "segment_birth");
  require_count(s.segment_can_branch(), ns, "segment_can_branch");
  if (s.segment_flags_size() > 0) require_count(s.segment_flags(), ns, "segment_flags");
  checkpoint::require_finite(s.segment_birth(), "segment_birth");
  for (std::size_t k = 0; k < ns; ++k) {
    const std::uint32_t a = s.segment_points(int(2 * k)), b = s.segment_points(int(2 * k + 1));
    if (a >= np || b >= np) refuse("segment refers to a missing point");
    net.segments.push_back({a, b});
    net.vessel.push_back(s.segment_vessel(int(k)));
    net.birth.push_back(s.segment_birth(int(k)));
    net.can_branch.push_back(std::uint8_t(s.segment_can_branch(int(k))));
    net.flags.push_back(s.segment_flags_size() > 0 ? std::uint8_t(s.segment_flags(int(k))) : std::uint8_t(0));
  }
}

void load_tips(const v1::GrowthState& s, VesselNetwork& net) {
  const std::size_t nt = std::size_t(s.tip_point_size());
  require_count(s.tip_segment(), nt, "tip_segment");
  require_count(s.tip_vessel(), nt, "tip_vessel");
  require_count(s.tip_state(), nt, "tip_state");
  for (std::size_t i = 0; i < nt; ++i) {
    Tip t;
    t.point = s.tip_point(int(i));
    t.segment = s.tip_segment(int(i));
    t.vessel = s.tip_vessel(int(i));
    const std::uint32_t state = s.tip_state(int(i));
    if (t.point >= net.points.size() || t.segment >= net.segments.size() || state > 2) refuse("corrupt tip");
    t.state = TipState(state);
    net.tips.push_back(t);
  }
  for (auto t : net.tip_at_point)
    if (t < -1 || t >= std::int64_t(nt)) refuse("corrupt tip map");
}

VesselNetwork load_network(const v1::GrowthState& s, std::size_t elements) {
  VesselNetwork net;
  net.fragments = s.fragments();
  load_points(s, elements, net);
  load_segments(s, net);
  load_tips(s, net);
  return net;
}

}  // namespace

std::string GrowthModel::checkpoint(std::uint32_t step) const {
  v1::GrowthState s;
  s.set_step(step);
  s.set_node_count(mesh_.node_count());
  s.set_element_count(mesh_.element_count());
  s.set_time(time_);
  s.set_steps(steps_);
  s.set_branch_events(branch_events_);
  s.set_anastomoses(anastomoses_);
  s.set_random_state(rng_.state());
  s.mutable_displacement()->Add(u_.begin(), u_.end());
  const std::vector<double> ecm = ecm_.serialize();
  s.mutable_ecm()->Add(ecm.begin(), ecm.end());
  s.mutable_element_length()->Add(element_length_.begin(), element_length_.end());
  save_network(net_, s);
  return checkpoint::seal(s, kFormat);
}

std::uint32_t GrowthModel::restore(const std::string& bytes) {
  v1::GrowthState s;
  checkpoint::open(bytes, kFormat, s);
  if (s.node_count() != mesh_.node_count() || s.element_count() != mesh_.element_count())
    refuse("checkpoint belongs to another mesh");
  checkpoint::require_finite(s.time(), "time");
  Random rng;
  rng.set_state(s.random_state());
  require_count(s.displacement(), u_.size(), "displacement");
  checkpoint::require_finite(s.displacement(), "displacement");
  checkpoint::require_finite(s.ecm(), "ecm");
  EcmField ecm(mesh_.node_count(), p_.initial_density);
  ecm.deserialize(std::vector<double>(s.ecm().begin(), s.ecm().end()));
  require_count(s.element_length(), mesh_.element_count(), "element_length");
  checkpoint::require_finite(s.element_length(), "element_length");
  VesselNetwork net = load_network(s, mesh_.element_count());
  // Everything parsed: commit.
  time_ = s.time();
  steps_ = s.steps();
  branch_events_ = s.branch_events();
  anastomoses_ = s.anastomoses();
  rng_ = rng;
  u_.assign(s.displacement().begin(), s.displacement().end());
  ecm_ = std::move(ecm);
  net_ = std::move(net);
  locator_->update(u_);
  volume_.resize(mesh_.element_count());
  for (std::size_t e = 0; e < mesh_.element_count(); ++e) volume_[e] = geometry::hex8_volume(locator_->element_coordinates(std::uint32_t(e)));
  element_length_.assign(s.element_length().begin(), s.element_length().end());
  rebuild_index();
  return s.step();
}

}  // namespace angio::growth
