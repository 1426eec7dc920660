#pragma once
// The microvessel network as plain data (model.md §3): straight segments joined at points, each
// segment tagged with its vessel (the initial fragment it grew from), its birth time and whether
// it may still branch; growth tips sit at points and grow along their segment's outward direction.
#include <array>
#include <cstdint>
#include <vector>

#include "geometry/point_locator.hpp"

namespace angio::growth {

using geometry::Vec3;

enum class TipState : std::uint8_t {
  Active = 0,         // grows every step
  StoppedAtWall = 1,  // cut at a mesh boundary; keeps its sprout stress when configured
  Anastomosed = 2,    // fused with another vessel; no growth, no stress
};

struct Tip {
  std::uint32_t point;    // where the tip is
  std::uint32_t segment;  // the segment it grows from: direction = point - other end
  std::uint32_t vessel;
  TipState state = TipState::Active;
};

// Segment flags for the 2015 code's rules (docs/growth.md, "The released code's rules").
// kReversed: the code's node 0 → node 1 runs b → a, i.e. the segment was grown by a tip of sign −1
// (a fragment's start end and its descendants, or a −1 branch). kAnastomosed: the segment took
// part in an anastomosis (the code's anast flag; it is no longer a fusion target).
inline constexpr std::uint8_t kReversed = 1, kAnastomosed = 2;

struct VesselNetwork {
  std::vector<Vec3> points;                          // current configuration
  std::vector<geometry::PointLocation> locations;    // element and ξ of each point (material)
  std::vector<std::array<std::uint32_t, 2>> segments;
  std::vector<std::uint32_t> vessel;                 // per segment
  std::vector<double> birth;                         // per segment, day it was grown
  std::vector<std::uint8_t> can_branch;              // per segment
  std::vector<std::uint8_t> flags;                   // per segment, kReversed | kAnastomosed
  std::vector<Tip> tips;
  std::vector<std::int32_t> tip_at_point;            // per point: tip index or -1
  std::uint32_t fragments = 0;                       // segments [0, fragments) are the seeds

  double length(std::uint32_t s) const { return (points[segments[s][1]] - points[segments[s][0]]).norm(); }
  // Unit outward growth direction of a tip (zero for a degenerate segment).
  Vec3 direction(const Tip& t) const {
    const auto& s = segments[t.segment];
    const std::uint32_t other = s[0] == t.point ? s[1] : s[0];
    const Vec3 d = points[t.point] - points[other];
    const double n = d.norm();
    return n > 0 ? Vec3(d / n) : Vec3::Zero();
  }
  // The code's node 1 of a segment (its +1 end) and the sign of a tip: +1 at its segment's node 1.
  std::uint32_t node1(std::uint32_t s) const { return flags[s] & kReversed ? segments[s][0] : segments[s][1]; }
  int sign(const Tip& t) const { return t.point == node1(t.segment) ? 1 : -1; }
};

}  // namespace angio::growth
