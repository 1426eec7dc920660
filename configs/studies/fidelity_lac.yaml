# Fidelity per scene (docs/speed_accuracy.md): the LAC scene with a loose target against the
# default, five paired seeds, one thread per run. The target's choice comes from the shipped
# table, which was measured on this scene; fidelity_sac.yaml checks it on a scene it was not.
#   tools/study.py configs/studies/fidelity_lac.yaml -j 2
#   tools/model_error.py runs/studies/fidelity_lac --reference default --markdown docs/data/fidelity_lac.md
base: ../lac.yaml
seeds: {first: 1, count: 5}
metrics: [probes.eyy, probes.ezz, wall_time_s.total, wall_time_s.mechanics_compute]
set:
  mechanics.backend_properties.threads: 1
keep: summary
resources: {runtime: 60, mem_mb: 2000, threads: 1}
cases:
  - {name: default, set: {}}
  - {name: fidelity 1e-3, set: {fidelity.contraction_error: 1.0e-3}}
reference: default
