# The grid of sweep points: every object_k x bottleneck pair is one point
# (results/<exp>/sweep/object_k~K/bottleneck~B/, one MLflow run each).
object_k: [5, 7, 9]
bottleneck: [2, 3, 4]
# The paper's point (section 4.2: K = 7 object categories, a 3-d latent space):
# the report sets its tables beside the paper's numbers. Must be on the grid.
reference:
  object_k: 7
  bottleneck: 3
