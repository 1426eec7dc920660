# A gel strip held by two anchors (6 × 2 × 1 mm, cast over two 1 mm pads at its ends), with the
# paper's LAC growth and matrix: the pads are clamped, everything else is free. Half of the strip
# is modelled, with y = 0 as the symmetry plane (meshes/anchored_strip.msh, made from the .geo
# beside it by gmsh); the x half is NOT cut away, so the two anchors are both in the model and
# the left and right probes below must mirror each other within seed noise (docs/scenes.md).
#   angio-run configs/anchored_strip.yaml
run:
  output_dir: runs/anchored_strip
  seed: 1
  end_time: 6.0
  time_steps: published
  output_interval: 5
  checkpoint_interval: 0
domain:
  mesh: meshes/anchored_strip.msh
  boundary: {anchor_left: fixed, anchor_right: fixed, y_min: symmetry}   # the other face sets are free
probes:
  span: {contraction: [[-2000, 0, 1000], [2000, 0, 1000]]}    # top surface, between the pads' inner edges
  width: {contraction: [[0, 0, 500], [0, 1000, 500]]}         # mid-length, symmetry plane to the side
  height: {contraction: [[0, 0, 0], [0, 0, 1000]]}            # mid-length, bottom to top
  left: {displacement: [-1000, 0, 1000]}                      # mirror points on the top surface
  right: {displacement: [1000, 0, 1000]}
  left_end: {displacement: x_min}                             # the free end faces' mean displacement
  right_end: {displacement: x_max}
growth:
  # The imaged box of model.md §7 (1274 × 1274 × 150 µm) at the top surface's centre.
  alignment_region: [-637, 0, 850, 637, 1000, 1000]
mechanics:
  backend: finite_strain
