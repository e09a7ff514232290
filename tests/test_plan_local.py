"""The local one-step model (``aff.plan.model.NearestEffects``, ``Local``): neighbour counts and
means by hand, the network as a Dirichlet prior, and a synthetic world whose answer is known,
where what a push does to an object's shape decides whether it can be lifted next."""

import numpy as np
import pytest

from aff.plan.goals import Goal
from aff.plan.model import (
    BoostedProba,
    InView,
    Local,
    Memoized,
    NearestEffects,
    NetworkModel,
    conditioned_effects,
    nearest,
    seen_extent,
)
from test_plan_core import ACTIONS, LAYOUT, closed_loop, shift, state


def test_nearest_effects_count_and_average_the_k_nearest_starts_of_each_action_by_hand():
    # 1-d states; action 0 starts at 0, 1, 10 (effects 1, 2, 3; categories 0, 1, 1), action 1 at 5, 6
    starts = np.array([[0.0], [1.0], [10.0], [5.0], [6.0]])
    effects = np.array([[1.0], [2.0], [3.0], [7.0], [8.0]])
    labels = np.array([0, 1, 1, 0, 0])
    actions = np.array([0, 0, 0, 1, 1])
    near = NearestEffects.fit(starts, effects, labels, actions, n_actions=2, n_effects=2, k=2)
    counts, means, nearest, nearest_labels = near(np.array([[0.2], [9.0]]), particles=2)
    assert counts.shape == (2, 2, 2) and means.shape == (2, 2, 2, 1)
    # the particles: the same two neighbours' own effects and categories, nearest first
    assert nearest[0, 0, :, 0].tolist() == [1.0, 2.0] and nearest_labels[0, 0].tolist() == [0, 1]
    assert nearest[1, 0, :, 0].tolist() == [3.0, 2.0] and nearest_labels[1, 0].tolist() == [1, 1]
    assert near(np.array([[9.0]])).effects.shape == (1, 2, 0, 1)  # none asked for
    with pytest.raises(ValueError, match=r"particles = 3: expected 0 to k = 2"):
        near(np.array([[9.0]]), particles=3)
    assert counts[0, 0].tolist() == [1, 1] and means[0, 0, :, 0].tolist() == [1.0, 2.0]  # starts 0 and 1
    assert counts[1, 0].tolist() == [0, 2] and means[1, 0, :, 0].tolist() == [0.0, 2.5]  # starts 10 and 1
    assert counts[0, 1].tolist() == [2, 0] and means[0, 1, 0, 0] == 7.5  # action 1 has only two
    with pytest.raises(ValueError, match=r"train interactions per action \[3, 2\]: each of the 2 actions needs "
                                         r"at least k = 3"):
        NearestEffects.fit(starts, effects, labels, actions, n_actions=2, n_effects=2, k=3)
    with pytest.raises(ValueError, match=r"effect labels span \[0, 1\]; expected \[0, 1\)"):
        NearestEffects.fit(starts, effects, labels, actions, n_actions=2, n_effects=1, k=2)


def test_nearest_breaks_ties_at_the_kth_distance_by_the_lowest_index():
    d2 = np.array([[3.0, 1.0, 2.0, 1.0, 1.0],
                   [0.5, 2.0, 2.0, 2.0, 0.1]])
    assert nearest(d2, 2).tolist() == [[1, 3], [0, 4]]
    assert nearest(d2, 3).tolist() == [[1, 3, 4], [0, 1, 4]]  # row 2: the first of three tied at 2.0
    # on many ties: the k of a stable sort (which is unique), whatever order the row's values come in
    rng = np.random.default_rng(0)
    d2 = rng.integers(0, 6, size=(50, 40)).astype(float)
    for k in (1, 7, 40):
        stable = np.sort(np.argsort(d2, axis=1, kind="stable")[:, :k], axis=1)
        assert np.array_equal(nearest(d2, k), stable)


def test_nearest_effects_take_tied_neighbours_by_train_order():
    # three starts of action 0 at the same distance from the query (standardised: the mean is 0,
    # so +-1 stay each other's negatives): the first two of them count
    starts = np.array([[1.0], [-1.0], [1.0], [-1.0], [0.0]])
    effects = np.array([[1.0], [2.0], [3.0], [7.0], [8.0]])
    labels = np.array([0, 1, 1, 0, 0])
    actions = np.array([0, 0, 0, 1, 1])
    near = NearestEffects.fit(starts, effects, labels, actions, n_actions=2, n_effects=2, k=2)
    counts, means, nearest_effects, _ = near(np.array([[0.0]]), particles=2)
    assert counts[0, 0].tolist() == [1, 1] and means[0, 0, :, 0].tolist() == [1.0, 2.0]
    assert nearest_effects[0, 0, :, 0].tolist() == [1.0, 2.0]


def _three_starts(k):
    """Every action tried from x = 0, 0.01 (moved 5 and 7 cm: effect 0) and 0.3 (nothing: effect 1);
    the network gives both effects 0.5 and its prototypes are 10 cm and nothing."""
    starts = np.stack([state(x=0.0), state(x=0.01), state(x=0.3)] * len(ACTIONS))
    actions = np.repeat(np.arange(len(ACTIONS)), 3)
    labels = np.tile([0, 0, 1], len(ACTIONS))
    effects = np.stack([shift(dy=0.05), shift(dy=0.07), shift()] * len(ACTIONS))
    near = NearestEffects.fit(starts, effects, labels, actions, len(ACTIONS), 2, k=k)
    table = np.full((1, len(ACTIONS), 2), 0.5)
    network = NetworkModel(table, lambda s: np.zeros(len(s), dtype=int), np.stack([shift(dy=0.1), shift()]), ACTIONS)
    return network, near


def test_local_takes_the_network_as_a_prior_over_the_neighbours_counts():
    network, near = _three_starts(k=2)
    proba, children = Local(network, near, prior_weight=2.0).branches(state(x=0.0)[None])
    # both neighbours (x = 0, 0.01) moved 5 and 7 cm: (2 * 0.5 + 2) / 4 and (2 * 0.5 + 0) / 4
    assert proba[0, 0].tolist() == pytest.approx([0.75, 0.25])
    moved = LAYOUT.centre(children[0, 0], "y")
    assert moved[0] == pytest.approx(0.06)  # the neighbours' mean effect
    assert moved[1] == pytest.approx(0.0)   # no neighbour had effect 1: the network's own prototype
    kept, _ = Local(network, near, prior_weight=None).branches(state(x=0.0)[None])
    assert kept[0, 0].tolist() == [0.5, 0.5]


def test_particles_split_each_category_over_its_nearest_neighbours_by_hand():
    network, near = _three_starts(k=3)
    proba, children = Local(network, near, prior_weight=3.0, particles=2).branches(state(x=0.0)[None])
    # p(e | state, a) = ((3 * 0.5 + 2) / 6, (3 * 0.5 + 1) / 6); the 2 nearest (x = 0, 0.01) are both of
    # category 0: its branch gives its probability to them, half each; category 1 keeps its own
    assert proba.shape == (1, len(ACTIONS), 4) and children.shape == (1, len(ACTIONS), 4, len(LAYOUT.names))
    assert proba[0, 0].tolist() == pytest.approx([0.0, 2.5 / 6, 3.5 / 12, 3.5 / 12])
    assert proba[0].sum(axis=1) == pytest.approx(np.ones(len(ACTIONS)))
    moved = LAYOUT.centre(children[0, 0], "y")
    assert moved[2:] == pytest.approx([0.05, 0.07])  # each particle its own effect, not their mean 0.06
    assert moved[1] == pytest.approx(0.0)  # category 1: its one neighbour's (x = 0.3) mean effect


# --------------------------------------------------------------- a world with handles

HANDLE = LAYOUT.names.index("polar_01")  # +1: the handle faces away from the hand, the grasp holds


class HandleWorld:
    """A box whose handle decides a lift: it holds (6 cm up) only with the handle turned away
    (polar_01 = +1). A push moves the box 10 cm; pushing it to the left turns the handle away,
    the other pushes leave it. Effect categories: 0-2 moved by push_left / push_right /
    push_forward, 3 lifted, 4 nothing."""

    DIRECTION = {"push_left": (0.0, 1.0), "push_right": (0.0, -1.0), "push_forward": (1.0, 0.0)}

    def __init__(self, start):
        self.state = np.array(start, dtype=float)

    def effect(self, action):
        if action == "lift":
            return (3, shift(dz=0.06)) if self.state[HANDLE] > 0 else (4, shift())
        dx, dy = (0.10 * d for d in self.DIRECTION[action])
        e = shift(dx=dx, dy=dy)
        if action == "push_left":
            e[HANDLE] = 1.0 - self.state[HANDLE]
        return ACTIONS.index(action), e

    def execute(self, action):
        self.state = self.state + self.effect(action)[1]

    def object_pose(self):
        return (LAYOUT.centre(self.state, "x"), LAYOUT.centre(self.state, "y"), 0.0, 0.0, 0.0, 0.0, 1.0)


# the shape features that no world here reads (all but the kind and the handle)
SILENT = [i for i, n in enumerate(LAYOUT.names) if n.startswith(("polar_", "azimuth_")) and n not in ("polar_00", "polar_01")]


def _box(rng, handles=(-1.0, 1.0), noise=0.0):
    """A box with one of ``handles``; ``noise``: the spread of the silent shape features, which
    no action changes and no outcome depends on."""
    s = state(x=float(rng.uniform(-0.2, 0.2)), y=float(rng.uniform(-0.2, 0.2)), kind=1.0)
    s[HANDLE] = float(rng.choice(handles))
    s[SILENT] = noise * rng.standard_normal(len(SILENT))
    return s


def _handle_models(world=HandleWorld, handles=(-1.0, 1.0), noise=0.0):
    rng = np.random.default_rng(0)
    rows = [(ACTIONS.index(a), *world(start).effect(a), start)
            for start in [_box(rng, handles, noise) for _ in range(400)] for a in ACTIONS]
    actions, labels = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
    effects, starts = np.stack([r[2] for r in rows]), np.stack([r[3] for r in rows])
    objects = np.zeros(len(rows), dtype=int)  # one object category: the network cannot tell the handles apart
    counts = np.zeros((1, len(ACTIONS), 5))
    np.add.at(counts, (objects, actions, labels), 1)
    one = lambda s: np.zeros(len(s), dtype=int)  # noqa: E731
    network = NetworkModel(counts / counts.sum(axis=2, keepdims=True), one,
                           conditioned_effects(effects, labels, objects, actions, 1, len(ACTIONS), 5, min_count=5),
                           ACTIONS, keep_category=True)
    extent = seen_extent(starts, starts + effects, LAYOUT, visible_min=0.5)
    near = NearestEffects.fit(starts, effects, labels, actions, len(ACTIONS), 5, k=15)
    trees = BoostedProba.fit(starts, labels, actions, {ACTIONS.index("lift"): "lift"}, 5, rounds=20)
    return {"conditioned": InView(network, LAYOUT, extent, 0.5),
            "local": InView(Local(network, near, prior_weight=5.0), LAYOUT, extent, 0.5),
            "particles": InView(Local(network, near, prior_weight=5.0, particles=5), LAYOUT, extent, 0.5),
            # memoized as in the plan job: the trees' predictions cost a millisecond a call
            "boosted": InView(Memoized(Local(network, near, prior_weight=5.0, particles=5, boosted=trees)), LAYOUT,
                              extent, 0.5)}


GOALS = [Goal("left", 0.15, LAYOUT), Goal("right", 0.15, LAYOUT), Goal("farther", 0.15, LAYOUT),
         Goal("lifted", 0.05, LAYOUT)]


def test_the_local_model_turns_the_handle_before_lifting_and_loses_nothing_elsewhere():
    rng = np.random.default_rng(1)
    starts = [_box(rng) for _ in range(40)]
    models = _handle_models()
    success, first = closed_loop({k: models[k] for k in ("conditioned", "local")}, HandleWorld, starts, GOALS)
    for goal in GOALS:
        assert success["local", goal.kind] >= success["conditioned", goal.kind], (goal.kind, success)
    # every box can be lifted, after a push to the left when its handle faces the hand
    assert success["local", "lifted"] == 1.0
    assert success["conditioned", "lifted"] == pytest.approx(np.mean([s[HANDLE] > 0 for s in starts]))
    turned = [a for a, s in zip(first["local", "lifted"], starts) if s[HANDLE] < 0]
    assert turned and all(a == ("push_left",) for a in turned)


class TwoWayHandleWorld(HandleWorld):
    """HandleWorld, but the lift holds with the handle turned to either side (polar_01 = +1 or
    -1) and fails with it facing the hand (0). A push to the left turns a facing handle to one
    side or the other, by the box's position to the millimetre: the mean of such pushes turns
    it nowhere, and a lift judged from that mean fails where it holds after every one of them."""

    def effect(self, action):
        if action == "lift":
            return (3, shift(dz=0.06)) if abs(self.state[HANDLE]) > 0.5 else (4, shift())
        category, e = super().effect(action)
        if action == "push_left":
            side = 1.0 if round(LAYOUT.centre(self.state, "x") * 1000) % 2 == 0 else -1.0
            e[HANDLE] = (side if self.state[HANDLE] == 0.0 else self.state[HANDLE]) - self.state[HANDLE]
        return category, e


def test_particles_turn_the_handle_either_way_before_lifting_where_the_mean_turns_it_nowhere():
    handles = (-1.0, 0.0, 1.0)
    rng = np.random.default_rng(1)
    starts = [_box(rng, handles) for _ in range(20)]
    models = _handle_models(TwoWayHandleWorld, handles)
    success, first = closed_loop({k: models[k] for k in ("local", "particles")}, TwoWayHandleWorld, starts, GOALS)
    for goal in GOALS:
        assert success["particles", goal.kind] >= success["local", goal.kind], (goal.kind, success)
    facing = [s[HANDLE] == 0.0 for s in starts]
    assert success["particles", "lifted"] == 1.0
    # the mean of the neighbours' pushes leaves some facing handles facing, so the lift is not planned after them
    assert success["local", "lifted"] < 1.0
    assert all(a == ("push_left",) for a, f in zip(first["particles", "lifted"], facing) if f)


class SpoilingHandleWorld(HandleWorld):
    """HandleWorld, but a lift that fails knocks the box on its side (polar_01 = -2), from where
    no push turns the handle away and no lift holds: the first choice decides, as for the pitchers
    of the closed loop (docs/planning-measurements.md, "Is the pitchers' push luck?")."""

    def effect(self, action):
        category, e = super().effect(action)
        if action == "lift" and category == 4:
            e[HANDLE] = -2.0 - self.state[HANDLE]
        elif action == "push_left" and self.state[HANDLE] < -1.5:
            e[HANDLE] = 0.0
        return category, e


def test_boosted_trees_find_the_handle_among_silent_features_where_the_neighbours_cannot():
    # 34 silent shape features: two boxes differ more in them than in the handle
    # (+-1), so the nearest neighbours hold both handles alike and a lift looks as good from either
    rng = np.random.default_rng(1)
    starts = [_box(rng, noise=1.0) for _ in range(30)]
    models = _handle_models(SpoilingHandleWorld, noise=1.0)
    success, first = closed_loop({k: models[k] for k in ("particles", "boosted")}, SpoilingHandleWorld, starts,
                                 GOALS)
    for goal in GOALS:
        assert success["boosted", goal.kind] >= success["particles", goal.kind], (goal.kind, success)
    facing = [s[HANDLE] < 0 for s in starts]
    assert success["boosted", "lifted"] == 1.0
    # the particles model lifts first where the handle faces the hand, for some of them
    assert success["particles", "lifted"] < 1.0
    # it never lifts a box whose handle faces the hand before turning it
    assert all(a != ("lift",) for a, f in zip(first["boosted", "lifted"], facing) if f)
    assert any(a == ("lift",) for a, f in zip(first["particles", "lifted"], facing) if f)


def test_boosted_counts_replace_only_their_actions_counts_and_keep_unseen_categories_at_zero():
    # action 0 ends in category 0 below x = 0 and in 2 above; category 1 never; action 1 is not boosted
    starts = np.array([[x] for x in np.linspace(-1.0, 1.0, 40)] * 2)
    actions = np.repeat([0, 1], 40)
    labels = np.where(starts[:, 0] < 0, 0, 2)
    trees = BoostedProba.fit(starts, labels, actions, {0: "a"}, n_effects=3)
    counts = np.arange(2 * 2 * 3, dtype=float).reshape(2, 2, 3)
    out = trees.counts(np.array([[-0.5], [0.5]]), counts, k=10)
    assert out[:, 1].tolist() == counts[:, 1].tolist()  # not boosted: the neighbours' counts
    assert out[:, 0].sum(axis=1) == pytest.approx([10.0, 10.0])  # k, shared by the trees' probabilities
    assert out[:, 0, 1].tolist() == [0.0, 0.0]  # a category the action never ended in
    assert out[0, 0, 0] > 9.0 and out[1, 0, 2] > 9.0
    assert counts[0, 0].tolist() == [0.0, 1.0, 2.0]  # the caller's counts are left as they were
    # every interaction of action 0 ends in category 2: all k counts go there
    one_category = BoostedProba.fit(starts, np.where(actions == 0, 2, labels), actions, {0: "a"}, n_effects=3)
    assert one_category.counts(np.array([[-0.5], [0.5]]), counts, k=10)[:, 0].tolist() == [[0.0, 0.0, 10.0]] * 2
    with pytest.raises(ValueError, match="boosted_actions: 'b' has no train interactions"):
        BoostedProba.fit(starts, labels, actions, {2: "b"}, n_effects=3)
    network = NetworkModel(np.full((1, 2, 3), 1 / 3), lambda s: np.zeros(len(s), dtype=int), np.zeros((3, 1)),
                           ("a", "b"))
    near = NearestEffects.fit(starts, np.zeros_like(starts), labels, actions, 2, 3, k=5)
    with pytest.raises(ValueError, match="without a prior_weight"):
        Local(network, near, prior_weight=None, boosted=trees)
