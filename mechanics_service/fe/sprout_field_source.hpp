#pragma once
// The production ActiveStressSource: the SproutStressField (spatial index, cutoff, images).
#include "mechanics_service/fe/active_stress_source.hpp"

namespace angio::mechanics {

ActiveStressFactory sprout_field_factory();

}  // namespace angio::mechanics
