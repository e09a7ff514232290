# The simulated robot world (aff.sim). Lengths in metres, times in seconds, table frame:
# origin on the table top in front of the robot, x away from the robot, y to its left, z up.
n_shards: 42
interactions_per_shard: 1000
# Which shard a job simulates: null = all shards in turn (python -m aff.apps.simulate sim.shard=3).
shard: null
objects: [ball_small, ball_large, cylinder_small, cylinder_large, box_small, box_large, pitcher]
actions: [push_left, push_right, push_forward, lift]

physics:
  time_step: 0.008333333      # 1/120 s
  solver_iterations: 50
  # physics steps per IK update of the motor targets while the hand moves
  steps_per_control: 2
  gravity: 9.81

table:
  # table top extent in the table frame; nothing under it, so a fallen object leaves the view
  x_min: -0.65
  x_max: 0.30
  y_min: -0.40
  y_max: 0.40
  thickness: 0.05
  lateral_friction: 0.5

robot:
  # Panda base on the table top, facing +x
  base_x: -0.52
  base_y: 0.0
  # joint angles of the retracted arm: folded up over its base with the hand tipped up and
  # back, out of the camera's view (rad; tests/test_sim_camera.py checks it)
  retract_joints: [0.0, -1.76, 0.0, -3.0, 0.0, 2.2, 0.785]
  max_joint_force: 200.0
  finger_force: 40.0

workspace:
  # object centres are drawn uniformly in this rectangle
  x_min: -0.10
  x_max: 0.10
  y_min: -0.14
  y_max: 0.14
  # probability that a cylinder lies on its side instead of standing
  cylinder_lying_probability: 0.5

actions_params:
  hand_speed: 0.40            # m/s of the hand during approach and push
  push_distance: 0.10         # hand travel past first contact, towards the object's centre
  approach_gap: 0.05          # clearance between the hand and the object's bounding box at the start
  push_height_max: 0.06       # push no higher than this above the table (fingers, not wrist)
  lift_height: 0.12           # vertical lift after grasping
  grasp_height_max: 0.05
  grasp_depth: 0.035          # fingers close at most this far below the object's top (palm clear)
  grasp_close_time: 0.3
  retract_back: 0.05          # hand backs off this far along the push before the arm retracts

settle:
  # after an action the scene settles until the object is still or gone (or max_time)
  max_time: 3.0
  linear_velocity_tol: 0.005  # m/s
  angular_velocity_tol: 0.05  # rad/s
  still_steps: 5              # consecutive still steps that count as settled
  spawn_steps: 10             # steps after spawning (objects are spawned resting)
  fallen_z: -0.6              # below this the object has left the table for good

camera:
  # "pinhole" (tiny-renderer depth buffer, fast) or "equiangular" (ray casting, the paper's array)
  model: pinhole
  width: 176
  height: 144
  angular_resolution_deg: 0.23
  # Camera centre and the point it looks at, table frame: on the robot's side of the table,
  # behind and to the right of the workspace, along the lift's back-right approach
  # diagonal, 28 deg above the table, 1.24 m from the target. From there the arm, which
  # reaches in from its base at y = 0, and the hand's palm, above the object, do not hide a
  # lifted object (its fingers sit left and right of it in the image), and the region
  # x -0.17..0.27, y -0.28..0.28, z 0..0.22 (every spawn place, pushed 0.1 m, and a lifted
  # small object) lies at least 6 pixels inside the image.
  position: [-0.73, -0.77, 0.63]
  target: [0.04, 0.0, 0.05]
  near: 0.1
  far: 3.0
  # Zero-mean Gaussian range noise; the paper's variance 0.2, read as cm^2 (sigma = 4.5 mm).
  noise_variance_cm2: 0.2

# zstd level for the shard's Parquet file (range images dominate its size). Level 3 writes
# in half the time of level 9 for 4 % more bytes (23.6 kB per interaction, 1.0 GB at paper
# scale; benchmarks/bench_sim.py).
compression_level: 3
