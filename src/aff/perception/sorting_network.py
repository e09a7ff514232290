"""Window medians by selection networks: fixed sequences of elementwise min/max.

scipy's rank filter costs about a microsecond per pixel for a 5x5 window; running a
compare-exchange network over shifted copies of a whole stack of images is an order of
magnitude faster and exact. The k x k median is done in two networks:

1. sort each vertical run of k pixels (shared by the k windows that contain the run);
2. select the median of the k sorted columns of a window.

Both come from Batcher's odd-even merge sort on the next power of two of inputs (the
extra inputs are +inf, so they sort to the end and their comparators fold away). A
comparator whose outcome is already implied by what is known of the order of its two
values (the sorted columns, earlier comparators) is dropped, and so is every
comparator whose result never reaches a wanted output.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

Step = tuple[int, int, int, bool, bool, tuple[int, ...]]


def batcher_pairs(n: int) -> list[tuple[int, int]]:
    """Comparators (i < j: min to i, max to j) of Batcher's odd-even merge sort, n a power of 2."""
    pairs = []
    p = 1
    while p < n:
        k = p
        while k >= 1:
            for j in range(k % p, n - k, 2 * k):
                for i in range(min(k, n - j - k)):
                    if (i + j) // (2 * p) == (i + j + k) // (2 * p):
                        pairs.append((i + j, i + j + k))
            k //= 2
        p *= 2
    return pairs


@lru_cache(maxsize=None)
def program(n_inputs: int, chains: tuple[tuple[int, ...], ...] = (), rank: int | None = None
            ) -> tuple[tuple[Step, ...], tuple[int, ...]]:
    """Straight-line program that sorts ``n_inputs`` values, or selects the one of ``rank``.

    ``chains`` lists groups of inputs already known to be ascending. Returns the steps
    (a, b, slot, keep_min, keep_max, done) and the output slots (all ranks, or just
    ``rank``). Slots 0..n_inputs-1 hold the inputs; a step reads slots a and b, writes
    their min to ``slot`` and max to ``slot + 1`` (only those kept), after which the
    slots in ``done`` are never read again.
    """
    size = 1 << (n_inputs - 1).bit_length()
    n_slots = n_inputs + 2 * len(batcher_pairs(size))
    le = np.zeros((n_slots, n_slots), dtype=bool)   # le[a, b]: value a <= value b is known
    le[np.arange(n_slots), np.arange(n_slots)] = True
    for chain in chains:
        for i, a in enumerate(chain):
            le[a, list(chain[i:])] = True
    wires: list[int | None] = list(range(n_inputs)) + [None] * (size - n_inputs)  # None: +inf
    steps = []
    next_slot = n_inputs
    for i, j in batcher_pairs(size):
        a, b = wires[i], wires[j]
        if b is None or (a is not None and le[a, b]):
            continue                                 # already in order
        if a is None or le[b, a]:
            wires[i], wires[j] = b, a                # known to be reversed: relabel
            continue
        lo, hi = next_slot, next_slot + 1
        le[:, lo] = le[:, a] & le[:, b]
        le[lo, :] = le[a, :] | le[b, :]
        le[:, hi] = le[:, a] | le[:, b]
        le[hi, :] = le[a, :] & le[b, :]
        le[lo, lo] = le[hi, hi] = le[lo, hi] = True
        wires[i], wires[j] = lo, hi
        steps.append((a, b, lo))
        next_slot += 2
    outputs = tuple(wires[:n_inputs]) if rank is None else (wires[rank],)
    needed = set(outputs)
    kept = []
    for a, b, slot in reversed(steps):
        keep_min, keep_max = slot in needed, slot + 1 in needed
        if keep_min or keep_max:
            needed |= {a, b}
            kept.append((a, b, slot, keep_min, keep_max))
    kept.reverse()
    last_read = {}
    for k, (a, b, *_rest) in enumerate(kept):
        last_read[a] = last_read[b] = k
    done: list[list[int]] = [[] for _ in kept]
    for slot, k in last_read.items():
        if slot not in outputs:
            done[k].append(slot)
    return tuple(step + (tuple(d),) for step, d in zip(kept, done)), outputs


def run(steps: tuple[Step, ...], outputs: tuple[int, ...], values: list[np.ndarray]) -> list[np.ndarray]:
    """Execute a program on equally shaped arrays; returns the output arrays."""
    slots: dict[int, np.ndarray] = dict(enumerate(values))
    n_inputs = len(values)
    # arrays of slots never read again are written over (a quarter faster than allocating)
    spare: list[np.ndarray] = []
    for a, b, slot, keep_min, keep_max, done in steps:
        x, y = slots[a], slots[b]
        if keep_min:
            slots[slot] = np.minimum(x, y, out=spare.pop() if spare else None)
        if keep_max:
            slots[slot + 1] = np.maximum(x, y, out=spare.pop() if spare else None)
        for d in done:
            array = slots.pop(d)
            if d >= n_inputs:  # inputs may be views of the caller's data
                spare.append(array)
    return [slots[o] for o in outputs]


def window_median(padded: np.ndarray, size: int) -> np.ndarray:
    """size x size median of every window of a stack padded by size // 2 on both image
    axes (axes 1 and 2): (N, h + 2r, w + 2r, ...) -> (N, h, w, ...)."""
    h, w = padded.shape[1] - size + 1, padded.shape[2] - size + 1
    columns = run(*program(size), [padded[:, i:i + h] for i in range(size)])
    # window input j * size + i: rank i of column j, so each column is an ascending run
    # of neighbouring wires, which the merge sort's first stages then find in order
    chains = tuple(tuple(j * size + i for i in range(size)) for j in range(size))
    n = size * size
    inputs = [columns[i][:, :, j:j + w] for j in range(size) for i in range(size)]
    return run(*program(n, chains, (n - 1) // 2), inputs)[0]
