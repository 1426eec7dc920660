#pragma once
// Shared set-ups for the growth tests: the Boltzmann curve written out independently of the
// library, box meshes with chosen boundary kinds, and "growth only" parameters.
#include <cmath>
#include <map>
#include <string>

#include "growth_service/growth_model.hpp"
#include "growth_service/growth_service.hpp"
#include "protocol/defaults.hpp"

namespace angio::growth::test {

inline double boltzmann(double t) { return -19.1278 + 1900.0 / (1.0 + std::exp(-(t - 4.9474) / 1.4549)); }

inline std::map<std::string, BoundaryKind> all_faces(BoundaryKind k) {
  std::map<std::string, BoundaryKind> m;
  for (const char* n : {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"}) m[n] = k;
  return m;
}

// The model's defaults, from their one home (the annotations in messages.proto).
inline GrowthParameters default_parameters() { return parameters_from_proto(protocol::default_growth_config()); }

// No branching, no anastomosis: one tip's path is deterministic.
inline GrowthParameters quiet_parameters() {
  GrowthParameters p = default_parameters();
  p.branch_rate = 0;
  p.initial_branch_probability = 0;
  p.anastomosis_distance = 0;
  p.fragment_count = 1;
  return p;
}

inline std::vector<Vec3> uniform_fibrils(std::size_t n, const Vec3& t) { return std::vector<Vec3>(n, t.normalized()); }

}  // namespace angio::growth::test
