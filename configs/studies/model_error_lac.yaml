# Model error by distribution (docs/speed_accuracy.md): the LAC scene's day-6 contraction and
# alignment under each mechanics setting, five paired seeds, against the most accurate setting
# (the path-by-path chart's reference: exact σ_A sum, 2560-point fibre rule, Newton 1e-10/1e-8).
# The coupled model is chaotic, so a setting's error shows as a shift of the seed band; runs of
# one seed share their random stream, so each setting is compared with the reference seed by seed.
#   tools/study.py configs/studies/model_error_lac.yaml -j 2
#   tools/model_error.py runs/studies/model_error_lac --markdown docs/data/model_error_lac.md \
#       --png docs/img/model_error_lac.png --json docs/data/model_error_lac.json
base: ../lac.yaml
seeds: {first: 1, count: 5}
metrics: [probes.eyy, probes.ezz, wall_time_s.mechanics_compute]
set:
  mechanics.backend_properties.threads: 1
keep: summary
resources: {runtime: 60, mem_mb: 2000, threads: 1}
cases:
  - name: reference
    set: {mechanics.backend_properties.active_stress_exact_sum: true, mechanics.fibres.quadrature_points: 2560,
          mechanics.solver.residual_tolerance: 1.0e-10, mechanics.solver.displacement_tolerance: 1.0e-8}
  - {name: default, set: {}}
  - name: far field, every source
    set: {mechanics.backend_properties.active_stress_far_reach: 0}
  - {name: fibre rule 320, set: {mechanics.fibres.quadrature_points: 320}}
  - {name: fibre rule 80, set: {mechanics.fibres.quadrature_points: 80}}
  - {name: small strain, set: {mechanics.backend: small_strain}}
  - name: cheap
    set: {mechanics.fibres.quadrature_points: 80, mechanics.solver.residual_tolerance: 1.0e-6,
          mechanics.solver.displacement_tolerance: 1.0e-4}
  - {name: 2 solves per step, set: {coupling.solves_per_step: 2}}
  - {name: mesh 14x4x2, set: {domain.divisions: [14, 4, 2]}}
reference: reference
