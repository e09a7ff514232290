# Planning with the learned affordances (issue 6), checked in the simulator.
# The sweep point whose categories and network the planner uses: by default the paper's
# (section 4.2: K = 7, bottleneck 3), the reference point of the sweep.
object_k: ${sweep.reference.object_k}
bottleneck: ${sweep.reference.bottleneck}
# Goal regions in feature space, each relative to the object's first perceived state:
# left / right / farther: centre moved at least distance_m to the robot's left / right /
# away from it; lifted: bottom at least lift_m higher; gone: no longer visible.
goals: [left, right, farther, lifted, gone]
distance_m: 0.15   # one push moves an object about 10 cm (sim.actions_params.push_distance): two are needed
lift_m: 0.05
# A state counts as "object visible" when its visibility feature is at least this.
visible_min: 0.5
# Longest plan searched, and the most actions an episode may execute.
depth: 3
# Search pruning: only (action, effect) branches with p(e | o, a) > threshold are expanded.
# `threshold` is used in the closed loop; `thresholds` for the search statistics.
threshold: 0.15
thresholds: [0.0, 0.15, 0.25, 0.33]
# Test-split start states per goal for the search statistics (no simulation).
search_states: 200
# Closed-loop episodes per goal and policy, each on a fresh random scene.
episodes: 50
# Re-plan from the perceived state after every executed action (else run the plan open-loop).
replan: true
