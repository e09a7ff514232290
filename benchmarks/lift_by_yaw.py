"""Whether the planner's one-step model sees a small box's yaw where lifts turn from holding to failing.

    python benchmarks/lift_by_yaw.py experiment=paper [plan.prior_weight=10 ...]

A small box is lifted across its narrow side: a lift holds at 30-60 degrees of yaw (modulo 90) and
fails near 0 and 90, and a lift that fails turns the box on, most often past 90 degrees, to
0-10 degrees. Over the paper run's shards (the simulator's poses), this prints for the small
boxes' lifts:

- fresh drops, per split and band of start yaw: how often the lift held, and the boosted
  network's one-step p(lifted goal | start, lift), as the closed loop plans with it;
- the states after a lift that failed from beyond 76 degrees (both splits): the model's
  p(a second lift holds), per band of the yaw the box ended at;
- how far those states and fresh test starts lie from the nearest train start (Euclidean, over
  the 43 start features standardised by the train split).

The simulator's poses are read only to sort the rows; the model sees the features alone.
The measurement behind docs/planning-measurements.md, "What a second lift is worth". Needs the
plan point's outputs.
"""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd
import plan_point
from overrides_cli import key_values

from aff.data.shards import ACTIONS, read_shard
from aff.learn.inputs import action_index, train_mask
from aff.plan.goals import make_goals

BANDS = [0, 5, 10, 15, 20, 30, 45, 60, 70, 76, 80, 85, 90]  # degrees of yaw, modulo 90
FAILS_FROM = 76  # beyond it a lift from a fresh drop holds in a few per cent (the table printed here)


def _yaw(quaternions: np.ndarray) -> np.ndarray:
    """Yaw in degrees, modulo 90, of (x, y, z, w) quaternions of turns about the vertical (a box
    stands on its base: the simulator drops it so; a small tilt after an action is neglected)."""
    return np.degrees(2 * np.arctan2(quaternions[:, 2], quaternions[:, 3])) % 90


def _nearest(states: np.ndarray, train: np.ndarray) -> np.ndarray:
    mean, spread = train.mean(axis=0), train.std(axis=0)
    scale = np.where(spread > 0, spread, 1.0)
    z, q = (train - mean) / scale, (states - mean) / scale
    d2 = (q * q).sum(axis=1)[:, None] - 2 * q @ z.T + (z * z).sum(axis=1)[None, :]
    return np.sqrt(np.maximum(d2.min(axis=1), 0.0))


def main(argv: list[str]) -> None:
    cfg, exp, point = plan_point.from_argv(argv)
    model = point.one_step("boosted", cfg.plan).network_model
    df = point.features
    poses = pd.concat([read_shard(path, columns=["interaction_id", "object_type", "pose_before", "pose_after"])[0]
                       .to_pandas() for path in map(exp.shard, range(cfg.sim.n_shards))])
    poses = poses.set_index("interaction_id").reindex(df["interaction_id"])
    before = _yaw(np.stack(poses["pose_before"].to_numpy())[:, 3:])
    after = _yaw(np.stack(poses["pose_after"].to_numpy())[:, 3:])
    starts = point.starts()
    finals = starts + df[[f"effect_{n}" for n in point.layout.names]].to_numpy(float)
    lift = ACTIONS.index("lift")
    goal = make_goals(["lifted"], cfg.plan.distance_m, cfg.plan.lift_m, point.layout, cfg.plan.visible_min)[0]
    train = train_mask(df)
    lifts = (action_index(df) == lift) & (poses["object_type"] == "box_small").to_numpy()
    held = goal.reached(starts, finals)

    def p_lift(states: np.ndarray) -> np.ndarray:
        """The model's p(the lifted goal is reached | state, lift), one state at a time as the search asks."""
        out = []
        for s in states:
            proba, next_states = model.given(s, s).branches(s[None])
            out.append(float((proba[0, lift] * goal.reached(s, next_states[0, lift])).sum()))
        return np.array(out)

    for split, rows in (("train", train & lifts), ("test", ~train & lifts)):
        table = pd.DataFrame({"start yaw": pd.cut(before[rows], BANDS, right=False), "held": held[rows],
                              "model": p_lift(starts[rows])})
        print(f"\nsmall-box lifts from fresh drops, {split} split:")
        print(table.groupby("start yaw", observed=True).agg(n=("held", "size"), held=("held", "mean"),
                                                             model=("model", "mean")).round(3).to_string())
    failed = lifts & ~held & (before > FAILS_FROM)
    table = pd.DataFrame({"yaw after": pd.cut(after[failed], BANDS, right=False), "model": p_lift(finals[failed])})
    print(f"\nafter a failed lift from beyond {FAILS_FROM} degrees (both splits), the model's second lift:")
    print(table.groupby("yaw after", observed=True).agg(n=("model", "size"), model=("model", "mean"))
          .round(3).to_string())
    print("\nnearest train start, standardised features (quartiles):")
    for name, states in (("fresh small-box starts, test split", starts[~train & lifts]),
                         (f"after a failed lift from beyond {FAILS_FROM}, test split", finals[failed & ~train])):
        # a small experiment may have none (the smoke run has no small-box lift in its test split)
        quartiles = np.percentile(_nearest(states, starts[train]), [25, 50, 75]).round(2) if len(states) else "none"
        print(f"  {name} ({len(states)}): {quartiles}")


if __name__ == "__main__":
    main(key_values(sys.argv[1:], __doc__))
