// Envelopes for driving the mechanics handler in tests: the coarse LAC eighth (7 × 2 × 1
// elements over 10250 × 2750 × 1500 µm, x_min clamped, symmetry at the max faces, y_min and
// z_min free), shared by the handler and time-scheme tests.
#pragma once

#include "fe_helpers.hpp"
#include "geometry/hex_mesh.hpp"
#include "protocol/mesh_codec.hpp"

#include <utility>

namespace angio::mechanics::testing {

inline const geometry::Vec3 kCoarseLacSize{10250, 2750, 1500};

// exx, eyy, ezz of a reply on the coarse LAC eighth (angio-run's box probes).
inline BoxContraction coarse_lac_contraction(const protocol::v1::MechanicsReply& r) {
  const auto c = geometry::box_contraction(geometry::make_box_mesh({0, 0, 0}, kCoarseLacSize, {7, 2, 1}),
                                           r.kinematics().displacement());
  return {c[0], c[1], c[2]};
}

inline protocol::v1::Envelope coarse_lac_init(const protocol::v1::MechanicsConfig& config) {
  namespace v1 = protocol::v1;
  v1::Envelope e;
  auto* in = e.mutable_init();
  *in->mutable_mesh() = protocol::to_proto(geometry::make_box_mesh({0, 0, 0}, kCoarseLacSize, {7, 2, 1}));
  for (auto [name, kind] : {std::pair{"x_min", v1::FIXED}, {"x_max", v1::SYMMETRY}, {"y_max", v1::SYMMETRY},
                            {"z_max", v1::SYMMETRY}, {"y_min", v1::FREE}, {"z_min", v1::FREE}}) {
    auto* bc = in->add_boundary();
    bc->set_face_set(name);
    bc->set_kind(kind);
  }
  for (unsigned axis = 0; axis < 3; ++axis) {
    auto* p = in->add_symmetry_planes();
    p->set_axis(axis);
    p->set_coordinate(kCoarseLacSize[axis]);
  }
  *in->mutable_mechanics() = config;
  return e;
}

// One fixed growth history, for driving the handler path by path (the time-scheme tests and the
// stability map, bench/mechanics/stability_map.cpp): growth step s (1-based) of kHistoryStepDays
// carries 40·s sprouts spread over the coarse gel, so σ_A changes from step to step; φ takes 14
// values cyclically over the elements, ρ = 3 at every node. Step 0 is the no-load solve.
inline constexpr double kHistoryStepDays = 0.25;
inline constexpr int kHistorySteps = 3;

inline protocol::v1::Envelope history_solve(int step, double time_step_days, std::size_t elements = 14,
                                            std::size_t nodes = 48) {
  protocol::v1::Envelope e;
  e.set_step(std::uint32_t(step));
  auto* s = e.mutable_mechanics_solve();
  s->set_time(3.0 + step * kHistoryStepDays);
  s->set_time_step(time_step_days);
  if (step > 0)
    for (const auto& sp : random_sprouts(std::size_t(40 * step), {0, 0, 0}, kCoarseLacSize, 7)) {
      for (int d = 0; d < 3; ++d) s->mutable_sprouts()->add_positions(sp.position(d));
      for (int d = 0; d < 3; ++d) s->mutable_sprouts()->add_directions(sp.direction(d));
    }
  for (std::size_t i = 0; i < elements; ++i) s->add_phi(0.002 * double(i % 14));
  for (std::size_t i = 0; i < nodes; ++i) s->add_density(3.0);
  return e;
}

}  // namespace angio::mechanics::testing
