# Left-right symmetry of the anchored strip (configs/anchored_strip.yaml: both anchors are in the
# model, and the gel, its mesh and its constraints are the same under x -> -x), twenty seeds.
# docs/scenes.md shows the check:
#   tools/study.py configs/studies/anchored_strip_symmetry.yaml -j 2
#   tools/scene_symmetry.py runs/studies/anchored_strip_symmetry --pair left_ux=-right_ux \
#       --pair left_uz=right_uz --pair left_end_ux=-right_end_ux --pair left_end_uz=right_end_uz \
#       --markdown docs/data/anchored_strip_symmetry.md --png docs/img/anchored_strip_probes.png
base: ../anchored_strip.yaml
seeds: {first: 1, count: 20}
metrics: [probes.span, probes.width, probes.height, counts.segments]
keep: summary
set: {mechanics.backend_properties.threads: 1}
resources: {runtime: 30, mem_mb: 2000, threads: 1}
cases:
  - {name: strip}
