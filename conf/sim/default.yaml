n_shards: 42
interactions_per_shard: 1000
objects: [ball_small, ball_large, cylinder_small, cylinder_large, box_small, box_large, pitcher]
actions: [push_left, push_right, push_forward, lift]
camera:
  width: 176
  height: 144
  angular_resolution_deg: 0.23
  # Zero-mean Gaussian range noise; the paper's variance 0.2, read as cm^2 (sigma = 4.5 mm).
  noise_variance_cm2: 0.2
