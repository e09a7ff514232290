"""Evaluation (paper sections 4.3-4.4): the network's and the SVMs' answers on the test
split, Tables 1-5, cluster quality against the simulator's ground truth, figures, the
sweep summary and the report.

- ``metrics``: scores on arrays (hit rate and set size of threshold sets, log-loss, ECE, NMI/ARI/purity)
- ``queries``: the paper's questions asked of a network on test rows
- ``tables``: Tables 1-5, network scores, confusion matrices as DataFrames; ``flat_metrics``
- ``figures``: the PNGs of one point
- ``point``: one sweep point from learning's outputs to tables, figures and metrics
- ``summary``, ``report``: the sweep summary and ``report.md``; ``paper_numbers``: the paper's tables
- ``tracking``: what goes into MLflow (via ``aff.track``); output names are in ``aff.paths``; ``config``: checks
"""
