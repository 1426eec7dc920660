# The reference-code profile (configs/lac_angiofe2015.yaml) against the released 2015 code's own
# LAC run, to day 3.78 = growth step 19 where that run stopped (docs/validation.md,
# "Reference-code profile"). Each further case switches ONE of the code's rules back to the
# model's default, to measure what that rule does to the comparison.
#   tools/reference_profile.py           (runs these through tools/study.py, then table + figure)
base: ../lac_angiofe2015.yaml
seeds: [1, 2, 3, 4, 5]
metrics: [probes.eyy, probes.ezz, counts.stress_sprouts]
reference: profile
set: {run.end_time: 3.78044602085296, run.output_interval: 100}
cases:
  - {name: profile}
  - {name: reflected_images, set: {mechanics.active_stress.symmetry_image_rule: reflection,
                                   mechanics.active_stress.forward_fan: false}}
  - {name: backward_fan, set: {mechanics.active_stress.forward_fan: false}}
  - {name: continuous_s_rho, set: {density_scale.mode: continuous}}
  - {name: anastomosis_25um_segments, set: {growth.anastomosis_distance: 25, growth.anastomosis_to_segment_ends: false}}
  - {name: model_branching, set: {growth.branch_as_released_code: false, growth.initial_branch_or_draw: false,
                                  growth.boundary_segments_can_branch: true}}
  # Growth alone (no mechanics: ρ stays ρ0, so s_ρ is constant), seconds per run: what the
  # density scale's jump (1 at ρ = 3.0 exactly, 1.097 just off it) and the branching and
  # anastomosis rules do to length, branch points and anastomoses.
  - {name: growth_s1, set: {mechanics.backend: none}}
  - {name: growth_s1.097, set: {mechanics.backend: none, growth.initial_density: 3.0000001}}
  - {name: growth_s1.097_model_branching, set: {mechanics.backend: none, growth.initial_density: 3.0000001,
                                                growth.branch_as_released_code: false, growth.initial_branch_or_draw: false,
                                                growth.boundary_segments_can_branch: true}}
  - {name: growth_s1.097_anastomosis_25um, set: {mechanics.backend: none, growth.initial_density: 3.0000001,
                                                 growth.anastomosis_distance: 25, growth.anastomosis_to_segment_ends: false}}
