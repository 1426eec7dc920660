# x <-> y symmetry of the square gel (configs/square_gel.yaml: the gel, mesh and constraints are
# the same under x <-> y), growth alone and coupled, ten seeds, each with its mirror image
# (growth.mirror_realisation_xy: the seeded fibril field and fragments reflected across x = y).
# docs/growth.md, "x <-> y symmetry", says what the two comparisons show.
#   tools/study.py configs/studies/square_gel_symmetry.yaml -j 2
#   tools/symmetry_report.py runs/studies/square_gel_symmetry \
#       --markdown docs/data/square_gel_symmetry.md --png docs/img/square_gel_symmetry.png
base: ../square_gel.yaml
seeds: {first: 1, count: 10}
metrics: [probes.ezz, counts.segments, counts.total_length_um]
keep: all                      # the report reads each run's last vessel frame
resources: {runtime: 60, mem_mb: 3000, threads: 1}
cases:                         # growth alone has no backend threads to set
  - {name: "mechanics=none,mirror=false", set: {mechanics.backend: none}}
  - {name: "mechanics=none,mirror=true", set: {mechanics.backend: none, growth.mirror_realisation_xy: true}}
  - {name: "mechanics=finite_strain,mirror=false", set: {mechanics.backend_properties.threads: 1}}
  - {name: "mechanics=finite_strain,mirror=true",
     set: {mechanics.backend_properties.threads: 1, growth.mirror_realisation_xy: true}}
