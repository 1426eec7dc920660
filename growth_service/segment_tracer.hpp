#pragma once
// Follows a straight segment p -> q through the (current) mesh: which element holds which part
// of it (for φ, model.md §3) and where it leaves the mesh (Eq. 4), with the boundary face it
// crosses, the face's kind (§2.5) and its outward normal (Eq. 5).
//
// Call order: classify_faces() once per mesh, construct with a PointLocator that is kept up to
// date by its owner, then trace(). Failure rules: the start must be a located point (its element
// and ξ); trace() never throws for a segment that leaves the mesh, it reports the exit.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "geometry/point_locator.hpp"
#include "growth_service/growth_parameters.hpp"

namespace angio::growth {

using geometry::Vec3;

struct SegmentPiece {
  std::uint32_t element;
  double t0, t1;  // parameter range along p + t (q - p)
};

struct TraceResult {
  std::vector<SegmentPiece> pieces;  // in order along the segment, covering [0, t_exit]
  bool exits = false;
  double t_exit = 1;
  geometry::PointLocation end;  // location of q, or of the exit point when exits
  Vec3 exit_point = Vec3::Zero();
  Vec3 normal = Vec3::Zero();  // outward unit normal of the boundary face at the exit point
  BoundaryKind kind = BoundaryKind::Mesh;
};

// Per element 6 entries (2·axis + (side > 0)): -1 for an interior face, else the BoundaryKind of
// the face set holding that quad; exterior faces in no face set get `unlisted`.
std::vector<std::int8_t> classify_faces(const geometry::HexMesh& mesh,
                                        const std::map<std::string, BoundaryKind>& kinds,
                                        BoundaryKind unlisted = BoundaryKind::Mesh);

class SegmentTracer {
 public:
  SegmentTracer(const geometry::PointLocator& locator, std::vector<std::int8_t> face_kinds);
  TraceResult trace(const Vec3& p, const geometry::PointLocation& start, const Vec3& q) const;
  const geometry::PointLocator& locator() const { return *locator_; }

 private:
  // strict: |ξ| <= 1 exactly (bisection); else with the locator's tolerance (faces count).
  // Whether x is in element e; *xi gets its natural coordinates. `guess` (if given) starts the
  // Newton solve and receives its answer, inside or not: a walk along a segment reuses it;
  // *solved says whether there was one.
  bool inside(std::uint32_t e, const Vec3& x, bool strict, Vec3* xi = nullptr, Vec3* guess = nullptr,
              bool* solved = nullptr) const;
  void refine_exit(const Vec3& p, const Vec3& v, std::uint32_t e, double lo, double hi, TraceResult& r) const;
  void narrow_bracket(std::uint32_t e, const Vec3& p, const Vec3& v, const Vec3& xi_at_t, const Vec3& xi_q,
                      double tol, double& lo, double& hi, Vec3& guess) const;

  const geometry::PointLocator* locator_;
  std::vector<std::int8_t> face_kinds_;
};

}  // namespace angio::growth
