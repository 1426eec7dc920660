# The reference-code profile: the paper's LAC set-up (configs/lac.yaml) run with the rules of the
# released 2015 AngioFE code wherever they differ from model.md's decisions. Every rule is a named
# option with the model's behaviour as its default; this file switches them all to the code's.
# docs/validation.md ("Reference-code profile") compares it with that code's own LAC run, and
# docs/growth.md / docs/active_stress.md say what each option does. No parameter is fitted.
#   build/bin/angio-run configs/lac_angiofe2015.yaml
#   tools/reference_profile.py          (5 seeds to day 3.78, the table and figure)
run:
  output_dir: runs/lac_angiofe2015
  seed: 1
  end_time: 6.0            # days (the reference run stopped at day 3.78, growth step 19)
  time_steps: published
  output_interval: 5
  checkpoint_interval: 0
domain:
  size: [10250, 2750, 1500]   # µm, 1/8 of the gel
  divisions: [28, 7, 4]       # 784 hex8 elements
  boundary: LAC
density_scale:
  mode: released_code         # s_ρ = 1 at exactly ρ = 3.0, f(ρ) = 1.097 just off it
growth:
  anastomosis_distance: 5             # the code compares a squared distance with 25
  anastomosis_to_segment_ends: true   # tip to the nearest end node; anastomosed segments excluded
  fibril_sign_follows_parent: false   # θ not aligned with the parent ...
  fibril_sign_by_tip_end: true        # ... but times the tip's sign (−1 tips grow along −u)
  branch_as_released_code: true       # θ at node 1, weighted u, random sign, from an end node
  initial_branch_or_draw: true        # step 1: the initial flag OR the draw, one branch at most
  boundary_segments_can_branch: false # BCdead segments never branch
  fibril_update: total_f_compounding  # θ ← normalise(F θ) per adjacent element, pairwise averaged
mechanics:
  backend: finite_strain
  active_stress:
    symmetry_image_rule: translation_unflipped   # image at x − S, direction kept
    forward_fan: true                            # ψ from v̂ to x − x_s: the fan ahead of the tip
  fibres:
    quadrature_points: 320    # the code's rule size (icosahedral; the default joins it with its mirror image)
  viscoelastic:
    time_scheme: published    # the code's fixed Δt = 10,800 s per solve (τ/Δt = 1e-4)
