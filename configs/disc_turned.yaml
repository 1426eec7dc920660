# configs/disc.yaml's disc with its quarter turned by 30° about the disc's axis: the cut planes
# are then tilted symmetry planes (normals at 30° and 120° to x), which the constraints and the
# sprouts' mirror images follow (meshes/disc_quarter_turned.msh, from disc_quarter.geo with
# -setnumber turn 30). The same physics in other coordinates: its probes, turned with it, must
# agree with disc.yaml's within seed noise (docs/scenes.md).
#   angio-run configs/disc_turned.yaml
run:
  output_dir: runs/disc_turned
  seed: 1
  end_time: 6.0
  time_steps: published
  output_interval: 5
  checkpoint_interval: 0
domain:
  mesh: meshes/disc_quarter_turned.msh
  boundary: {bottom: fixed, top: free, rim: free, cut_a: symmetry, cut_b: symmetry}
probes:   # disc.yaml's, turned by 30°: a = (cos 30°, sin 30°), b = (−sin 30°, cos 30°), R = 3000
  radial_a: {contraction: [[0, 0, 1000], [2598.0762113533160, 1500, 1000]]}
  radial_b: {contraction: [[0, 0, 1000], [-1500, 2598.0762113533160, 1000]]}
  thickness: {contraction: [[0, 0, 0], [0, 0, 1000]]}
growth:
  # disc.yaml's imaged box is not turned with the disc: the alignment histogram differs.
  alignment_region: [0, 0, 850, 1274, 1274, 1000]
mechanics:
  backend: finite_strain
