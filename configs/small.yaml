# A small, fast configuration for the end-to-end tests: a 4×2×2 mesh, 20 fragments, 1 day
# (2 published steps). Seconds with the real services.
run:
  output_dir: runs/small
  seed: 7
  end_time: 1.0
  output_interval: 1
domain:
  size: [10250, 2750, 1500]
  divisions: [4, 2, 2]
  boundary: LAC
growth:
  fragment_count: 20
mechanics:
  launch:
    silence_timeout: 3.0
