"""One-step forward models: what an action does to an object, in perceptual space.

The planner sees every model through one small protocol: given a batch of state feature
vectors it returns, for every (action, effect category) branch, p(effect | state, action)
and the predicted next state. The Bayesian network gives a full
distribution; the SVM effect predictor of [29] gives a single category (probability 1).

The predicted next state (``plan.model``):

- ``paper``: the state plus the effect category's mean effect on the train split, whatever
  the object and action, as in [29] (``effect_prototypes``);
- ``conditioned``: the state plus the mean effect of the train interactions of the state's
  object category, the action and the effect category (``conditioned_effects``). A push
  that takes a box 10 cm and one that rolls a ball 40 cm are one effect category; only
  this tells them apart. The object keeps the category of the perceived start state along
  a predicted path (pushing a ball does not make it a box: re-categorising predicted states
  lets the position features change the category), and the prediction keeps to what the
  camera can see (``InView``): an object whose predicted centre lies beyond where any
  object was seen on the table (``seen_extent``) is not visible, and an object no longer
  visible has no next state. An object held up after a lift is predicted from where the
  hand puts it down before the next action, the state it was lifted from (``Released``), as
  the simulator does.

- ``local``: the conditioned model, with each branch's next state and probability taken from
  the train interactions of the action whose start states lie nearest the state (``Local``,
  ``NearestEffects``): what an action does then depends on the whole perceived state, its
  position and shape features, not only on its category, and so does what the next action can do.
- ``particles``: the local model, with the nearest neighbours' own effects as branches beside
  the categories' means (``Local.particles``): the next action is judged from where each of
  them went.
- ``boosted``: the particles model, with p(e | state, a) of some actions (``plan.boosted_actions``)
  from gradient-boosted trees over the start state in place of the neighbours' counts
  (``BoostedProba``): whether a lift holds turns on a few shape features that the neighbours,
  near in all 43 at once, do not weigh above the rest.

With ``paper`` the predicted state is categorised again before the next step, as in [29].
A search asks the model for the one that applies from its start state (``given``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Callable, Mapping, NamedTuple, Protocol

import numpy as np

from aff.data.features import VISIBILITY_FEATURE
from aff.learn.bayesnet import effect_table
from aff.plan.forest import FlatForest

if TYPE_CHECKING:
    from aff.plan.goals import FeatureLayout



class OneStepModel(Protocol):
    actions: tuple[str, ...]

    def branches(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For a batch of states (n, n_features): each branch's probability, shape (n, n_actions,
        n_branches), and its predicted next state, (n, n_actions, n_branches, n_features). The
        branches are the effect categories, p(e | state, a), followed by any of the model's own
        (``Local.particles``)."""

    def given(self, origin: np.ndarray, start: np.ndarray) -> "OneStepModel":
        """The model for a search from the perceived state ``start`` of an episode whose object was
        first seen as ``origin`` (resting on the table)."""


def effect_prototypes(effects: np.ndarray, labels: np.ndarray, n_effects: int) -> np.ndarray:
    """Mean effect vector of each effect category, shape (n_effects, n_features)."""
    effects = np.asarray(effects, dtype=float)
    labels = np.asarray(labels)
    if effects.ndim != 2 or labels.shape != (effects.shape[0],):
        raise ValueError(f"effects must be (n, features) with one label each; got {effects.shape} and {labels.shape}")
    counts = np.bincount(labels, minlength=n_effects)
    if len(counts) > n_effects:
        raise ValueError(f"effect label {labels.max()} out of range for {n_effects} effect categories")
    empty = np.flatnonzero(counts == 0)
    if empty.size:
        raise ValueError(f"effect categories {empty.tolist()} have no train interaction: no prototype effect")
    sums = np.zeros((n_effects, effects.shape[1]))
    np.add.at(sums, labels, effects)
    return sums / counts[:, None]


def conditioned_effects(effects: np.ndarray, labels: np.ndarray, objects: np.ndarray, actions: np.ndarray,
                        n_objects: int, n_actions: int, n_effects: int, min_count: int) -> np.ndarray:
    """Mean effect per (object category, action, effect category), (n_objects, n_actions, n_effects,
    n_features). A cell with fewer than ``min_count`` train interactions takes the mean of
    (action, effect category) over all objects, and failing that of the effect category."""
    effects = np.asarray(effects, dtype=float)
    labels, objects, actions = (np.asarray(v, dtype=int) for v in (labels, objects, actions))
    if not labels.shape == objects.shape == actions.shape == (effects.shape[0],):
        raise ValueError(f"effects must be (n, features) with one effect, object and action label each; got "
                         f"{effects.shape}, {labels.shape}, {objects.shape} and {actions.shape}")
    for name, values, n in (("object", objects, n_objects), ("action", actions, n_actions)):
        if values.size and not 0 <= values.min() <= values.max() < n:
            raise ValueError(f"{name} labels span [{values.min()}, {values.max()}]; expected [0, {n})")

    def means(keys: tuple, shape: tuple) -> tuple[np.ndarray, np.ndarray]:
        cell = np.ravel_multi_index(keys, shape)
        counts = np.bincount(cell, minlength=int(np.prod(shape)))
        sums = np.zeros((len(counts), effects.shape[1]))
        np.add.at(sums, cell, effects)
        mean = np.divide(sums, counts[:, None], out=np.zeros_like(sums), where=counts[:, None] > 0)
        return mean.reshape(*shape, -1), counts.reshape(shape)

    table = np.broadcast_to(effect_prototypes(effects, labels, n_effects), (n_objects, n_actions, n_effects,
                                                                            effects.shape[1]))
    by_action, count = means((actions, labels), (n_actions, n_effects))
    table = np.where((count >= min_count)[None, :, :, None], by_action[None], table)
    by_object, count = means((objects, actions, labels), (n_objects, n_actions, n_effects))
    return np.where((count >= min_count)[..., None], by_object, table)


def _per_branch(effects: np.ndarray, n_actions: int) -> np.ndarray:
    """(n_effects, F) or (n_objects, n_actions, n_effects, F) effects as the latter (a view)."""
    effects = np.asarray(effects, dtype=float)
    if effects.ndim == 2:
        return np.broadcast_to(effects, (1, n_actions, *effects.shape))
    if effects.ndim != 4 or effects.shape[1] != n_actions:
        raise ValueError(f"effect vectors have shape {effects.shape}; expected (effects, features) or "
                         f"(objects, {n_actions} actions, effects, features)")
    return effects


def _category_of(categorize: Callable[[np.ndarray], np.ndarray], start: np.ndarray):
    """A categoriser that gives every state the category of ``start``."""
    category = int(np.asarray(categorize(np.asarray(start, dtype=float)[None, :]))[0])
    return lambda states: np.full(len(states), category)


def _lookup(table: np.ndarray, categories: np.ndarray) -> np.ndarray:
    # a table shared by every object category has a single row
    return table[np.zeros(len(categories), dtype=int) if table.shape[0] == 1 else categories]


@dataclass
class NetworkModel:
    """p(e | o, a) of the affordance network, o the object category of the state.

    The network has only three discrete nodes, so p(e | o, a) is tabulated once for
    every (o, a) and a batch of states costs one categorisation. ``effects``: the effect
    vector of each branch, per effect category (n_effects, F) or per (o, a, e).
    """

    table: np.ndarray  # (n_objects, n_actions, n_effects)
    categorize: Callable[[np.ndarray], np.ndarray]  # (n, n_features) -> (n,) object categories
    effects: np.ndarray
    actions: tuple[str, ...]
    keep_category: bool = False  # predicted states keep the start state's category

    def __post_init__(self) -> None:
        self.table = np.asarray(self.table, dtype=float)
        if self.table.ndim != 3 or self.table.shape[1] != len(self.actions):
            raise ValueError(f"p(e | o, a) table has shape {self.table.shape}; expected (objects, "
                             f"{len(self.actions)} actions, effects)")
        self.effects = _per_branch(self.effects, len(self.actions))
        if self.table.shape[2] != self.effects.shape[2]:
            raise ValueError(f"{self.table.shape[2]} effect categories in the network but "
                             f"{self.effects.shape[2]} effect vectors")

    @classmethod
    def from_network(cls, network, n_objects: int, categorize, effects, actions,
                     keep_category: bool = False, action_states: np.ndarray | None = None) -> "NetworkModel":
        """Tabulate ``network.query("effect", {"object": o, "action": a})`` for all o, a;
        ``action_states`` are the network's states of ``actions`` (0, 1, ... by default)."""
        action_states = np.arange(len(actions)) if action_states is None else np.asarray(action_states)
        table = effect_table(network, n_objects, int(action_states.max()) + 1)[:, action_states]
        return cls(table, categorize, effects, tuple(actions), keep_category)

    def given(self, origin: np.ndarray, start: np.ndarray) -> "NetworkModel":
        return replace(self, categorize=_category_of(self.categorize, start)) if self.keep_category else self

    def branches(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = np.asarray(states, dtype=float)
        categories = np.asarray(self.categorize(states), dtype=int)
        return self.table[categories], states[:, None, None, :] + _lookup(self.effects, categories)


@dataclass
class DeterministicModel:
    """A single predicted effect category per (state, action), as the SVM of [29] gives;
    ``categorize`` is needed only when ``effects`` are per object category."""

    predict: Callable[[np.ndarray, np.ndarray], np.ndarray]  # (states (n, F), action index (n,)) -> (n,)
    effects: np.ndarray
    actions: tuple[str, ...]
    categorize: Callable[[np.ndarray], np.ndarray] | None = None
    keep_category: bool = False  # predicted states keep the start state's category (for ``effects``)

    def __post_init__(self) -> None:
        self.effects = _per_branch(self.effects, len(self.actions))
        if self.effects.shape[0] > 1 and self.categorize is None:
            raise ValueError("effect vectors per object category need the categorize function")

    def given(self, origin: np.ndarray, start: np.ndarray) -> "DeterministicModel":
        if not self.keep_category or self.categorize is None:
            return self
        return replace(self, categorize=_category_of(self.categorize, start))

    def branches(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = np.asarray(states, dtype=float)
        n, n_actions = len(states), len(self.actions)
        rows = np.repeat(states, n_actions, axis=0)
        predicted = np.asarray(self.predict(rows, np.tile(np.arange(n_actions), n)), dtype=int)
        proba = np.zeros((n * n_actions, self.effects.shape[2]))
        proba[np.arange(n * n_actions), predicted] = 1.0
        categories = (np.zeros(n, dtype=int) if self.categorize is None
                      else np.asarray(self.categorize(states), dtype=int))
        return proba.reshape(n, n_actions, -1), states[:, None, None, :] + _lookup(self.effects, categories)


_QUERY_CHUNK = 256


def nearest(d2: np.ndarray, k: int) -> np.ndarray:
    """(n, k) column indices of the k smallest entries of each row of ``d2``, in index order; of
    entries equal to the k-th smallest, the lowest indices.

    The k-th smallest value of a row (``np.partition``: a value, so the same whichever sorting
    code numpy picks for the CPU) bounds its k nearest, and a mask of the entries up to it gives
    them: 1.5 to 2.5 times as fast as taking ``np.argpartition``'s indices, which the closed loop
    spent a fifth of its time in (docs/planning-measurements.md, "Each search memoized").
    """
    n, m = d2.shape
    if k == m:
        return np.tile(np.arange(m), (n, 1))
    kth = np.partition(d2, k - 1, axis=1)[:, k - 1:k]
    within = d2 <= kth  # at least k per row, more where the k-th value recurs
    flat = np.flatnonzero(within)
    if len(flat) != n * k:  # ties at the k-th value: of its entries, those of lowest index
        tied = np.flatnonzero(np.count_nonzero(within, axis=1) != k)
        sub, at_kth = d2[tied], kth[tied]
        below, at = sub < at_kth, sub == at_kth
        room = k - below.sum(axis=1, keepdims=True)
        within[tied] = below | (at & (np.cumsum(at, axis=1) <= room))
        flat = np.flatnonzero(within)
    return (flat % m).reshape(n, k)


class Neighbourhood(NamedTuple):
    """What ``NearestEffects`` found for a batch of n states, per action (A) and effect category (E)."""

    counts: np.ndarray  # (n, A, E): how many of the k nearest ended in each category
    means: np.ndarray  # (n, A, E, F): their mean effect per category, zero where none did
    effects: np.ndarray  # (n, A, m, F): the effects of the m nearest (m = particles), nearest first
    labels: np.ndarray  # (n, A, m): their effect categories


@dataclass
class NearestEffects:
    """What the ``k`` train interactions of each action whose start states lie nearest a state did:
    how many ended in each effect category, and their mean effect per category.

    Distances are Euclidean over the standardised start features (each column scaled by its
    train-split spread), so position and shape count alike. Brute force over every train start
    state of the action: the planner asks for a few thousand states per search, and a k-d tree
    does no better than a matrix product in 43 dimensions.

    Of train starts at the same distance, the lower index counts (``nearest``): ``np.argpartition``
    broke such ties one way with numpy's AVX2 sorting and another without, and the synthetic
    world of ``tests/test_plan_models.py``, where half the queries meet a tie at the k-th
    distance, planned differently on two machines.
    """

    starts: tuple[np.ndarray, ...]  # per action: standardised train start states (n_a, F)
    norms: tuple[np.ndarray, ...]  # per action: their squared norms (n_a,), half a small batch's time if recomputed
    effects: tuple[np.ndarray, ...]  # per action: their effect vectors (n_a, F)
    labels: tuple[np.ndarray, ...]  # per action: their effect categories (n_a,)
    mean: np.ndarray  # (F,) standardisation
    scale: np.ndarray  # (F,)
    n_effects: int
    k: int

    @classmethod
    def fit(cls, starts: np.ndarray, effects: np.ndarray, labels: np.ndarray, actions: np.ndarray,
            n_actions: int, n_effects: int, k: int) -> "NearestEffects":
        starts, effects = np.asarray(starts, dtype=float), np.asarray(effects, dtype=float)
        labels, actions = np.asarray(labels, dtype=int), np.asarray(actions, dtype=int)
        if not starts.shape == effects.shape or not labels.shape == actions.shape == (len(starts),):
            raise ValueError(f"start states and effects must be (n, features) with one effect and action label "
                             f"each; got {starts.shape}, {effects.shape}, {labels.shape} and {actions.shape}")
        if labels.size and not 0 <= labels.min() <= labels.max() < n_effects:
            raise ValueError(f"effect labels span [{labels.min()}, {labels.max()}]; expected [0, {n_effects})")
        counts = np.bincount(actions, minlength=n_actions)
        if len(counts) > n_actions or counts.min() < k:
            raise ValueError(f"train interactions per action {counts.tolist()}: each of the {n_actions} actions "
                             f"needs at least k = {k} for its nearest neighbours")
        mean, spread = starts.mean(axis=0), starts.std(axis=0)
        scale = np.where(spread > 0, spread, 1.0)  # a constant feature counts for nothing
        z = (starts - mean) / scale
        by = [actions == a for a in range(n_actions)]
        # distances in float32, twice as fast; in float64 the paper run's closed loop is the same, episode for episode
        per_action = tuple(z[m].astype(np.float32) for m in by)
        return cls(per_action, tuple((x * x).sum(axis=1) for x in per_action), tuple(effects[m] for m in by),
                   tuple(labels[m] for m in by), mean, scale, n_effects, k)

    def __call__(self, states: np.ndarray, particles: int = 0) -> Neighbourhood:
        """For states (n, F): the ``k`` neighbours' counts and mean effects per effect category, and
        the effects and categories of the ``particles`` nearest of them (``Neighbourhood``)."""
        if not 0 <= particles <= self.k:
            raise ValueError(f"particles = {particles}: expected 0 to k = {self.k} of the nearest neighbours")
        z = ((np.asarray(states, dtype=float) - self.mean) / self.scale).astype(np.float32)
        n, n_actions, n_features = len(z), len(self.starts), self.mean.shape[0]
        counts = np.zeros((n, n_actions, self.n_effects))
        means = np.zeros((n, n_actions, self.n_effects, n_features))
        nearest_effects = np.zeros((n, n_actions, particles, n_features))
        nearest_labels = np.zeros((n, n_actions, particles), dtype=int)
        for a, (x, norms, effects, labels) in enumerate(zip(self.starts, self.norms, self.effects, self.labels)):
            for lo in range(0, n, _QUERY_CHUNK):  # a chunk's float32 distances: 8 MB for 7,500 starts
                q = z[lo:lo + _QUERY_CHUNK]
                # |q|^2 - 2 q.x + |x|^2, in place: temporaries of this size cost as much as the product
                # (-2 q is exact, so the product is the one of q, doubled and negated, bit for bit)
                d2 = (-2.0 * q) @ x.T
                d2 += norms[None, :]
                d2 += (q * q).sum(axis=1)[:, None]
                near = nearest(d2, self.k)  # (chunk, k)
                onehot = (labels[near][..., None] == np.arange(self.n_effects)).astype(float)  # (chunk, k, E)
                counts[lo:lo + len(q), a] = onehot.sum(axis=1)
                means[lo:lo + len(q), a] = np.einsum("qke,qkf->qef", onehot, effects[near])
                if particles:
                    order = np.argsort(np.take_along_axis(d2, near, axis=1), axis=1, kind="stable")[:, :particles]
                    first = np.take_along_axis(near, order, axis=1)  # (chunk, particles), nearest first
                    nearest_effects[lo:lo + len(q), a] = effects[first]
                    nearest_labels[lo:lo + len(q), a] = labels[first]
        means = np.divide(means, counts[..., None], out=means, where=counts[..., None] > 0)
        return Neighbourhood(counts, means, nearest_effects, nearest_labels)


BOOSTING_ROUNDS = 200  # boosting iterations of a boosted action's trees, as measured


def boosted_trees(rounds: int = BOOSTING_ROUNDS):
    """The unfitted classifier of one boosted action: ``rounds`` boosting iterations (the synthetic
    worlds of the tests need fewer than ``BOOSTING_ROUNDS``). Without early stopping nothing is
    drawn at random (its held-out split would be, and would switch itself on at 10,000 rows)."""
    from sklearn.ensemble import HistGradientBoostingClassifier

    return HistGradientBoostingClassifier(max_iter=rounds, early_stopping=False, random_state=0)


@dataclass
class BoostedProba:
    """p(e | state, a) of some actions from gradient-boosted trees over the start state
    (scikit-learn's ``HistGradientBoostingClassifier``, one per action, on the train split's raw
    start features), in place of the neighbours' counts of ``Local``: the trees pick the few
    features that decide an outcome, where the neighbours weigh all 43 alike. On the paper run's
    test-split lifts, under the network's prior, log-loss 0.35 against the neighbours' 0.48
    (``benchmarks/heldout_effect_proba.py``; docs/planning-measurements.md, "Gradient-boosted trees
    for the lift").
    """

    trees: Mapping[int, object]  # action index -> FlatForest of its fitted classifier (or a constant)
    n_effects: int

    @classmethod
    def fit(cls, starts: np.ndarray, labels: np.ndarray, actions: np.ndarray, boosted: Mapping[int, str],
            n_effects: int, rounds: int = BOOSTING_ROUNDS) -> "BoostedProba":
        """One classifier per action of ``boosted`` (action index -> name) over its rows
        (``boosted_trees(rounds)``), answering through a ``FlatForest``."""
        from sklearn.dummy import DummyClassifier

        starts, labels, actions = np.asarray(starts, dtype=float), np.asarray(labels, dtype=int), np.asarray(actions)
        trees = {}
        for a, name in boosted.items():
            rows = actions == a
            if not rows.any():
                raise ValueError(f"plan.boosted_actions: {name!r} has no train interactions to fit trees on "
                                 "(leave the action out, or plan with another model)")
            # All in one effect category (a small experiment's lifts, say): p = 1 on it is what
            # trees would learn, but scikit-learn's, fitted on one class, answer in two columns.
            if len(np.unique(labels[rows])) == 1:
                trees[a] = DummyClassifier(strategy="prior").fit(starts[rows], labels[rows])
            else:
                trees[a] = FlatForest.of(boosted_trees(rounds).fit(starts[rows], labels[rows]))
        return cls(trees, n_effects)

    def counts(self, states: np.ndarray, counts: np.ndarray, k: int) -> np.ndarray:
        """``counts`` (n, A, E) of the k neighbours, with the boosted actions' replaced by k p_trees(e | state, a)."""
        counts = counts.copy()
        for a, trees in self.trees.items():
            p = np.zeros((len(states), self.n_effects))
            p[:, trees.classes_] = trees.predict_proba(states)
            counts[:, a] = k * p
        return counts


class _OverBase:
    """A model over another, ``base`` (a dataclass field): its actions, and for a search from a
    start state, itself over the base's model for that start."""

    base: OneStepModel

    @property
    def actions(self) -> tuple[str, ...]:
        return self.base.actions

    def given(self, origin: np.ndarray, start: np.ndarray):
        return replace(self, base=self.base.given(origin, start))


@dataclass
class Local(_OverBase):
    """``base`` (the conditioned model) with what its prediction leaves out: where the object
    stands and what its shape features say. A branch's next state adds the mean effect of the
    nearest train interactions of the action that ended in its effect category
    (``NearestEffects``; ``base``'s where none did), so a push predicted for a ball near the
    table's edge is the push that such balls had, and what the next action can do depends on
    the state it predicts.

    ``prior_weight``: p(e | state, a) = (w p_base(e | state, a) + neighbours with e) / (w + k), the
    base's (the network's) estimate as a Dirichlet prior of weight w over the k neighbours' counts;
    None keeps the base's probabilities (the SVM's single predicted category).

    ``particles`` (m > 0, model ``particles``): the m nearest neighbours are branches of their
    own, after the E category branches: each goes where its own effect takes the state, with an
    equal share of its category's p(e | state, a); a category's branch keeps its probability only
    if none of the m ended in it. The mean effect of a category can land where none of its
    neighbours went: a push that turns half the objects one way and half the other is
    predicted to turn none, and a lift judged from there fails where it holds after each of them.

    ``boosted`` (model ``boosted``, with a ``prior_weight``): p(e | state, a) of its actions counts
    k p_trees(e | state, a) in place of the neighbours with e; the next states stay the neighbours'.
    """

    base: OneStepModel
    neighbours: NearestEffects
    prior_weight: float | None
    particles: int = 0
    boosted: BoostedProba | None = None

    def __post_init__(self) -> None:
        if self.boosted is not None and self.prior_weight is None:
            raise ValueError("boosted probabilities replace the neighbours' counts under the network's prior; "
                             "without a prior_weight (the SVM's single category) they would count for nothing")

    def branches(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = np.asarray(states, dtype=float)
        proba, children = self.base.branches(states)
        near = self.neighbours(states, self.particles)
        children = np.where(near.counts[..., None] > 0, states[:, None, None, :] + near.means, children)
        if self.prior_weight is not None:
            k = self.neighbours.k
            counts = near.counts if self.boosted is None else self.boosted.counts(states, near.counts, k)
            proba = (self.prior_weight * proba + counts) / (self.prior_weight + k)
        if not self.particles:
            return proba, children
        in_category = (near.labels[..., None] == np.arange(proba.shape[2])).sum(axis=2)  # (n, A, E) of the m
        share = np.take_along_axis(proba, near.labels, axis=2) / np.take_along_axis(in_category, near.labels, axis=2)
        proba = np.concatenate([np.where(in_category > 0, 0.0, proba), share], axis=2)
        return proba, np.concatenate([children, states[:, None, None, :] + near.effects], axis=2)


def _visible(states: np.ndarray, layout: "FeatureLayout", visible_min: float, lacking: str) -> np.ndarray:
    """The states whose object is visible; none is an error naming what is ``lacking`` then."""
    states = np.asarray(states, dtype=float)
    states = states[layout.column(states, VISIBILITY_FEATURE) >= visible_min]
    if not len(states):
        raise ValueError(f"no visible object in the states: no {lacking} seen")
    return states


def seen_extent(init_states: np.ndarray, final_states: np.ndarray, layout: "FeatureLayout",
                visible_min: float) -> dict[str, float]:
    """x_min, x_max, y_min, y_max of the perceived centres of every visible object in these
    states: where objects have been seen on the table.

    An object falls when its true centre passes the table's edge, and the perceived centre
    of a partly seen object lies a centimetre or two nearer the middle (the camera sees its
    near side), so the table's own edge would predict falls a push too late.
    """
    states = np.concatenate([np.asarray(init_states, dtype=float), np.asarray(final_states, dtype=float)])
    states = _visible(states, layout, visible_min, "extent of the table")
    x, y = layout.centre(states, "x"), layout.centre(states, "y")
    return {"x_min": float(x.min()), "x_max": float(x.max()), "y_min": float(y.min()), "y_max": float(y.max())}


@dataclass
class InView(_OverBase):
    """``base``'s predictions kept to what the camera can see.

    A predicted state whose object centre lies outside ``extent`` (``seen_extent``) gets
    visibility 0 (the data's vanished objects have 0 in every non-shape feature but the
    shape's). A state whose object is not visible has no branches (probability 0): an
    episode ends when the object is lost.
    """

    base: OneStepModel
    layout: "FeatureLayout"
    extent: Mapping  # x_min, x_max, y_min, y_max of object centres, table frame
    visible_min: float

    def branches(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = np.asarray(states, dtype=float)
        proba, children = self.base.branches(states)
        vis = self.layout.names.index(VISIBILITY_FEATURE)
        proba = np.where((states[:, vis] < self.visible_min)[:, None, None], 0.0, proba)
        ext = self.extent
        x, y = self.layout.centre(children, "x"), self.layout.centre(children, "y")
        outside = (x < ext["x_min"]) | (x > ext["x_max"]) | (y < ext["y_min"]) | (y > ext["y_max"])
        children = children.copy()
        children[..., vis] = np.where(outside, 0.0, children[..., vis])
        return proba, children


def rest_ceiling(init_states: np.ndarray, layout: "FeatureLayout", visible_min: float) -> float:
    """The highest z_min of any visible object in these start states: every start rests on the
    table, so an object seen higher than that is held up by the hand (``Released``)."""
    return float(layout.column(_visible(init_states, layout, visible_min, "rest height"), "z_min").max())


@dataclass
class Released(_OverBase):
    """``base`` with the hand letting go of a lifted object before the next action, as the
    simulator does (``aff.sim.actions.release``: the hand goes straight down by the lift's
    height, puts the object back where it was lifted from and opens).

    A state whose object's z_min lies above ``ceiling`` (``rest_ceiling`` of the train split's
    start states) is held, and ``base`` predicts every action from it as from where the release
    leaves the object:
    - a held state that this model predicted: the state its lift started from;
    - a held start (a search after a real lift): the start with its z features lowered so that
      z_min is the rest height of the search's ``origin`` (``given``: the object as first seen,
      on the table); its other features stay as the camera saw them in the hand.

    Without this a held object is judged from neighbours and a category of states that never
    occur at rest: a small ball held up is categorised as a large one that rolls off under any
    action, and a lift from the hand is predicted to raise it out of view. With only the
    lowering, a predicted held state keeps the shape features seen in the hand, whose
    neighbours made a lift look like a good first step towards a push goal.
    """

    base: OneStepModel
    layout: "FeatureLayout"
    ceiling: float
    rest: float = float("nan")  # z_min of the origin, set by ``given``
    _lifted_from: dict = field(default_factory=dict)  # predicted held state (bytes) -> the state lifted

    def given(self, origin: np.ndarray, start: np.ndarray) -> "Released":
        rest = float(self.layout.column(origin, "z_min"))
        start = Released(self.base, self.layout, self.ceiling, rest).release(np.asarray(start, dtype=float)[None])[0]
        return Released(self.base.given(origin, start), self.layout, self.ceiling, rest)

    def _z(self) -> tuple[int, int]:
        return self.layout.names.index("z_min"), self.layout.names.index("z_max")

    def release(self, states: np.ndarray) -> np.ndarray:
        """``states`` with each held object where the release leaves it (a copy)."""
        if np.isnan(self.rest):
            raise RuntimeError("Released needs the search's origin for the rest height: call given(origin, start)")
        states = np.array(states, dtype=float)
        z_min, z_max = self._z()
        for i in np.flatnonzero(states[:, z_min] > self.ceiling):
            before = self._lifted_from.get(states[i].tobytes())
            if before is None:
                drop = max(states[i, z_min] - self.rest, 0.0)
                states[i, z_min] -= drop
                states[i, z_max] -= drop
            else:
                states[i] = before
        return states

    def branches(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        released = self.release(states)
        proba, children = self.base.branches(released)
        for i, a, b in zip(*np.nonzero(children[..., self._z()[0]] > self.ceiling)):
            self._lifted_from[children[i, a, b].tobytes()] = released[i]
        return proba, children


@dataclass
class Memoized(_OverBase):
    """``base`` remembering its answer for every state it was asked about, within one search start.

    A closed-loop planning step searches from a state and then scores the plan it found from
    the same state (``aff.plan.search.PlanningPolicy``); the search statistics plan from one
    start with several thresholds and exhaustively. Their trees share most nodes, and the
    nearest-neighbour queries (or, for the paper's model, categorising a node) are most of a
    search's cost. Under ``Released`` a lift's held branches are all expanded from the state
    they were lifted from, asked once.

    ``given(origin, start)`` returns the memo of the model given them, the same one while they
    stay the same; other ones start a new memo, so the answers of one start are kept only
    until the next.
    """

    base: OneStepModel
    _seen: dict = field(default_factory=dict)  # state bytes -> (p(e | state, a), next states)
    _start: tuple | None = None  # the (origin, start) bytes this memo's base was given
    _last: "Memoized | None" = None  # the memo of the (origin, start) last asked for

    def given(self, origin: np.ndarray, start: np.ndarray) -> "Memoized":
        key = (np.asarray(origin, dtype=float).tobytes(), np.asarray(start, dtype=float).tobytes())
        if key == self._start:  # a search given what its model was given is the same search
            return self
        if self._last is None or self._last._start != key:
            # no reference back: the last start's memo is freed as soon as it is replaced
            self._last = Memoized(self.base.given(origin, start), _start=key)
        return self._last

    def branches(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = np.asarray(states, dtype=float)
        keys = [row.tobytes() for row in states]
        new = {key: i for i, key in enumerate(keys) if key not in self._seen}  # one row per new state
        if new:
            proba, children = self.base.branches(states[list(new.values())])
            for j, key in enumerate(new):
                self._seen[key] = (proba[j], children[j])
        answers = [self._seen[key] for key in keys]
        return np.stack([a[0] for a in answers]), np.stack([a[1] for a in answers])
