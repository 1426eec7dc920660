#include "mechanics_service/active_stress/symmetry_sources.hpp"

#include <cstddef>

namespace angio::mechanics {

FieldSources field_sources(const std::vector<Sprout>& sprouts, const std::vector<MirrorPlane>& planes,
                           SymmetryImageRule rule, bool forward_fan) {
  const double fan = forward_fan ? -1.0 : 1.0;
  FieldSources out;
  if (rule == SymmetryImageRule::Reflection) {
    out.sprouts = sprouts;
    for (auto& s : out.sprouts) s.direction *= fan;  // a reflected −v̂ is −(reflected v̂): consistent
    out.planes = planes;
    return out;
  }
  const std::size_t images = std::size_t{1} << planes.size();
  out.sprouts.reserve(sprouts.size() * images);
  for (const auto& s : sprouts)
    for (std::size_t mask = 0; mask < images; ++mask) {
      Sprout image{s.position, fan * s.direction};
      for (std::size_t k = 0; k < planes.size(); ++k)
        if (mask & (std::size_t{1} << k)) image.position -= planes[k].coordinate * planes[k].unit_normal();
      out.sprouts.push_back(image);
    }
  return out;
}

}  // namespace angio::mechanics
