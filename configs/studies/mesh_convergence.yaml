# Mesh convergence of the LAC baseline: the paper's 784 elements (28×7×4) against a coarser and a
# finer mesh of near-cubic elements, three seeds each (docs/validation.md, "Mesh convergence").
#   tools/study.py configs/studies/mesh_convergence.yaml      (≈15 min on 2 cores)
base: ../lac.yaml
seeds: [1, 2, 3]
reference: paper
metrics: [contraction.eyy, contraction.ezz, counts.stress_sprouts, mean_phi, wall_time_s.total]
cases:
  - {name: coarse, set: {domain.divisions: [14, 4, 2]}}
  - {name: paper, set: {domain.divisions: [28, 7, 4]}}
  - {name: fine, set: {domain.divisions: [42, 11, 6]}}
