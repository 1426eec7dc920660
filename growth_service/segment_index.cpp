#include "growth_service/segment_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace angio::growth {

SegmentHit closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b, std::uint32_t id) {
  const Vec3 d = b - a;
  const double dd = d.squaredNorm();
  double s = dd > 0 ? (p - a).dot(d) / dd : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  const Vec3 c = a + s * d;
  return {id, (p - c).norm(), s, c};
}

SegmentIndex::SegmentIndex(const Vec3& lo, const Vec3& hi, double radius, std::size_t max_cells) {
  reset(lo, hi, radius, max_cells);
}

void SegmentIndex::reset(const Vec3& lo, const Vec3& hi, double radius, std::size_t max_cells) {
  if (!(radius > 0) || !lo.allFinite() || !hi.allFinite() || !((hi - lo).array() >= 0).all())
    throw std::invalid_argument("SegmentIndex: needs a box and a positive radius");
  // Cells of δ: a δ-query touches at most 3 cells per axis; measured faster than 2δ cells
  // (fewer candidates per query outweigh more entries per segment; docs/growth.md).
  double size = radius;
  const Vec3 extent = (hi - lo).cwiseMax(size);
  while ((extent / size).array().ceil().prod() > double(max_cells)) size *= 1.25;
  for (int d = 0; d < 3; ++d) {
    dims_[d] = std::max(1, int(std::ceil(extent(d) / size)));
    cell_(d) = size;
  }
  lo_ = lo;
  head_.assign(std::size_t(dims_[0]) * dims_[1] * dims_[2], -1);
  entries_.clear();
}

std::array<int, 3> SegmentIndex::cell_of(const Vec3& p) const {
  std::array<int, 3> c{};
  for (int d = 0; d < 3; ++d) {
    const double f = std::floor((p(d) - lo_(d)) / cell_(d));
    c[d] = int(std::clamp(f, 0.0, double(dims_[d] - 1)));
  }
  return c;
}

void SegmentIndex::insert(std::uint32_t segment, std::uint32_t vessel, const Vec3& a, const Vec3& b) {
  if (!a.allFinite() || !b.allFinite()) throw std::invalid_argument("SegmentIndex: non-finite segment");
  const auto lo = cell_of(a.cwiseMin(b)), hi = cell_of(a.cwiseMax(b));
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) {
        const std::size_t c = flat(i, j, k);
        entries_.push_back({head_[c], segment, vessel});
        head_[c] = std::int32_t(entries_.size() - 1);
      }
}

namespace {
// Squared distance from p to [a, b] and the clamped parameter: the one formula both the index and
// the brute-force reference use, so their answers agree bit for bit.
inline double distance2(const Vec3& p, const Vec3& a, const Vec3& b, double& param) {
  const Vec3 d = b - a;
  const double dd = d.squaredNorm();
  param = dd > 0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (p - (a + param * d)).squaredNorm();
}

struct Best {
  double d2 = std::numeric_limits<double>::infinity();
  std::uint32_t segment = 0;
  bool found = false;
  void consider(double d2_new, std::uint32_t s) {
    if (!found || d2_new < d2 || (d2_new == d2 && s < segment)) d2 = d2_new, segment = s, found = true;
  }
};

std::optional<SegmentHit> to_hit(const Best& best, const Vec3& p, const SegmentView& view) {
  if (!best.found) return std::nullopt;
  const auto& seg = (*view.segments)[best.segment];
  return closest_point_on_segment(p, (*view.points)[seg[0]], (*view.points)[seg[1]], best.segment);
}
}  // namespace

std::optional<SegmentHit> SegmentIndex::closest(const Vec3& p, double radius, std::uint32_t vessel,
                                                const SegmentView& view) const {
  if (!p.allFinite()) return std::nullopt;
  const auto lo = cell_of(p - Vec3::Constant(radius)), hi = cell_of(p + Vec3::Constant(radius));
  const double r2 = radius * radius;
  Best best;
  double param;
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i)
        for (std::int32_t n = head_[flat(i, j, k)]; n >= 0; n = entries_[n].next) {
          const Entry& en = entries_[n];
          if (en.vessel == vessel) continue;
          const auto& seg = (*view.segments)[en.segment];
          const double d2 = distance2(p, (*view.points)[seg[0]], (*view.points)[seg[1]], param);
          if (d2 <= r2) best.consider(d2, en.segment);
        }
  return to_hit(best, p, view);
}

std::optional<EndHit> SegmentIndex::closest_end(const Vec3& p, double radius, std::uint32_t vessel,
                                                const SegmentView& view, const std::vector<std::uint8_t>& flags,
                                                std::uint8_t excluded) const {
  if (!p.allFinite()) return std::nullopt;
  const auto lo = cell_of(p - Vec3::Constant(radius)), hi = cell_of(p + Vec3::Constant(radius));
  const double r2 = radius * radius;
  std::optional<EndHit> best;
  double best_d2 = 0;
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i)
        for (std::int32_t n = head_[flat(i, j, k)]; n >= 0; n = entries_[n].next) {
          const Entry& en = entries_[n];
          if (en.vessel == vessel || (flags[en.segment] & excluded)) continue;
          for (int end = 0; end < 2; ++end) {
            const double d2 = (p - (*view.points)[(*view.segments)[en.segment][end]]).squaredNorm();
            if (d2 > r2) continue;
            const bool better = !best || d2 < best_d2 ||
                                (d2 == best_d2 && (en.segment < best->segment ||
                                                   (en.segment == best->segment && end < best->end)));
            if (better) best = EndHit{en.segment, end, 0.0}, best_d2 = d2;
          }
        }
  if (best) best->distance = std::sqrt(best_d2);
  return best;
}

std::optional<SegmentHit> closest_brute_force(const Vec3& p, double radius, std::uint32_t vessel,
                                              const SegmentView& view) {
  const double r2 = radius * radius;
  Best best;
  double param;
  for (std::uint32_t s = 0; s < view.segments->size(); ++s) {
    if ((*view.vessel)[s] == vessel) continue;
    const auto& seg = (*view.segments)[s];
    const double d2 = distance2(p, (*view.points)[seg[0]], (*view.points)[seg[1]], param);
    if (d2 <= r2) best.consider(d2, s);
  }
  return to_hit(best, p, view);
}

}  // namespace angio::growth
