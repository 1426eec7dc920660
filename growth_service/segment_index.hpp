#pragma once
// Anastomosis search (model.md §3): the segment of ANOTHER vessel closest to a tip, within δ.
// A uniform grid (a spatial hash with a dense table) over a box, cells of size >= δ; a segment is
// listed in every cell its bounding box touches, a query visits the cells of the tip's δ-box.
// Points and segments outside the box are clamped into the border cells, which keeps the search
// exact (clamping is monotone), only slower out there.
//
// Call order: construct (box, δ), insert() every segment, closest() any number of times;
// insert() again for new segments (a shortened segment may stay listed under its old cells:
// candidates are always checked exactly). Rebuild after the network moves.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "geometry/hex8.hpp"

namespace angio::growth {

using geometry::Vec3;

struct SegmentHit {
  std::uint32_t segment;
  double distance;
  double parameter;  // closest point = a + parameter (b - a), parameter in [0, 1]
  Vec3 point;
};

// Closest point of segment [a, b] to p (a degenerate segment gives a).
SegmentHit closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b, std::uint32_t id);

// The 2015 code's node-to-node fusion: the closest END NODE (within radius) of a segment of
// another vessel whose flag has none of the bits `excluded`; ties go to the lowest segment id, then
// to end 0.
struct EndHit {
  std::uint32_t segment;
  int end;  // 0 or 1: segments[segment][end]
  double distance;
};

// The plain arrays the queries read (the network's own storage).
struct SegmentView {
  const std::vector<Vec3>* points;
  const std::vector<std::array<std::uint32_t, 2>>* segments;
  const std::vector<std::uint32_t>* vessel;
};

class SegmentIndex {
 public:
  SegmentIndex() = default;
  SegmentIndex(const Vec3& lo, const Vec3& hi, double radius, std::size_t max_cells = std::size_t(1) << 22);
  // Empties the index for a new box, as a fresh SegmentIndex(lo, hi, radius) would be, keeping
  // the buffers (a rebuild after every kinematics would otherwise reallocate tens of MB).
  void reset(const Vec3& lo, const Vec3& hi, double radius, std::size_t max_cells = std::size_t(1) << 22);

  // `vessel` is stored with the entry: the tip's own vessel, always nearby, is skipped without
  // touching the segment's points.
  void insert(std::uint32_t segment, std::uint32_t vessel, const Vec3& a, const Vec3& b);
  // The closest segment whose vessel differs from `vessel`, with distance <= radius; ties go to
  // the lowest segment id, so the answer does not depend on insertion order.
  std::optional<SegmentHit> closest(const Vec3& p, double radius, std::uint32_t vessel, const SegmentView& view) const;
  std::optional<EndHit> closest_end(const Vec3& p, double radius, std::uint32_t vessel, const SegmentView& view,
                                    const std::vector<std::uint8_t>& flags, std::uint8_t excluded) const;
  std::size_t entries() const { return entries_.size(); }

 private:
  std::array<int, 3> cell_of(const Vec3& p) const;
  std::size_t flat(int i, int j, int k) const { return std::size_t(i) + dims_[0] * (std::size_t(j) + dims_[1] * k); }

  Vec3 lo_ = Vec3::Zero(), cell_ = Vec3::Ones();
  std::array<int, 3> dims_{1, 1, 1};
  struct Entry {
    std::int32_t next;  // next entry in the same cell, -1 at the end
    std::uint32_t segment;
    std::uint32_t vessel;
  };
  std::vector<std::int32_t> head_{-1};  // first entry of each cell (-1: empty)
  std::vector<Entry> entries_;
};

// The all-pairs reference of closest(), for tests only: O(segments) per query.
std::optional<SegmentHit> closest_brute_force(const Vec3& p, double radius, std::uint32_t vessel,
                                              const SegmentView& view);

}  // namespace angio::growth
