# x <-> y symmetry of the quarter disc (configs/disc.yaml: the gel, its mesh and its constraints
# are the same under x <-> y), twenty seeds, each also with its mirror image (growth.mirror_realisation_xy:
# the seeded fibril field and fragments reflected across x = y). docs/scenes.md shows the check:
#   tools/study.py configs/studies/disc_symmetry.yaml -j 2
#   tools/scene_symmetry.py runs/studies/disc_symmetry --pair radial_x=radial_y --pair rim_x_ux=rim_y_uy \
#       --pair rim_x_uz=rim_y_uz --pair rim_ux=rim_uy --mirror-case mirror=true \
#       --markdown docs/data/disc_symmetry.md --png docs/img/disc_probes.png
base: ../disc.yaml
seeds: {first: 1, count: 20}
metrics: [probes.radial_x, probes.radial_y, probes.thickness, counts.segments]
keep: summary                  # the check reads stats.csv and summary.json
set: {mechanics.backend_properties.threads: 1}
resources: {runtime: 30, mem_mb: 2000, threads: 1}
cases:
  - {name: "mirror=false"}
  - {name: "mirror=true", set: {growth.mirror_realisation_xy: true}}
