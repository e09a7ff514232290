# Range images -> the paper's 43 object features (aff.perception). Lengths in metres
# (table frame: x away from the robot, y to its left, z up, z = 0 on the table top),
# window sizes and distances in pixels.

# Segmentation by geometry: the object is whatever a ray hits inside the workspace box
# at least table_margin above the table plane. The box defaults to the simulator's table
# top (sim.table) and reaches high enough for a lifted object.
table_margin: 0.01
workspace:
  x_min: -0.65
  x_max: 0.30
  y_min: -0.40
  y_max: 0.40
  z_max: 0.60
# Object pixels within this many pixels of the object's edge are removed (0 = keep all).
# 2 = the 5x5 median's radius, so no kept pixel's value is a mixed edge pixel's.
edge_width: 2
# Noise reduction (paper, section 3): median then Gaussian, odd window sides (1 = off).
median_size: 5
gaussian_size: 5
gaussian_sigma: 1.0
# n of eq. (1): the normal at a pixel uses the pixels n rows above and n columns left.
normal_neighbor: 2
# Histogram bins per angle: polar over [0, 90] deg, azimuth over [0, 180] deg.
n_bins: 18
# Visibility is 1 when at least this many object pixels remain after edge removal.
min_pixels: 20
# Fraction of interactions in the test split, stratified by action and object type.
test_fraction: 0.1
# Interactions decoded and featurized at once (memory about 0.5 MB per interaction);
# large batches let images of similar object size share a crop size (faster).
batch_size: 512
