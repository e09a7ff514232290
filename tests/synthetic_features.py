"""Synthetic features tables honouring the features contract, for tests and benchmarks.

Real features need the simulator and perception; these tables have the same columns
(``aff.data.features``) and a known structure: each of the seven object types has its
own size and shape histogram, and each action moves the object in a type-dependent way
(balls roll out of view when pushed, large objects cannot be lifted, ...), so that
categories, the network and the SVM baselines have something real to learn.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from aff.data.features import columns
from aff.data.shards import ACTIONS, OBJECT_TYPES

# half-extents (m) along x, y, z of each type, in OBJECT_TYPES order
_HALF = np.array([[.03, .03, .03], [.06, .06, .06], [.03, .03, .06], [.05, .05, .09],
                  [.03, .04, .03], [.06, .07, .05], [.06, .05, .08]])
_ROLLS = np.array([1, 1, 0, 0, 0, 0, 0], dtype=bool)
_LIFTABLE = np.array([1, 0, 1, 0, 1, 0, 1], dtype=bool)
# unit displacement (x, y, z) of each action
_MOVE = {"push_left": (0, .12, 0), "push_right": (0, -.12, 0), "push_forward": (.12, 0, 0), "lift": (0, 0, .15)}


def synthetic_features(n: int, seed: int = 0, n_bins: int = 18, test_fraction: float = 0.1,
                       noise: float = 0.005) -> pd.DataFrame:
    """``n`` interactions with uniform random object types and actions."""
    rng = np.random.default_rng(seed)
    shapes = np.random.default_rng(12345).dirichlet(np.full(2 * n_bins, 0.5), size=len(OBJECT_TYPES))
    obj = rng.integers(0, len(OBJECT_TYPES), n)
    act = rng.integers(0, len(ACTIONS), n)
    centre = np.column_stack([rng.uniform(.35, .65, n), rng.uniform(-.25, .25, n), _HALF[obj, 2]])
    init = _features(centre, obj, shapes, np.ones(n), rng, noise)

    move = np.array([_MOVE[a] for a in ACTIONS])[act] * rng.uniform(.7, 1.3, (n, 1))
    lift = np.array(ACTIONS)[act] == "lift"
    move[lift & ~_LIFTABLE[obj]] = 0.0
    gone = _ROLLS[obj] & ~lift & (rng.random(n) < 0.8)
    final = _features(centre + move, obj, shapes, (~gone).astype(float), rng, noise)

    ids = pd.DataFrame({"interaction_id": np.arange(n, dtype=np.int64), "action": np.array(ACTIONS)[act],
                        "split": np.where(rng.random(n) < test_fraction, "test", "train")})
    states = [pd.DataFrame(values, columns=columns(state, n_bins))
              for state, values in (("init", init), ("final", final), ("effect", final - init))]
    truth = pd.DataFrame({"object_type": np.array(OBJECT_TYPES)[obj]})
    return pd.concat([ids, *states, truth], axis=1)


def _features(centre, obj, shapes, visible, rng, noise) -> np.ndarray:
    half = _HALF[obj]
    position = np.column_stack([centre[:, 0] - half[:, 0], centre[:, 0] + half[:, 0],
                                centre[:, 1] - half[:, 1], centre[:, 1] + half[:, 1],
                                centre[:, 2] - half[:, 2], centre[:, 2] + half[:, 2]])
    position = position + rng.normal(0, noise, position.shape)
    shape = np.abs(shapes[obj] + rng.normal(0, 0.01, (len(obj), shapes.shape[1])))
    n_bins = shapes.shape[1] // 2
    shape[:, :n_bins] /= shape[:, :n_bins].sum(axis=1, keepdims=True)
    shape[:, n_bins:] /= shape[:, n_bins:].sum(axis=1, keepdims=True)
    # an object out of view has visibility 0 and zeros elsewhere
    return np.column_stack([visible, position, shape]) * visible[:, None]
