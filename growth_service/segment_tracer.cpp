#include "growth_service/segment_tracer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace angio::growth {

using geometry::kHex8Corners;

namespace {
using FaceKey = std::array<std::uint32_t, 4>;

FaceKey element_face(const std::array<std::uint32_t, 8>& conn, int axis, int side) {
  FaceKey k{};
  int n = 0;
  for (int a = 0; a < 8; ++a)
    if (kHex8Corners[a][axis] == side) k[n++] = conn[a];
  std::sort(k.begin(), k.end());
  return k;
}
}  // namespace

std::vector<std::int8_t> classify_faces(const geometry::HexMesh& mesh,
                                        const std::map<std::string, BoundaryKind>& kinds,
                                        BoundaryKind unlisted) {
  std::map<FaceKey, int> count;
  for (const auto& conn : mesh.elements)
    for (int f = 0; f < 6; ++f) ++count[element_face(conn, f / 2, f % 2 ? 1 : -1)];
  std::map<FaceKey, BoundaryKind> listed;
  for (const auto& fs : mesh.face_sets) {
    const auto it = kinds.find(fs.name);
    if (it == kinds.end()) continue;
    for (auto q : fs.quads) {
      std::sort(q.begin(), q.end());
      listed[q] = it->second;
    }
  }
  std::vector<std::int8_t> out(6 * mesh.element_count(), -1);
  for (std::size_t e = 0; e < mesh.element_count(); ++e)
    for (int f = 0; f < 6; ++f) {
      const FaceKey k = element_face(mesh.elements[e], f / 2, f % 2 ? 1 : -1);
      if (count[k] > 1) continue;
      const auto it = listed.find(k);
      out[6 * e + f] = std::int8_t(it == listed.end() ? unlisted : it->second);
    }
  return out;
}

SegmentTracer::SegmentTracer(const geometry::PointLocator& locator, std::vector<std::int8_t> face_kinds)
    : locator_(&locator), face_kinds_(std::move(face_kinds)) {
  if (face_kinds_.size() != 6 * locator.mesh().element_count())
    throw std::invalid_argument("SegmentTracer: 6 face kinds per element");
}

bool SegmentTracer::inside(std::uint32_t e, const Vec3& x, bool strict, Vec3* xi, Vec3* guess, bool* solved) const {
  const auto r = locator_->natural_coordinates(e, x, guess ? *guess : Vec3::Zero());
  if (guess && r) *guess = *r;
  if (solved) *solved = r.has_value();
  // "Strict" still forgives rounding (1e-13): segments lying IN a boundary face stay inside.
  if (!r || !(strict ? r->cwiseAbs().maxCoeff() <= 1 + 1e-13 : locator_->contains(*r))) return false;
  if (xi) *xi = *r;
  return true;
}

TraceResult SegmentTracer::trace(const Vec3& p, const geometry::PointLocation& start, const Vec3& q) const {
  TraceResult r;
  const Vec3 v = q - p;
  const double len = v.norm();
  std::uint32_t e = start.element;
  double t = 0;
  int stalls = 0;
  auto finish_in = [&](std::uint32_t el, const Vec3& xi) {
    r.pieces.push_back({el, t, 1.0});
    r.end = {el, xi};
    return r;
  };
  Vec3 xi_at_t = start.xi;  // ξ in e of the point at t (where the segment entered e)
  // Each pass handles one element; a straight segment crosses few of them.
  for (int guard = 0; guard < 1000; ++guard) {
    Vec3 xi, guess = Vec3::Zero();  // guess: ξ of q in e, where the bisection's midpoints head
    bool q_solved = false;
    if (inside(e, q, true, &xi, &guess, &q_solved)) return finish_in(e, xi);
    // Bisect (strictly, so pieces end ON the faces) for the last parameter still inside e:
    // elements are convex enough for a straight segment to enter and leave each once.
    double lo = t, hi = 1;
    const double tol = len > 0 ? 1e-11 / len : 1;
    if (q_solved) narrow_bracket(e, p, v, xi_at_t, Vec3(guess), tol, lo, hi, guess);  // a copy: guess moves
    for (int it = 0; it < 200 && hi - lo > tol; ++it) {
      const double mid = 0.5 * (lo + hi);
      (inside(e, p + mid * v, true, nullptr, &guess) ? lo : hi) = mid;
    }
    // q on a face of e (within the tolerance): the segment ends here.
    if ((1 - lo) * len <= 1e-9 && inside(e, q, false, &xi)) return finish_in(e, xi);
    const auto next = locator_->locate(p + hi * v, -1, e);
    stalls = lo - t <= tol ? stalls + 1 : 0;
    if (next && stalls < 4) {
      r.pieces.push_back({e, t, lo});
      e = next->element;
      t = lo;
      xi_at_t = next->xi;
      continue;
    }
    if (inside(e, q, false, &xi)) return finish_in(e, xi);
    r.pieces.push_back({e, t, lo});
    refine_exit(p, v, e, lo, hi, r);
    r.pieces.back().t1 = r.t_exit;
    return r;
  }
  throw std::logic_error("SegmentTracer: segment crosses too many elements");
}

namespace {
// Where the line p + t v meets the bilinear face ξ_axis = side of the element with corners x:
// Newton in eta = (η1, η2, t), η the face's other two natural coordinates in axis order, from
// eta's value, at most `iterations` steps. True once a step is below 1e-15.
bool line_meets_face(const geometry::Hex8Coordinates& x, const Vec3& p, const Vec3& v, int axis, double side,
                     Vec3& eta, int iterations = 20) {
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  for (int it = 0; it < iterations; ++it) {
    Vec3 s;
    s(axis) = side, s(a1) = eta(0), s(a2) = eta(1);
    const Vec3 res = geometry::hex8_map(x, s) - (p + eta(2) * v);
    const geometry::Mat3 jac = geometry::hex8_jacobian(x, s);
    geometry::Mat3 m;
    m.col(0) = jac.col(a1), m.col(1) = jac.col(a2), m.col(2) = -v;
    const Vec3 step = m.partialPivLu().solve(res);
    if (!step.allFinite()) return false;
    eta -= step;
    if (step.cwiseAbs().maxCoeff() < 1e-15) return true;
  }
  return false;
}
}  // namespace

// The bisection's bracket [lo, hi] narrowed around an estimate of where the segment leaves e:
// where the straight line from ξ(p + t v) to ξ(q) in natural coordinates leaves [−1, 1]³ (exact
// for an affine element only), then where the segment meets that bilinear face. A bracket is
// kept only once checked (inside at its low end, outside at its high end), so the bisection
// ends, as before, on a parameter inside e within tol of one outside it; the wider bracket is
// tried if the narrow one misses, and the whole [t, 1] if both do. The ~37 halvings become 5 and
// two checks: over the LAC run's 412,910 bracketed crossings the narrow bracket held for 98.5 %,
// the wide one for 1.5 %, and 0.03 % fell back (docs/growth.md, "The bisection's bracket").
void SegmentTracer::narrow_bracket(std::uint32_t e, const Vec3& p, const Vec3& v, const Vec3& xi_at_t,
                                   const Vec3& xi_q, double tol, double& lo, double& hi, Vec3& guess) const {
  double exit = hi, side = 0;
  int axis = -1;
  for (int d = 0; d < 3; ++d) {
    const double delta = xi_q(d) - xi_at_t(d), bound = xi_q(d) > 1 ? 1.0 : -1.0;
    if (std::abs(xi_q(d)) <= 1 || delta * bound <= 0) continue;
    const double at = lo + (hi - lo) * (bound - xi_at_t(d)) / delta;
    if (at < exit) exit = at, axis = d, side = bound;
  }
  if (axis < 0 || !(exit > lo && exit < hi)) return;
  // A deformed element is not affine: the line meets its bilinear face a little elsewhere. Three
  // Newton steps from the affine estimate reach it to rounding (a step of 1e-15, refine_exit's
  // test, is below the rounding of positions ~1e4 µm, so it is not waited for).
  const Vec3 at = xi_at_t + (exit - lo) / (hi - lo) * (xi_q - xi_at_t);
  Vec3 eta(at((axis + 1) % 3), at((axis + 2) % 3), exit);
  line_meets_face(locator_->element_coordinates(e), p, v, axis, side, eta, 3);
  if (eta.allFinite() && eta(2) > lo && eta(2) < hi) exit = eta(2);
  for (double width : {30 * tol, 1e7 * tol}) {
    const double a = std::max(lo, exit - width), b = std::min(hi, exit + width);
    Vec3 g = guess;
    if (a > lo && !inside(e, p + a * v, true, nullptr, &g)) continue;
    if (b < hi && inside(e, p + b * v, true, nullptr, &g)) continue;
    lo = a, hi = b, guess = g;
    return;
  }
}

void SegmentTracer::refine_exit(const Vec3& p, const Vec3& v, std::uint32_t e, double lo, double hi,
                                TraceResult& r) const {
  const auto& x = locator_->element_coordinates(e);
  Vec3 xi = locator_->natural_coordinates(e, p + lo * v).value_or(Vec3::Zero());
  // The face crossed: the natural coordinate closest to ±1; prefer a face that is exterior.
  int axis = 0;
  double best = -1;
  for (int d = 0; d < 3; ++d) {
    const int f = 2 * d + (xi(d) > 0 ? 1 : 0);
    const double score = std::abs(xi(d)) + (face_kinds_[6 * e + f] >= 0 ? 1e-6 : 0);
    if (score > best) best = score, axis = d;
  }
  const double side = xi(axis) > 0 ? 1.0 : -1.0;
  const int face = 2 * axis + (side > 0 ? 1 : 0);
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  Vec3 eta(xi(a1), xi(a2), lo);
  const bool converged = line_meets_face(x, p, v, axis, side, eta);
  const double slack = 1e-6;
  if (converged && eta(2) >= lo - slack - 1e-6 && eta(2) <= hi + slack && std::abs(eta(0)) <= 1 + slack &&
      std::abs(eta(1)) <= 1 + slack) {
    xi(axis) = side, xi(a1) = eta(0), xi(a2) = eta(1);
    r.t_exit = std::clamp(eta(2), 0.0, 1.0);
  } else {
    xi(axis) = side;
    r.t_exit = lo;
  }
  r.exits = true;
  r.end = {e, xi};
  r.exit_point = geometry::hex8_map(x, xi);
  // The face normal is the gradient of ξ_axis: row `axis` of J⁻¹, pointing to increasing |ξ_axis|.
  const geometry::Mat3 jac = geometry::hex8_jacobian(x, xi);
  r.normal = (side * jac.inverse().row(axis).transpose()).normalized();
  const std::int8_t kind = face_kinds_[6 * e + face];
  // An interior face here means the walk slipped through an edge numerically: the safe reading
  // is a wall (never grow out of the gel).
  r.kind = kind >= 0 ? BoundaryKind(kind) : BoundaryKind::Mesh;
}

}  // namespace angio::growth
