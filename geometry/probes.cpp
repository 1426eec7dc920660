#include "geometry/probes.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "geometry/point_locator.hpp"

namespace angio::geometry {

namespace {

constexpr const char* kKindNames[] = {"displacement", "distance", "strain", "contraction"};

[[noreturn]] void refuse(const ProbeSpec& spec, const std::string& why) {
  throw ProbeError(spec.name, why);
}

std::string coordinates(const Vec3& x) {
  char s[96];
  std::snprintf(s, sizeof s, "(%g, %g, %g)", x(0), x(1), x(2));
  return s;
}

std::string where(const ProbePoint& p) { return p.set.empty() ? coordinates(p.position) : "set " + p.set; }

std::string meaning(const ProbeSpec& s, const Vec3& direction) {
  const std::string ab = " from " + where(s.a) + " to " + where(s.b);
  switch (s.kind) {
    case ProbeKind::Distance: return "current distance" + ab;
    case ProbeKind::Strain: return "strain" + ab + " along " + coordinates(direction) + ", > 0 when they part";
    case ProbeKind::Contraction: return "contraction" + ab + " along " + coordinates(direction) + ", > 0 when they approach";
    default: return "displacement of " + where(s.a);
  }
}

}  // namespace

const char* probe_kind_name(ProbeKind kind) { return kKindNames[static_cast<int>(kind)]; }

std::optional<ProbeKind> probe_kind_from_name(const std::string& name) {
  for (int k = 0; k < 4; ++k)
    if (name == kKindNames[k]) return static_cast<ProbeKind>(k);
  return std::nullopt;
}

std::vector<ProbeSpec> box_probes(const HexMesh& mesh) {
  Vec3 lo = mesh.nodes.at(0), hi = lo;
  for (const Vec3& x : mesh.nodes) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  std::vector<ProbeSpec> probes;
  for (int axis = 0; axis < 3; ++axis) {
    ProbeSpec p{std::string("e") + "xyz"[axis] + "xyz"[axis], ProbeKind::Contraction, {hi, ""}, {hi, ""}, {}};
    p.b.position(axis) = lo(axis);
    probes.push_back(p);
  }
  return probes;
}

std::array<double, 3> box_contraction(const HexMesh& mesh, const std::vector<double>& u) {
  const auto v = ProbeSet(mesh, box_probes(mesh)).evaluate(u);
  return {v[0], v[1], v[2]};
}

ProbeSet::ProbeSet(const HexMesh& mesh, std::vector<ProbeSpec> specs)
    : specs_(std::move(specs)), node_count_(mesh.node_count()) {
  std::set<std::string> names;
  for (const ProbeSpec& spec : specs_) {
    if (!names.insert(spec.name).second) refuse(spec, "the name is used twice");
    Located l;
    l.a = locate(mesh, spec, spec.a, l.xa);
    if (spec.kind == ProbeKind::Displacement) {
      for (const char* c : {"_ux", "_uy", "_uz"})
        columns_.push_back({spec.name + c, "µm", std::string(c + 1) + ": " + meaning(spec, Vec3::Zero())});
    } else {
      l.b = locate(mesh, spec, spec.b, l.xb);
      if (spec.kind != ProbeKind::Distance) {
        const Vec3 d = spec.direction.value_or(l.xb - l.xa);
        if (!d.allFinite() || !(d.norm() > 0)) refuse(spec, "the direction is zero (the two points coincide?)");
        l.direction = d / d.norm();
        l.length = (l.xb - l.xa).dot(l.direction);
        const double scale = std::max((l.xb - l.xa).norm(), 1e-300);
        if (!(std::abs(l.length) > 1e-9 * scale))
          refuse(spec, "its two points do not differ along the direction: the strain is undefined");
      }
      columns_.push_back({spec.name, spec.kind == ProbeKind::Distance ? "µm" : "1", meaning(spec, l.direction)});
    }
    located_.push_back(std::move(l));
  }
}

// A node within 1e-9 of the mesh size reads that node alone (a corner reads exactly its u).
ProbeSet::Weights ProbeSet::locate(const HexMesh& mesh, const ProbeSpec& spec, const ProbePoint& p, Vec3& x) const {
  if (!p.set.empty()) {
    const FaceSet* faces = mesh.find_face_set(p.set);
    const NodeSet* named = faces ? nullptr : mesh.find_node_set(p.set);
    const std::vector<std::uint32_t>* nodes = faces ? &faces->nodes : named ? &named->nodes : nullptr;
    if (!nodes || nodes->empty()) refuse(spec, "the mesh has no face set or node set '" + p.set + "'");
    Weights w;
    x = Vec3::Zero();
    for (auto n : *nodes) w.push_back({n, 1.0 / double(nodes->size())}), x += mesh.nodes[n];
    x /= double(nodes->size());
    return w;
  }
  if (!p.position.allFinite()) refuse(spec, "the point is not finite");
  x = p.position;
  Vec3 lo = mesh.nodes.at(0), hi = lo;
  for (const Vec3& y : mesh.nodes) lo = lo.cwiseMin(y), hi = hi.cwiseMax(y);
  const double snap = 1e-9 * (hi - lo).norm();
  std::uint32_t nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t n = 0; n < mesh.node_count(); ++n)
    if (double d = (mesh.nodes[n] - p.position).norm(); d < best) best = d, nearest = std::uint32_t(n);
  if (best <= snap) return {{nearest, 1.0}};
  const auto loc = PointLocator(mesh).locate(p.position);
  if (!loc) refuse(spec, "the point " + coordinates(p.position) + " is outside the mesh");
  const Hex8Shape shape = hex8_shape(loc->xi);
  Weights w;
  for (int c = 0; c < 8; ++c) w.push_back({mesh.elements[loc->element][c], shape(c)});
  return w;
}

Vec3 ProbeSet::displacement(const Weights& w, const std::vector<double>& u) const {
  if (w.size() == 1) return {u[3 * w[0].first], u[3 * w[0].first + 1], u[3 * w[0].first + 2]};
  Vec3 s = Vec3::Zero();
  for (const auto& [n, weight] : w) s += weight * Vec3(u[3 * n], u[3 * n + 1], u[3 * n + 2]);
  return s;
}

std::vector<double> ProbeSet::evaluate(const std::vector<double>& u) const {
  if (u.size() != 3 * node_count_)
    throw std::invalid_argument("probes: displacement has " + std::to_string(u.size()) + " values, the mesh " +
                                std::to_string(node_count_) + " nodes");
  std::vector<double> v;
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const Located& l = located_[i];
    const Vec3 ua = displacement(l.a, u);
    switch (specs_[i].kind) {
      case ProbeKind::Displacement: v.insert(v.end(), {ua(0), ua(1), ua(2)}); break;
      case ProbeKind::Distance: v.push_back(((l.xb + displacement(l.b, u)) - (l.xa + ua)).norm()); break;
      // + 0.0: an unmoved pair reads 0, not the −0 the sign flips would give.
      case ProbeKind::Strain: v.push_back((displacement(l.b, u) - ua).dot(l.direction) / l.length + 0.0); break;
      case ProbeKind::Contraction: v.push_back(-((displacement(l.b, u) - ua).dot(l.direction) / l.length) + 0.0); break;
    }
  }
  return v;
}

}  // namespace angio::geometry
