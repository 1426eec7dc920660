# The fibre integral's sphere rule (Eq. 17) on the coupled LAC run: the 320-point icosahedral rule
# (the 2015 code's size; no x = y mirror plane) against the default 640-point rule (the same
# joined with its x <-> y mirror image), five paired seeds (docs/validation.md, "The fibre rule").
#   tools/study.py configs/studies/fibre_rule.yaml -j 2
base: ../lac.yaml
seeds: {first: 1, count: 5}
metrics: [probes.eyy, probes.ezz, counts.stress_sprouts, wall_time_s.mechanics_compute]
set:
  mechanics.backend_properties.threads: 1
keep: summary
resources: {runtime: 30, mem_mb: 2000, threads: 1}
parameters:
  rule: mechanics.fibres.quadrature_points
design:
  factorial: {rule: [320, 640]}
reference: rule=640
