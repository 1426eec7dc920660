#pragma once
// The growth model's one random stream. Samples are built from the raw 64-bit output of
// std::mt19937_64 (whose sequence the standard fixes), never from std::*_distribution (whose
// algorithms differ between standard libraries), so a seed gives the same network everywhere the
// libm functions (cos, sin, sqrt) agree. The engine state is part of the checkpoint.
#include <cmath>
#include <numbers>
#include <cstdint>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include "geometry/hex8.hpp"

namespace angio::growth {

class Random {
 public:
  explicit Random(std::uint64_t seed = 0) : engine_(seed) {}

  // Uniform on [0, 1): the top 53 bits of one engine draw.
  double uniform() { return double(engine_() >> 11) * 0x1.0p-53; }

  // Uniform on the unit sphere (Archimedes: z uniform in [-1, 1], azimuth uniform).
  geometry::Vec3 unit_vector() {
    const double z = 2 * uniform() - 1;
    const double phi = 2 * std::numbers::pi * uniform();
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }

  // The engine state as the portable text of operator<<.
  std::string state() const {
    std::ostringstream s;
    s << engine_;
    return s.str();
  }
  void set_state(const std::string& text) {
    std::istringstream s(text);
    std::mt19937_64 e;
    s >> e;
    if (s.fail()) throw std::invalid_argument("random state: not an mt19937_64 state");
    engine_ = e;
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace angio::growth
