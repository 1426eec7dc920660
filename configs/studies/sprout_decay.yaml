# Sensitivity of the LAC contraction to the active-stress decay b (0.004 /µm) at ±25 %, three
# seeds each (docs/validation.md, "Sensitivity to b"): one parameter of paper_sensitivity.yaml.
#   tools/study.py configs/studies/sprout_decay.yaml -j 2          (9 LAC runs, ≈5 min on 2 cores)
base: ../lac.yaml
seeds: [1, 2, 3]
metrics: [probes.eyy, probes.ezz, counts.stress_sprouts]
set: {mechanics.backend_properties.threads: 1}
parameters: {b: mechanics.active_stress.decay}
design:
  one_at_a_time: {vary: [b], fractions: [-0.25, 0.25]}
