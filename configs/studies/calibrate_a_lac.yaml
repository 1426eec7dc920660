# The paper's calibration (Edgar et al. 2015 §2.4): the sprout-stress magnitude a is set so that
# the LAC gel's day-6 ε_yy matches the experiments (0.36); UNC and SAC are then predicted with
# that a, not refitted. Five paired seeds per iterate, the time-consistent viscoelastic scheme.
#   tools/calibrate.py configs/studies/calibrate_a_lac.yaml -j 2
# Writes runs/calibrations/calibrate_a_lac/{calibration.md, calibrated.yaml, predictions.png}.
base: ../lac.yaml
seeds: {first: 1, count: 5}
set:
  mechanics.viscoelastic.time_scheme: physical
  mechanics.backend_properties.threads: 1   # one core per run: runs are the parallel unit
  run.checkpoint_interval: 5                # a killed or requeued run resumes from here
parameter: mechanics.active_stress.magnitude
target: {metric: probes.eyy, value: 0.36}
start: [2.232e-11, 2.976e-11]               # 6a and 8a of the paper's 3.72e-12 MPa: at a the 5-seed
                                            # ε_yy is 0.153 and grows like a^0.41–0.49 (seed 1 of the
                                            # published scheme: 2a, 4a), so 0.36 lies near 7a
max_iterations: 6
report: [probes.eyy, probes.ezz, probes.exx]
predict: {UNC: ../unc.yaml, SAC: ../sac.yaml}
keep: summary
resources: {runtime: 60, mem_mb: 2000, threads: 1}
