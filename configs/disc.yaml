# A gel disc cast in a well (radius 3 mm, 1 mm thick), attached to the well's floor and free at
# its top and rim, with the paper's LAC growth and matrix. A quarter of it is modelled, with the
# cut planes x = 0 and y = 0 as symmetry planes (meshes/disc_quarter.msh, made from the .geo
# beside it by gmsh). The quarter is itself symmetric under x <-> y, so the x and y probes below
# must agree within seed noise (docs/scenes.md).
#   angio-run configs/disc.yaml
run:
  output_dir: runs/disc
  seed: 1
  end_time: 6.0
  time_steps: published
  output_interval: 5
  checkpoint_interval: 0
domain:
  mesh: meshes/disc_quarter.msh
  boundary: {bottom: fixed, top: free, rim: free, x_min: symmetry, y_min: symmetry}
probes:
  radial_x: {contraction: [[0, 0, 1000], [3000, 0, 1000]]}    # top surface, centre to rim, along x
  radial_y: {contraction: [[0, 0, 1000], [0, 3000, 1000]]}    # ... and along y
  rim_x: {displacement: [3000, 0, 1000]}                      # the top rim's edge on each cut plane
  rim_y: {displacement: [0, 3000, 1000]}
  thickness: {contraction: [[0, 0, 0], [0, 0, 1000]]}         # at the centre
  rim: {displacement: rim}                                    # the rim's mean displacement
growth:
  # The imaged box of model.md §7 (1274 × 1274 × 150 µm) under the centre of the top surface.
  alignment_region: [0, 0, 850, 1274, 1274, 1000]
mechanics:
  backend: finite_strain
