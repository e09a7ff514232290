"""Goal-directed action selection and multi-step planning with learned affordances.

- ``goals``: goal regions in feature space (left / right / farther / lifted / gone).
- ``model``: the one-step model protocol and its network and deterministic (SVM) forms.
- ``search``: best-first planning in perceptual space as in [29], exhaustive search,
  open-loop success probability.
- ``learned``: a sweep point's learned models as one-step models.
- ``closed_loop``: plans executed and judged in the simulator.
- ``report`` / ``stage``: the planning tables, report section and MLflow run.
"""
