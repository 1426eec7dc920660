# The disc with its quarter turned by 30° (configs/disc_turned.yaml: tilted symmetry planes)
# against the disc in the coordinate planes (configs/studies/disc_symmetry.yaml), twenty seeds each:
# the same physics, so the same probes within seed noise. docs/scenes.md shows the check:
#   tools/study.py configs/studies/disc_turned.yaml -j 2
#   tools/scene_symmetry.py runs/studies/disc_turned --against runs/studies/disc_symmetry/runs/mirror=false \
#       --pair radial_a=radial_x --pair radial_b=radial_y --pair thickness=thickness \
#       --markdown docs/data/disc_turned.md --png docs/img/disc_turned_probes.png
base: ../disc_turned.yaml
seeds: {first: 1, count: 20}
metrics: [probes.radial_a, probes.radial_b, probes.thickness, counts.segments]
keep: summary
set: {mechanics.backend_properties.threads: 1}
resources: {runtime: 30, mem_mb: 2000, threads: 1}
cases:
  - {name: turned}
