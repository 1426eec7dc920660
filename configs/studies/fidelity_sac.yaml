# Fidelity per scene on a scene the shipped table did not see (docs/speed_accuracy.md): SAC with
# the loose target, the default and the table's most accurate setting, five paired seeds, one
# thread per run. SAC contracts along x and z (y_min is fixed), so the report reads ε_xx and ε_zz.
#   tools/study.py configs/studies/fidelity_sac.yaml -j 2
#   tools/model_error.py runs/studies/fidelity_sac --strains exx,ezz --markdown docs/data/fidelity_sac.md
base: ../sac.yaml
seeds: {first: 1, count: 5}
metrics: [probes.exx, probes.ezz, wall_time_s.total, wall_time_s.mechanics_compute]
set:
  mechanics.backend_properties.threads: 1
keep: summary
resources: {runtime: 60, mem_mb: 2000, threads: 1}
cases:
  - name: reference
    set: {mechanics.backend_properties.active_stress_exact_sum: true, mechanics.fibres.quadrature_points: 2560,
          mechanics.solver.residual_tolerance: 1.0e-10, mechanics.solver.displacement_tolerance: 1.0e-8}
  - {name: default, set: {}}
  - {name: fidelity 1e-3, set: {fidelity.contraction_error: 1.0e-3}}
reference: reference
