# Sensitivity of the LAC contraction to the active-stress decay b (model.md §4: 0.004 /µm),
# ±25 %, three seeds each (docs/validation.md, "Sensitivity to b").
#   tools/study.py configs/studies/sprout_decay.yaml          (≈7 min on 2 cores)
base: ../lac.yaml
seeds: [1, 2, 3]
reference: b=0.004
metrics: [contraction.eyy, contraction.ezz, counts.stress_sprouts]
cases:
  - {name: b=0.003, set: {mechanics.active_stress.decay: 0.003}}
  - {name: b=0.004, set: {mechanics.active_stress.decay: 0.004}}
  - {name: b=0.005, set: {mechanics.active_stress.decay: 0.005}}
