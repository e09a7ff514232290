"""Multi-step planning in perceptual space, as in [29], with the network pruning the tree.

A node is a predicted state; its children are the (action, effect category) branches:
child state = state + prototype effect of the category, branch probability p(e | o, a).
A plan is one branch sequence ending in the goal region; its probability is the product
of its branch probabilities. Best-first search on cost -log p pops nodes in order of
decreasing path probability, so the first goal node popped is the most probable plan
within the depth limit; pruning branches with p <= threshold is what shrinks the tree.
At threshold 0 only impossible branches are pruned, so the best plan is never lost
(``exhaustive`` is the check). Ties go to shorter plans, then to earlier actions/effects.
"""

from __future__ import annotations

import heapq
import itertools
import math
from dataclasses import dataclass

import numpy as np

from aff.plan.goals import Goal
from aff.plan.model import OneStepModel


class NoPlanFound(RuntimeError):
    def __init__(self, goal: Goal, depth: int, expanded: int, threshold: float | None):
        self.goal, self.depth, self.expanded, self.threshold = goal, depth, expanded, threshold
        pruning = "" if threshold is None else f" with branches p <= {threshold:g} pruned"
        super().__init__(f"no plan found within depth {depth} for goal {goal}{pruning} ({expanded} nodes expanded)")


@dataclass(frozen=True)
class Plan:
    actions: tuple[str, ...]
    effects: tuple[int, ...]  # predicted effect category of each step
    states: np.ndarray  # (len(actions) + 1, n_features): predicted states, the first is the start
    probability: float  # product of the branch probabilities
    expanded: int  # nodes expanded by the search that found it

    def __len__(self) -> int:
        return len(self.actions)


def _check(depth: int, threshold: float) -> None:
    if not (isinstance(depth, int) and depth >= 1):
        raise ValueError(f"depth must be an integer >= 1, got {depth!r}")
    if not 0.0 <= threshold <= 1.0:
        raise ValueError(f"threshold must be in [0, 1], got {threshold!r}")


def _branch_cost(p: float) -> float:
    # np.log, as in exhaustive(), so that equal plans get bit-equal costs in both searches
    return math.inf if p <= 0.0 else float(-np.log(p))


def _plan(model: OneStepModel, seq: tuple, start: np.ndarray, cost: float, expanded: int) -> Plan:
    states = [np.asarray(start, dtype=float)]
    for _, e in seq:
        states.append(states[-1] + model.prototypes[e])
    return Plan(tuple(model.actions[a] for a, _ in seq), tuple(int(e) for _, e in seq),
                np.stack(states), math.exp(-cost), expanded)


def best_first(model: OneStepModel, goal: Goal, origin: np.ndarray, start: np.ndarray,
               depth: int, threshold: float) -> Plan:
    """Most probable plan from ``start`` into ``goal`` (relative to ``origin``) of at most ``depth`` steps.

    Raises :class:`NoPlanFound` when none exists among the branches the threshold keeps.
    """
    _check(depth, threshold)
    start = np.asarray(start, dtype=float)
    tie = itertools.count()
    heap = [(0.0, 0, (), next(tie), start)]
    expanded = 0
    while heap:
        # Nodes of equal cost and depth are popped together (their children all sort after
        # them) so that the model sees them as one batch: with the deterministic model every
        # node costs 0 and the search becomes breadth-first, one model call per level.
        batch = [heapq.heappop(heap)]
        while heap and heap[0][:2] == batch[0][:2]:
            batch.append(heapq.heappop(heap))
        for cost, d, seq, _, state in batch:
            if goal.reached(origin, state):
                return _plan(model, seq, start, cost, expanded)
        if batch[0][1] == depth:
            continue
        expanded += len(batch)
        probas = model.effect_proba(np.stack([node[4] for node in batch]))
        for (cost, d, seq, _, state), proba in zip(batch, probas):
            for a, e in zip(*np.nonzero(proba > threshold)):
                child_cost = cost + _branch_cost(float(proba[a, e]))
                if math.isfinite(child_cost):
                    heapq.heappush(heap, (child_cost, d + 1, seq + ((int(a), int(e)),), next(tie),
                                          state + model.prototypes[e]))
    raise NoPlanFound(goal, depth, expanded, threshold)


def exhaustive(model: OneStepModel, goal: Goal, origin: np.ndarray, start: np.ndarray, depth: int) -> Plan:
    """The same answer as :func:`best_first` by expanding every branch of the depth-limited tree.

    Level by level, so that the model sees each level as one batch.
    """
    _check(depth, 0.0)
    states = np.asarray(start, dtype=float)[None, :]
    costs = np.zeros(1)
    seqs: list[tuple] = [()]
    best = None  # (cost, depth, seq)
    expanded = 0
    n_actions, n_effects = len(model.actions), len(model.prototypes)
    for d in range(depth + 1):
        reached = np.asarray(goal.reached(origin, states), dtype=bool)
        for i in np.flatnonzero(reached & np.isfinite(costs)):
            key = (float(costs[i]), d, seqs[i])
            best = key if best is None or key < best else best
        open_ = np.flatnonzero(~reached)
        if d == depth or open_.size == 0:
            break
        expanded += open_.size
        proba = model.effect_proba(states[open_])  # (n, A, E)
        with np.errstate(divide="ignore"):
            branch = -np.log(proba)
        costs = (costs[open_, None, None] + branch).reshape(-1)
        children = states[open_, None, None, :] + model.prototypes[None, None, :, :]  # (n, 1, E, F)
        states = np.broadcast_to(children, (open_.size, n_actions, n_effects, states.shape[1])).reshape(
            -1, states.shape[1])
        seqs = [seqs[i] + ((a, e),) for i in open_ for a in range(n_actions) for e in range(n_effects)]
    if best is None:
        raise NoPlanFound(goal, depth, expanded, None)
    return _plan(model, best[2], start, best[0], expanded)


def success_probability(model: OneStepModel, goal: Goal, origin: np.ndarray, start: np.ndarray,
                        actions: tuple[str, ...]) -> float:
    """Predicted probability that executing ``actions`` open-loop reaches the goal.

    Sums over every effect branch; execution stops as soon as the goal is reached.
    """
    index = {a: i for i, a in enumerate(model.actions)}
    unknown = [a for a in actions if a not in index]
    if unknown:
        raise ValueError(f"actions {unknown} unknown to the model; expected some of {list(model.actions)}")

    def rec(state: np.ndarray, step: int) -> float:
        if goal.reached(origin, state):
            return 1.0
        if step == len(actions):
            return 0.0
        proba = model.effect_proba(state[None, :])[0, index[actions[step]]]
        return sum(float(p) * rec(state + model.prototypes[e], step + 1)
                   for e, p in enumerate(proba) if p > 0.0)

    return rec(np.asarray(start, dtype=float), 0)
