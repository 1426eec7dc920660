# Mesh convergence of the LAC baseline: the paper's 784 elements (28×7×4) against a coarser and a
# finer mesh of near-cubic elements, three seeds each (docs/validation.md, "Mesh convergence").
#   tools/study.py configs/studies/mesh_convergence.yaml -j 2      (9 LAC runs, ≈10 min on 2 cores)
base: ../lac.yaml
seeds: [1, 2, 3]
reference: mesh=28x7x4
metrics: [contraction.eyy, contraction.ezz, counts.stress_sprouts, mean_phi, wall_time_s.total]
set: {mechanics.backend_properties.threads: 1}
parameters: {mesh: domain.divisions}
design:
  factorial: {mesh: [[14, 4, 2], [28, 7, 4], [42, 11, 6]]}
