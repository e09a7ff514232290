"""Goal-directed action selection and multi-step planning with learned affordances.

- ``goals``: goal regions in feature space (left / right / farther / lifted / gone).
- ``actions``: the robot's actions an episode may execute (``sim.actions``), and each goal's.
- ``model``: the one-step model protocol, its network and deterministic (SVM) forms, and
  the ``paper``, ``conditioned`` and ``local`` ways of predicting the next state.
- ``search``: best-first planning in perceptual space as in [29], exhaustive search, the
  action sequence most likely to succeed, open-loop success probability.
- ``learned``: a sweep point's learned models as one-step models.
- ``scenes``: the closed loop's scenes and the seeds that replay them.
- ``closed_loop``: plans executed and judged in the simulator.
- ``oracle``: what the scenes allow: every action sequence tried (an upper bound, not a
  policy), and the fixed policy.
- ``report`` / ``stage``: the planning tables, report section and MLflow run.
"""
