"""The lift's gradient-boosted trees answered by scikit-learn and by ``aff.plan.forest.FlatForest``.

    python benchmarks/bench_forest.py experiment=paper

Fits the trees of ``plan.boosted_actions`` as the ``boosted`` plan model does (on the plan
point's train split), then times ``predict_proba`` of each on batches of 1-100 train start
states, the sizes a search asks for, and checks that the two answers are the same bits.
Prints milliseconds per call. Needs the plan point's learning outputs.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import pandas as pd
import plan_point
from overrides_cli import key_values

from aff.data.shards import ACTIONS
from aff.learn.inputs import action_index, train_mask
from aff.plan.forest import FlatForest
from aff.plan.model import boosted_trees

BATCHES = (1, 5, 20, 100)


def _ms_per_call(predict, states: np.ndarray, calls: int = 30) -> float:
    start = time.perf_counter()
    for _ in range(calls):
        predict(states)
    return (time.perf_counter() - start) / calls * 1e3


def main(argv: list[str]) -> None:
    cfg, _, point = plan_point.from_argv(argv)
    df = point.features
    starts = point.starts()
    train = train_mask(df)
    rows = []
    for action in cfg.plan.boosted_actions:
        these = train & (action_index(df) == ACTIONS.index(action))
        model = boosted_trees().fit(starts[these], point.effect_labels[these])
        forest = FlatForest.of(model)
        # a small experiment may have fewer train starts than the largest batch: each size once, as it is
        for n in sorted({min(n, int(these.sum())) for n in BATCHES}):
            states = starts[these][:n]
            same = np.array_equal(model.predict_proba(states), forest.predict_proba(states))
            rows.append(dict(action=action, states=n, scikit_learn_ms=_ms_per_call(model.predict_proba, states),
                             flat_forest_ms=_ms_per_call(forest.predict_proba, states), same_bits=same))
    print(pd.DataFrame(rows).to_string(index=False, float_format="%.2f"))


if __name__ == "__main__":
    main(key_values(sys.argv[1:], __doc__))
