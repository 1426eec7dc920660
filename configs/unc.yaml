# The paper's baseline (Edgar et al. 2015): unconstrained gel (symmetry only), 1/8 symmetry model,
# converged mesh of 784 elements, 6 days in the published 46 growth steps. Every parameter not
# written here takes the model.md default (see `angio-run configs/lac.yaml --dry-run`).
run:
  output_dir: runs/unc
  seed: 1
  end_time: 6.0            # days
  time_steps: published    # dt_n = 0.0637 exp(9.0957 / (n + 2.6073))
  output_interval: 5       # a ParaView frame every 5th step (frame 0 and the last one always)
  checkpoint_interval: 0   # no checkpoints
domain:
  size: [10250, 2750, 1500]   # µm: x long axis, y short axis, z thickness (1/8 of the gel)
  divisions: [28, 7, 4]       # 784 hex8 elements
  boundary: UNC               # no face fixed: only the symmetry planes
growth: {}
mechanics:
  backend: finite_strain
