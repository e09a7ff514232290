"""The train/test split: stratified by action and object type, deterministic.

Each interaction gets a pseudo-random key from (seed, interaction_id) alone. The test
split holds round(test_fraction * n) interactions, shared among the (action,
object_type) strata in proportion to their sizes by the largest-remainder method (so
tiny data sets, whose strata are too small for a tenth each, still get a test split);
each stratum sends its interactions with the smallest keys. An interaction's split
therefore depends on the seed and on which interactions exist, never on row order or
perception settings.
"""

from __future__ import annotations

import math

import numpy as np

_MASK64 = (1 << 64) - 1


def split_labels(interaction_id: np.ndarray, action: np.ndarray, object_type: np.ndarray,
                 test_fraction: float, seed: int) -> np.ndarray:
    """'train' or 'test' per interaction (object array of str)."""
    n = len(interaction_id)
    strata, code = np.unique(np.char.add(np.char.add(action.astype(str), "\x00"), object_type.astype(str)),
                             return_inverse=True)
    key = _mix(np.asarray(interaction_id, dtype=np.int64).view(np.uint64), seed)
    order = np.lexsort((key, code))
    counts = np.bincount(code, minlength=len(strata))
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n) - starts[code[order]]
    n_test = _apportion(test_fraction, counts, tiebreak=np.minimum.reduceat(key[order], starts))
    return np.where(rank < n_test[code], "test", "train").astype(object)


def n_test_rows(fraction: float, n: int) -> int:
    """How many of ``n`` interactions the test split holds: round(fraction * n), halves up."""
    return math.floor(fraction * n + 0.5)


def _apportion(fraction: float, counts: np.ndarray, tiebreak: np.ndarray) -> np.ndarray:
    """Test places per stratum: floor of each quota, then one more for the strata with
    the largest remainders until round(fraction * total) are given.

    The remainders are floats: ones equal in exact arithmetic are ordered by their rounding
    error (0.2 x 1,536 leaves 0.20000000000004547, 0.2 x 1,501 leaves 0.19999999999998863),
    and only remainders equal as floats go by ``tiebreak``. Exact remainders would move test
    places between such strata, and with them every table learned on the split, so this
    stays; it is deterministic all the same."""
    quota = fraction * counts
    n_test = np.floor(quota).astype(np.int64)
    extra = n_test_rows(fraction, int(counts.sum())) - int(n_test.sum())
    if extra > 0:
        n_test[np.lexsort((tiebreak, -(quota - n_test)))[:extra]] += 1
    return n_test


def _mix(values: np.ndarray, seed: int) -> np.ndarray:
    """splitmix64 of value + seed * golden ratio: a stable, well-spread 64-bit key."""
    z = values + np.uint64((seed * 0x9E3779B97F4A7C15) & _MASK64)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))
