# Mesh convergence of the LAC baseline: the paper's 784 elements (28×7×4) against a coarser and two
# finer meshes of near-cubic elements (112 / 784 / 2,772 / 6,272 elements), five paired seeds each,
# the time-consistent viscoelastic scheme at one solve per growth step (docs/validation.md, "Mesh
# convergence"). The mesh is both services' mesh: the mechanics and growth's ECM fields.
#   tools/study.py configs/studies/mesh_convergence.yaml -j 2      (20 LAC runs, 44 min on 2 cores)
#   tools/convergence_report.py runs/studies/mesh_convergence/runs/*/seed? --metric eyy --metric ezz \
#       --level domain.divisions --png docs/img/mesh_convergence.png
base: ../lac.yaml
seeds: {first: 1, count: 5}
reference: mesh=28x7x4
metrics: [probes.eyy, probes.ezz, counts.stress_sprouts, mean_phi, wall_time_s.total]
set:
  mechanics.viscoelastic.time_scheme: physical  # converged in time at one solve per step
  mechanics.backend_properties.threads: 1       # one core per run: runs are the parallel unit
  run.checkpoint_interval: 5                    # a killed or requeued run resumes from here
keep: summary
resources: {runtime: 90, mem_mb: 4000, threads: 1}
parameters: {mesh: domain.divisions}
design:
  factorial: {mesh: [[14, 4, 2], [28, 7, 4], [42, 11, 6], [56, 14, 8]]}
