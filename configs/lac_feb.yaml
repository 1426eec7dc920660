# The paper's baseline (configs/lac.yaml) on its box read from a mesh file: meshes/lac_box.feb is
# the 28 × 7 × 4 box in FEBio 4.0 format, written by
#   tools/box_mesh.py --size 10250 2750 1500 --divisions 28 7 4 --out configs/meshes/lac_box.feb
# in angiocosim's own node order, so this run is configs/lac.yaml's run, payload for payload
# (meshes/lac_box.msh is the same box for gmsh; swap the file name to read it). A mesh of your own
# goes here the same way: its named surfaces are the face sets domain.boundary names (the presets
# need x_min ... z_max; otherwise give a map, e.g. {bottom: fixed, mid_x: symmetry}).
run:
  output_dir: runs/lac_feb
  seed: 1
  end_time: 6.0
  time_steps: published
  output_interval: 5
  checkpoint_interval: 0
domain:
  mesh: meshes/lac_box.feb
  boundary: LAC
growth: {}
mechanics:
  backend: finite_strain
