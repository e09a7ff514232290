"""Multi-step planning in perceptual space, as in [29], with the network pruning the tree.

A node is a predicted state; its children are the (action, effect category) branches:
child state = the model's predicted next state (``aff.plan.model``), branch probability
p(e | o, a).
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
from typing import Callable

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


def _plan(model: OneStepModel, seq: tuple, states: tuple, cost: float, expanded: int) -> Plan:
    return Plan(tuple(model.actions[a] for a, _ in seq), tuple(int(e) for _, e in seq),
                np.stack(states), math.exp(-cost), expanded)


def best_first(model: OneStepModel, goal: Goal, origin: np.ndarray, start: np.ndarray,
               depth: int, threshold: float) -> Plan:
    """Most probable plan from ``start`` into ``goal`` (relative to ``origin``) of at most ``depth`` steps.

    Raises :class:`NoPlanFound` when none exists among the branches the threshold keeps.
    """
    _check(depth, threshold)
    start = np.asarray(start, dtype=float)
    model = model.given(origin, start)
    tie = itertools.count()
    heap = [(0.0, 0, (), next(tie), (start,))]  # (cost, depth, branches, tie, predicted states)
    expanded = 0
    while heap:
        # Nodes of equal cost and depth are popped together (their children all sort after
        # them) so that the model sees them as one batch: with the deterministic model every
        # node costs 0 and the search becomes breadth-first, one model call per level.
        batch = [heapq.heappop(heap)]
        while heap and heap[0][:2] == batch[0][:2]:
            batch.append(heapq.heappop(heap))
        for cost, d, seq, _, path in batch:
            if goal.reached(origin, path[-1]):
                return _plan(model, seq, path, cost, expanded)
        if batch[0][1] == depth:
            continue
        expanded += len(batch)
        probas, children = model.branches(np.stack([node[4][-1] for node in batch]))
        for (cost, d, seq, _, path), proba, child in zip(batch, probas, children):
            for a, e in zip(*np.nonzero(proba > threshold)):
                child_cost = cost + _branch_cost(float(proba[a, e]))
                if math.isfinite(child_cost):
                    heapq.heappush(heap, (child_cost, d + 1, seq + ((int(a), int(e)),), next(tie),
                                          (*path, child[a, e])))
    raise NoPlanFound(goal, depth, expanded, threshold)


def exhaustive(model: OneStepModel, goal: Goal, origin: np.ndarray, start: np.ndarray, depth: int) -> Plan:
    """The same answer as :func:`best_first` by expanding every branch of the depth-limited tree.

    Level by level, so that the model sees each level as one batch.
    """
    _check(depth, 0.0)
    model = model.given(np.asarray(origin, dtype=float), np.asarray(start, dtype=float))
    states = np.asarray(start, dtype=float)[None, :]
    costs = np.zeros(1)
    seqs: list[tuple] = [()]
    best = None  # (cost, depth, seq)
    expanded = 0
    for d in range(depth + 1):
        reached = np.asarray(goal.reached(origin, states), dtype=bool)
        for i in np.flatnonzero(reached & np.isfinite(costs)):
            key = (float(costs[i]), d, seqs[i])
            best = key if best is None or key < best else best
        open_ = np.flatnonzero(~reached)
        if d == depth or open_.size == 0:
            break
        expanded += open_.size
        proba, children = model.branches(states[open_])  # (n, A, E), (n, A, E, F)
        n_actions, n_effects = proba.shape[1:]
        with np.errstate(divide="ignore"):
            branch = -np.log(proba)
        costs = (costs[open_, None, None] + branch).reshape(-1)
        seqs = [seqs[i] + ((a, e),) for i in open_ for a in range(n_actions) for e in range(n_effects)]
        states = children.reshape(-1, states.shape[1])
    if best is None:
        raise NoPlanFound(goal, depth, expanded, None)
    path = [np.asarray(start, dtype=float)]  # the best plan's predicted states, again
    for a, e in best[2]:
        path.append(model.branches(path[-1][None, :])[1][0, a, e])
    return _plan(model, best[2], tuple(path), best[0], expanded)


def success_probability(model: OneStepModel, goal: Goal, origin: np.ndarray, start: np.ndarray,
                        actions: tuple[str, ...]) -> float:
    """Predicted probability that executing ``actions`` open-loop reaches the goal.

    Sums over every effect branch; execution stops as soon as the goal is reached.
    """
    model = model.given(np.asarray(origin, dtype=float), np.asarray(start, dtype=float))
    index = {a: i for i, a in enumerate(model.actions)}
    unknown = [a for a in actions if a not in index]
    if unknown:
        raise ValueError(f"actions {unknown} unknown to the model; expected some of {list(model.actions)}")

    def rec(state: np.ndarray, step: int) -> float:
        if goal.reached(origin, state):
            return 1.0
        if step == len(actions):
            return 0.0
        probas, children = model.branches(state[None, :])
        a = index[actions[step]]
        return sum(float(p) * rec(children[0, a, e], step + 1)
                   for e, p in enumerate(probas[0, a]) if p > 0.0)

    return rec(np.asarray(start, dtype=float), 0)


@dataclass(frozen=True)
class SequencePlan:
    """The action sequence most likely to reach the goal, over every effect branch."""

    actions: tuple[str, ...]
    probability: float  # its open-loop success probability (success_probability)
    expanded: int  # nodes expanded

    def __len__(self) -> int:
        return len(self.actions)


# Success probabilities equal to this many decimals tie: a sum over more branches can exceed
# the same sum over fewer by its rounding (1 + 7e-16 against 1.0 was seen), and would otherwise
# make a longer sequence, one that starts with a useless action, the better one.
_TIE_DECIMALS = 12


def most_likely_to_succeed(model: OneStepModel, goal: Goal, origin: np.ndarray, start: np.ndarray,
                           depth: int, discount: float = 1.0) -> SequencePlan:
    """The action sequence of at most ``depth`` actions with the highest probability of reaching
    the goal when executed open-loop (``success_probability``, summed over all effect branches,
    stopping at the goal), where :func:`best_first` follows the single most probable branch.

    Level by level over the whole tree: the probability mass that reaches the goal at level d
    is credited to the action prefix of length d; a sequence's success is the sum over its
    prefixes. Ties (to ``_TIE_DECIMALS``) go to shorter sequences, then to earlier actions. Raises
    :class:`NoPlanFound` when no sequence can reach the goal.

    ``discount`` < 1 ranks the sequences by their success discounted per step, the mass reaching
    the goal at step d counting ``discount ** (d - 1)``; the plan's ``probability`` stays its
    success probability. In the closed loop a goal reached sooner leaves actions to replan with
    when the model was wrong, and each further predicted step compounds the model's errors.
    """
    _check(depth, 0.0)
    if not 0.0 < discount <= 1.0:
        raise ValueError(f"discount must be in (0, 1], got {discount!r}")
    start = np.asarray(start, dtype=float)
    model = model.given(origin, start)
    n_actions = len(model.actions)
    if goal.reached(origin, start):
        return SequencePlan((), 1.0, 0)
    states, mass, prefix = start[None, :], np.ones(1), np.zeros(1, dtype=np.int64)  # prefix: base-A code
    credit: dict[tuple[int, ...], float] = {}  # action prefix -> mass reaching the goal at its last step
    expanded = 0
    for d in range(1, depth + 1):
        expanded += len(states)
        proba, children = model.branches(states)  # (n, A, E), (n, A, E, F)
        n, _, n_effects = proba.shape
        mass = (mass[:, None, None] * proba).reshape(-1)
        prefix = (prefix[:, None, None] * n_actions + np.arange(n_actions)[None, :, None]).repeat(n_effects, 2)
        prefix, states = prefix.reshape(-1), children.reshape(-1, states.shape[1])
        alive = mass > 0.0
        mass, prefix, states = mass[alive], prefix[alive], states[alive]
        reached = np.asarray(goal.reached(origin, states), dtype=bool)
        codes, inverse = np.unique(prefix[reached], return_inverse=True)
        for code, m in zip(codes, np.bincount(inverse, weights=mass[reached])):
            credit[_decode(int(code), d, n_actions)] = float(m)
        mass, prefix, states = mass[~reached], prefix[~reached], states[~reached]
        if not len(states):
            break
    if not credit:
        raise NoPlanFound(goal, depth, expanded, None)
    best, best_key, best_p = None, None, 0.0
    for seq in itertools.chain.from_iterable(itertools.product(range(n_actions), repeat=d)
                                             for d in range(1, depth + 1)):
        reached = [credit.get(seq[:k], 0.0) for k in range(1, len(seq) + 1)]
        p = sum(reached)
        value = sum(m * discount ** d for d, m in enumerate(reached))  # = p, bit for bit, at 1
        key = (-round(value, _TIE_DECIMALS), len(seq), seq)
        if p > 0.0 and (best_key is None or key < best_key):
            best, best_key, best_p = seq, key, p
    return SequencePlan(tuple(model.actions[a] for a in best), best_p, expanded)


def _decode(code: int, length: int, n_actions: int) -> tuple[int, ...]:
    digits = []
    for _ in range(length):
        code, a = divmod(code, n_actions)
        digits.append(a)
    return tuple(reversed(digits))


# model, goal, origin, start, depth -> a plan (``actions``, ``probability``); raises NoPlanFound
Search = Callable[[OneStepModel, Goal, np.ndarray, np.ndarray, int], "Plan | SequencePlan"]


@dataclass(frozen=True)
class PlanningPolicy:
    """How a planning policy of the closed loop plans (``aff.plan.closed_loop.Planning``): ``search``
    over the one-step model ``model``; ``judge``, the network model, scores its first plan."""

    model: OneStepModel
    judge: OneStepModel
    search: Search

    def plan(self, goal: Goal, origin: np.ndarray, state: np.ndarray, depth: int) -> "Plan | SequencePlan | None":
        try:
            return self.search(self.model, goal, origin, state, depth)
        except NoPlanFound:
            return None

    def score(self, goal: Goal, origin: np.ndarray, state: np.ndarray, actions: tuple[str, ...]) -> float:
        return success_probability(self.judge, goal, origin, state, actions)


def planner(model: str, threshold: float, discount: float) -> Search:
    """How a policy plans with one-step model ``model`` (``plan.models``): the paper's model with
    [29]'s most probable branch sequence, pruned at ``threshold``; the others (``conditioned``,
    ``local``, ``particles``, ``boosted``) with the action sequence most likely to succeed over
    every branch, its success discounted per step by ``discount``."""
    if model == "paper":
        return lambda m, goal, origin, start, depth: best_first(m, goal, origin, start, depth, threshold)
    return lambda m, goal, origin, start, depth: most_likely_to_succeed(m, goal, origin, start, depth, discount)
