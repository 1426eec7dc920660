# Convergence in time of the coupled LAC run: mechanics solves per growth step 1, 2, 4, 8 for the
# published viscoelastic scheme (a fixed Δt per solve) and the time-consistent one (Δt = the growth
# time a solve covers), five paired seeds each (docs/validation.md, "Convergence in time").
#   tools/study.py configs/studies/time_convergence.yaml -j 2
#   tools/convergence_report.py runs/studies/time_convergence/runs/*/seed* \
#       --level coupling.solves_per_step --series mechanics.viscoelastic.time_scheme \
#       --png docs/img/time_convergence.png --markdown runs/studies/time_convergence/convergence.md
base: ../lac.yaml
seeds: {first: 1, count: 5}
metrics: [probes.eyy, probes.ezz, counts.stress_sprouts, wall_time_s.total]
set:
  mechanics.backend_properties.threads: 1
  run.checkpoint_interval: 5
keep: summary
resources: {runtime: 120, mem_mb: 2000, threads: 1}
parameters:
  scheme: mechanics.viscoelastic.time_scheme
  solves: coupling.solves_per_step
design:
  factorial: {scheme: [published, physical], solves: [1, 2, 4, 8]}
