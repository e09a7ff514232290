"""How well each source of the planner's p(e | state, a) predicts what happened on the test split.

    python benchmarks/heldout_effect_proba.py experiment=paper [plan.neighbours=30 ...]

For every test-split interaction of each action, the effect category it ended in against
p(e | state, a) from its start state, as the ``particles`` and ``boosted`` one-step models
compute it (``aff.plan.model.Local``), both under the network's p(e | o, a) as a prior of
``plan.prior_weight``:

- ``neighbours``: the counts of the ``plan.neighbours`` train interactions nearest the state;
- ``trees``: gradient-boosted trees over the start state (``aff.plan.model.BoostedProba``),
  one per action, fitted on the train split.

Prints log-loss and accuracy per action: the measurement behind ``plan.boosted_actions``
(docs/planning-measurements.md, "Gradient-boosted trees for the lift"). Needs the plan point's
learning outputs.
"""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd
import plan_point
from overrides_cli import key_values
from sklearn.metrics import log_loss

from aff.data.shards import ACTIONS
from aff.learn.inputs import action_index, train_mask
from aff.plan.model import BoostedProba, Local


def _local(model) -> Local:
    while not isinstance(model, Local):
        model = model.base
    return model


def main(argv: list[str]) -> None:
    cfg, _, point = plan_point.from_argv(argv)
    plan = cfg.plan
    local = _local(point.one_step("particles", plan).network_model)
    df, labels = point.features, point.effect_labels
    starts = point.starts()
    actions = action_index(df)
    train, test = train_mask(df), (df["split"] == "test").to_numpy()
    n_effects = point.network.cardinality["effect"]
    trees = BoostedProba.fit(starts[train], labels[train], actions[train], dict(enumerate(ACTIONS)), n_effects)
    k, w = local.neighbours.k, local.prior_weight
    rows = []
    for a, action in enumerate(ACTIONS):
        these = test & (actions == a)
        x, y = starts[these], labels[these]
        prior, _ = local.base.branches(x)  # the network's p(e | o, a), the model below the neighbours
        near = local.neighbours(x).counts
        for source, counts in (("neighbours", near), ("trees", trees.counts(x, near, k))):
            p = (w * prior[:, a] + counts[:, a]) / (w + k)
            rows.append(dict(action=action, source=source, rows=len(y),
                             log_loss=log_loss(y, np.clip(p, 1e-12, 1.0), labels=range(n_effects)),
                             accuracy=float((p.argmax(axis=1) == y).mean())))
    print(pd.DataFrame(rows).to_string(index=False, float_format="%.4f"))


if __name__ == "__main__":
    main(key_values(sys.argv[1:], __doc__))
