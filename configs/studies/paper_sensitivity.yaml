# The paper's parameter sensitivity study (Edgar et al. 2015, Fig. 9): the three sprout-stress
# parameters (a, b, N) and four material coefficients (E_M, E_fib, E_vess, τ) one at a time at
# −50, −25, +25 and +50 % of their configs/lac.yaml values, three seeds each (the paired seeds of
# the mesh study), on the LAC baseline. 29 cases × 3 seeds = 87 LAC runs, one core each: 72 min
# at -j 2 here (≈100 s per run, 160–340 s for the N runs):
#   tools/study.py configs/studies/paper_sensitivity.yaml -j 2
#   tools/study.py configs/studies/paper_sensitivity.yaml --slurm -j 87 --partition PART
# Writes runs/studies/paper_sensitivity/{summary.md, sensitivity.png} (docs/validation.md).
base: ../lac.yaml
seeds: [1, 2, 3]
metrics: [probes.eyy, probes.ezz, counts.stress_sprouts, mean_phi]
set:
  mechanics.backend_properties.threads: 1   # one core per run: runs are the parallel unit
  run.checkpoint_interval: 5                # a killed or requeued run resumes from here
keep: summary                               # the tables need summary.json; drop trace and frames
resources: {runtime: 30, mem_mb: 2000, threads: 1}
parameters:
  a: mechanics.active_stress.magnitude       # sprout stress magnitude, Eq. 8
  b: mechanics.active_stress.decay           # its decay with distance (range), Eq. 8
  N: mechanics.active_stress.angular_exponent  # the width of the forward fan, Eq. 8
  E_M: mechanics.matrix.youngs_modulus       # matrix (compressive) modulus
  E_fib: mechanics.fibres.modulus            # fibre (tensile) modulus ξ, Eq. 17
  E_vess: mechanics.vessel.youngs_modulus    # vascularised-construct modulus
  tau: mechanics.viscoelastic.relaxation_time  # viscoelastic relaxation time τ, Eq. 19-20
design:
  one_at_a_time:
    vary: [a, b, N, E_M, E_fib, E_vess, tau]
    fractions: [-0.5, -0.25, 0.25, 0.5]
    metrics: [probes.eyy, probes.ezz]
