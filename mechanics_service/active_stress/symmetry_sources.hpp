#pragma once
// Which sources the active-stress field sums for a symmetry model, by rule (model.md §4;
// docs/active_stress.md, "The released code's image rule and fan"):
//   - Reflection (the default): each sprout and its reflections x'_i = 2 S_i − x_i, v'_i = −v_i
//     across every subset of the planes; SproutStressField generates these itself.
//   - TranslationUnflipped (the 2015 code's material version): the image across plane i sits at
//     x'_i = x_i − S_i with the direction UNchanged, i.e. beyond the free face for the 1/8 model.
// forward_fan: the code measures ψ from v̂ to x − x_s (the fan ahead of the tip) where Eq. (7) takes
// r = x_s − x; with r̂⊗r̂ even in r this is the same kernel with −v̂ for every source.
// Pure function of plain data.
#include <vector>

#include "mechanics_service/active_stress/sprout_stress_field.hpp"

namespace angio::mechanics {

enum class SymmetryImageRule { Reflection, TranslationUnflipped };

struct FieldSources {
  std::vector<Sprout> sprouts;          // hand these to SproutStressField ...
  std::vector<MirrorPlane> planes;      // ... with these mirror planes
};

FieldSources field_sources(const std::vector<Sprout>& sprouts, const std::vector<MirrorPlane>& planes,
                           SymmetryImageRule rule, bool forward_fan);

}  // namespace angio::mechanics
