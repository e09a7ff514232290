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
  # joint angles of the retracted arm: folded up behind the camera, out of its view (rad)
  retract_joints: [0.0, -1.76, 0.0, -3.0, 0.0, 1.4, 0.785]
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
  # camera centre (above the robot, in front of its base) and the point it looks at, table frame
  position: [-0.40, 0.0, 0.75]
  target: [0.02, 0.0, 0.0]
  near: 0.1
  far: 3.0
  # Zero-mean Gaussian range noise; the paper's variance 0.2, read as cm^2 (sigma = 4.5 mm).
  noise_variance_cm2: 0.2

# zstd level for the shard's Parquet file (range images dominate its size)
compression_level: 9
