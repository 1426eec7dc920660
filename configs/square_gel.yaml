# A square gel for x <-> y symmetry checks (docs/growth.md, "x <-> y symmetry"): 1/8 model of a
# 10 × 10 × 3 mm gel, x_min and y_min clamped, symmetry planes at the max faces, z_min free. The
# gel, the mesh and the constraints are the same under x <-> y, so the angle-to-x and angle-to-y
# histograms of the vessels must agree within seed noise. Growth alone:
#   angio-run configs/square_gel.yaml --set mechanics.backend=none
run:
  output_dir: runs/square_gel
  seed: 1
  end_time: 6.0            # days
  time_steps: published
  output_interval: 46      # frame 0 and the last one
  checkpoint_interval: 0
domain:
  size: [5000, 5000, 1500]    # µm
  divisions: [14, 14, 4]      # 357 × 357 × 375 µm elements
  boundary:
    x_min: fixed
    y_min: fixed
    z_min: free
    x_max: symmetry
    y_max: symmetry
    z_max: symmetry
growth:
  # The imaged box of model.md §7 (1274 × 1274 × 150 µm) at this gel's symmetry corner; the
  # default region sits at the 10250 × 2750 gel's corner, outside this gel.
  alignment_region: [3726, 3726, 1350, 5000, 5000, 1500]
mechanics:
  backend: finite_strain
