"""Hand-built affordance networks with known CPTs for the planning tests, and the closed loop
over synthetic worlds that the model tests share."""

from __future__ import annotations

import numpy as np

from aff.data.features import feature_names
from aff.plan.closed_loop import run_episode
from aff.plan.goals import FeatureLayout
from aff.plan.search import PlanningPolicy, planner
from aff.schema import Plan

ACTIONS = ("push_left", "push_right", "push_forward", "lift")
LAYOUT = FeatureLayout(feature_names())
N = len(LAYOUT.names)


def closed_loop(models, world, starts, goals):
    """Success rate and first actions per (model name, goal kind): each model's network policy
    in ``world(start)`` for every start (a synthetic world with ``state``, ``execute`` and
    ``object_pose``), plans of at most 3 actions, re-planned after each action, with the
    config's default pruning threshold and discount."""
    defaults = Plan.model_fields
    success, first = {}, {}
    for name, model in models.items():
        search = planner(name, defaults["threshold"].default, defaults["discount"].default)
        for goal in goals:
            results = []
            for start in starts:
                w = world(start)
                results.append(run_episode(w, lambda w=w: w.state.copy(), goal, f"network/{name}", depth=3,
                                           replan=True, actions=ACTIONS,
                                           planning=PlanningPolicy(model, model, search)))
            success[name, goal.kind] = np.mean([r.success for r in results])
            first[name, goal.kind] = [r.actions[:1] for r in results]
    return success, first


class TableNetwork:
    """O -> E <- A with p(o), p(a), p(e | o, a) given; queries by exact enumeration.

    Same interface as ``aff.learn.bayesnet.AffordanceNetwork.query``.
    """

    variables = ("object", "action", "effect")

    def __init__(self, p_object, p_action, p_effect):
        self.joint = (np.asarray(p_object)[:, None, None] * np.asarray(p_action)[None, :, None]
                      * np.asarray(p_effect))

    def query(self, target, evidence):
        targets = (target,) if isinstance(target, str) else tuple(target)
        n_rows = len(next(iter(evidence.values())))
        out = []
        for row in range(n_rows):
            index = tuple(int(evidence[v][row]) if v in evidence else slice(None) for v in self.variables)
            kept = [v for v in self.variables if v not in evidence]
            sub = self.joint[index]
            summed = tuple(i for i, v in enumerate(kept) if v not in targets)
            marg = sub.sum(axis=summed)
            remaining = [v for v in kept if v in targets]
            marg = np.transpose(marg, [remaining.index(t) for t in targets])
            out.append(marg / marg.sum())
        return np.stack(out)


def state(x=0.4, y=0.0, z=0.0, size=0.06, visible=1.0, kind=1.0):
    """A state vector: an object of ``size`` at centre (x, y), bottom z; polar_00 = kind."""
    s = np.zeros(N)
    s[LAYOUT.names.index("visibility")] = visible
    for axis, centre in (("x", x), ("y", y)):
        s[LAYOUT.names.index(f"{axis}_min")] = centre - size / 2
        s[LAYOUT.names.index(f"{axis}_max")] = centre + size / 2
    s[LAYOUT.names.index("z_min")] = z
    s[LAYOUT.names.index("z_max")] = z + size
    s[LAYOUT.names.index("polar_00")] = kind
    return s


def shift(dx=0.0, dy=0.0, dz=0.0, dvis=0.0):
    e = np.zeros(N)
    for axis, d in (("x", dx), ("y", dy), ("z", dz)):
        e[LAYOUT.names.index(f"{axis}_min")] = d
        e[LAYOUT.names.index(f"{axis}_max")] = d
    e[LAYOUT.names.index("visibility")] = dvis
    return e


# effects: 0 left 6 cm, 1 right 6 cm, 2 farther 6 cm, 3 lifted 8 cm, 4 gone, 5 nothing
PROTOTYPES = np.stack([shift(dy=0.06), shift(dy=-0.06), shift(dx=0.06), shift(dz=0.08),
                       shift(dvis=-1.0), shift()])
BALL, BOX = 0, 1
P_EFFECT = np.zeros((2, 4, 6))
#                     left right farther lifted gone nothing
P_EFFECT[BALL, 0] = [0.3, 0.0, 0.0, 0.0, 0.6, 0.1]
P_EFFECT[BALL, 1] = [0.0, 0.3, 0.0, 0.0, 0.6, 0.1]
P_EFFECT[BALL, 2] = [0.0, 0.0, 0.0, 0.0, 0.9, 0.1]
P_EFFECT[BALL, 3] = [0.0, 0.0, 0.0, 0.1, 0.0, 0.9]
P_EFFECT[BOX, 0] = [0.8, 0.0, 0.0, 0.0, 0.0, 0.2]
P_EFFECT[BOX, 1] = [0.0, 0.8, 0.0, 0.0, 0.0, 0.2]
P_EFFECT[BOX, 2] = [0.0, 0.0, 0.7, 0.0, 0.0, 0.3]
P_EFFECT[BOX, 3] = [0.0, 0.0, 0.0, 0.5, 0.0, 0.5]
NETWORK = TableNetwork([0.5, 0.5], [0.25] * 4, P_EFFECT)


def categorize(states):
    """Box when polar_00 > 0.5, else ball (the prototypes never change it)."""
    return (np.asarray(states)[:, LAYOUT.names.index("polar_00")] > 0.5).astype(int)


# ----------------------------------------------------------------------------- tests

import pytest  # noqa: E402

from aff.plan.goals import Goal, UnknownGoal, make_goals  # noqa: E402
from aff.plan.model import DeterministicModel, NetworkModel, effect_prototypes  # noqa: E402
from aff.plan.search import NoPlanFound, best_first, exhaustive, success_probability  # noqa: E402

MODEL = NetworkModel.from_network(NETWORK, 2, categorize, PROTOTYPES, ACTIONS)


def goal(kind, amount=0.10):
    return Goal(kind, amount, LAYOUT)


def test_table_network_posterior_by_hand():
    # p(a, o | gone) ∝ p(gone | o, a): ball rows 0.6, 0.6, 0.9, 0 and box rows 0; sum 2.1
    joint = NETWORK.query(("action", "object"), {"effect": np.array([4])})
    assert joint.shape == (1, 4, 2)
    assert joint[0, 2, BALL] == pytest.approx(0.9 / 2.1)
    assert joint[0, :, BOX] == pytest.approx(np.zeros(4))


def test_network_model_is_p_effect_given_the_states_category_and_each_action():
    states = np.stack([state(kind=1.0), state(kind=0.0)])  # a box, then a ball
    proba, children = MODEL.branches(states)
    assert proba.shape == (2, len(ACTIONS), len(PROTOTYPES))
    # the paper's model: each branch adds its effect category's prototype, whatever o and a
    np.testing.assert_allclose(children, np.broadcast_to(states[:, None, None, :] + PROTOTYPES[None, None], children.shape))
    np.testing.assert_allclose(proba[0], P_EFFECT[BOX])
    np.testing.assert_allclose(proba[1], P_EFFECT[BALL])
    # the planner's one-step choice: pushing forward is the likeliest way to make a box go farther
    assert ACTIONS[int(np.argmax(proba[0, :, 2]))] == "push_forward"


def test_goal_regions():
    start = state(x=0.4, y=0.0)
    assert goal("left").reached(start, state(y=0.11))
    assert not goal("left").reached(start, state(y=0.09))
    assert goal("right").reached(start, state(y=-0.10))
    assert goal("farther").reached(start, state(x=0.5))
    assert goal("lifted", 0.05).reached(start, state(z=0.06))
    assert goal("gone").reached(start, state(visible=0.0))
    assert not goal("left").reached(start, state(y=0.2, visible=0.0))  # gone is not "moved left"
    batch = np.stack([state(y=0.2), state(y=0.0)])
    assert goal("left").reached(start, batch).tolist() == [True, False]
    with pytest.raises(UnknownGoal, match="goal 'up' unknown"):
        goal("up")
    assert goal("left").reached_by_pose((0.0, 0.0, 0.03), (0.0, 0.12, 0.03))
    assert not goal("left").reached_by_pose((0.0, 0.0, 0.03), (0.0, 0.12, -0.5))  # fell off the table
    assert goal("gone").reached_by_pose((0.0, 0.0, 0.03), (0.0, 0.5, -0.6))
    assert goal("lifted", 0.05).reached_by_pose((0.0, 0.0, 0.03), (0.0, 0.0, 0.15))
    kinds = [g.kind for g in make_goals(["gone", "lifted"], 0.1, 0.05, LAYOUT)]
    assert kinds == ["gone", "lifted"]


def test_best_single_action_for_a_ball_to_disappear():
    plan = best_first(MODEL, goal("gone"), state(kind=0.0), state(kind=0.0), depth=3, threshold=0.15)
    assert plan.actions == ("push_forward",) and plan.effects == (4,)
    assert plan.probability == pytest.approx(0.9)


def test_best_sequence_two_pushes_left_for_a_box():
    s = state()
    plan = best_first(MODEL, goal("left"), s, s, depth=3, threshold=0.15)
    assert plan.actions == ("push_left", "push_left")
    assert plan.probability == pytest.approx(0.64)
    assert LAYOUT.centre(plan.states[-1], "y") == pytest.approx(0.12)
    # open loop, two pushes succeed only if both move it; three pushes if any two of three do
    assert success_probability(MODEL, goal("left"), s, s, plan.actions) == pytest.approx(0.64)
    assert success_probability(MODEL, goal("left"), s, s, ("push_left",) * 3) == pytest.approx(
        3 * 0.8 ** 2 * 0.2 + 0.8 ** 3)


def test_shorter_plan_preferred_when_as_likely():
    s = state()
    plan = best_first(MODEL, goal("lifted", 0.05), s, s, depth=3, threshold=0.0)
    assert plan.actions == ("lift",) and plan.probability == pytest.approx(0.5)


def test_goal_relative_to_origin_not_to_current_state():
    origin, now = state(y=0.0), state(y=0.06)  # already moved once
    plan = best_first(MODEL, goal("left"), origin, now, depth=3, threshold=0.0)
    assert plan.actions == ("push_left",)


def test_no_plan_within_depth_is_reported_not_crashed():
    s = state()
    with pytest.raises(NoPlanFound, match="no plan found within depth 1 for goal left 0.1 m"):
        best_first(MODEL, goal("left"), s, s, depth=1, threshold=0.0)
    ball = state(kind=0.0)
    with pytest.raises(NoPlanFound, match="within depth 3"):  # 0.3 < threshold prunes every left push
        best_first(MODEL, goal("left"), ball, ball, depth=3, threshold=0.35)
    with pytest.raises(NoPlanFound):  # a box never disappears
        exhaustive(MODEL, goal("gone"), s, s, depth=3)


def test_bad_threshold_and_depth():
    s = state()
    with pytest.raises(ValueError, match=r"threshold must be in \[0, 1\], got -0.1"):
        best_first(MODEL, goal("left"), s, s, depth=2, threshold=-0.1)
    with pytest.raises(ValueError, match="depth must be an integer >= 1, got 0"):
        best_first(MODEL, goal("left"), s, s, depth=0, threshold=0.1)


def _random_model(rng, n_objects=3, n_effects=4):
    table = rng.dirichlet(np.full(n_effects, 0.7), size=(n_objects, len(ACTIONS)))
    table[table < 0.08] = 0.0  # some impossible branches
    table /= table.sum(axis=2, keepdims=True)
    protos = np.zeros((n_effects, N))
    protos[:, [LAYOUT.names.index(n) for n in ("y_min", "y_max")]] = rng.normal(0, 0.05, (n_effects, 1))
    protos[:, [LAYOUT.names.index(n) for n in ("x_min", "x_max")]] = rng.normal(0, 0.05, (n_effects, 1))
    protos[:, LAYOUT.names.index("visibility")] = -(rng.random(n_effects) < 0.2).astype(float)

    def by_position(states):  # the category changes as the object moves
        return (np.floor(np.asarray(states)[:, LAYOUT.names.index("y_min")] * 20) % n_objects).astype(int)

    return NetworkModel(table, by_position, protos, ACTIONS)


@pytest.mark.parametrize("seed", range(12))
def test_pruning_at_threshold_zero_never_loses_the_best_plan(seed):
    rng = np.random.default_rng(seed)
    model = _random_model(rng)
    s = state(y=float(rng.uniform(-0.1, 0.1)))
    for g in (goal("left", 0.08), goal("right", 0.08), goal("farther", 0.06), goal("gone")):
        try:
            full = exhaustive(model, g, s, s, depth=3)
        except NoPlanFound:
            with pytest.raises(NoPlanFound):
                best_first(model, g, s, s, depth=3, threshold=0.0)
            continue
        found = best_first(model, g, s, s, depth=3, threshold=0.0)
        assert (found.actions, found.effects) == (full.actions, full.effects)
        assert found.probability == pytest.approx(full.probability)
        assert found.expanded <= full.expanded
        # a higher threshold can only lose probability, never find a better plan
        try:
            pruned = best_first(model, g, s, s, depth=3, threshold=0.3)
            assert pruned.probability <= full.probability + 1e-12
        except NoPlanFound:
            pass


def test_exhaustive_counts_the_full_tree_when_nothing_is_reached():
    s = state()
    with pytest.raises(NoPlanFound) as err:
        exhaustive(MODEL, goal("gone"), s, s, depth=2)
    # the root and its 24 children except the 4 "gone" ones (impossible for a box, but a
    # goal node all the same, so never expanded)
    assert err.value.expanded == 1 + len(ACTIONS) * 5


def test_deterministic_model_plans_the_shortest_sequence():
    def predict(states, actions):  # push_left always moves left, everything else does nothing
        return np.where(np.asarray(actions) == 0, 0, 5)

    model = DeterministicModel(predict, PROTOTYPES, ACTIONS)
    s = state()
    plan = best_first(model, goal("left"), s, s, depth=3, threshold=0.5)
    assert plan.actions == ("push_left", "push_left") and plan.probability == 1.0


def test_effect_prototypes_are_category_means():
    effects = np.array([[1.0, 0.0], [3.0, 2.0], [5.0, 5.0]])
    assert effect_prototypes(effects, np.array([0, 0, 1]), 2).tolist() == [[2.0, 1.0], [5.0, 5.0]]
    with pytest.raises(ValueError, match=r"effect categories \[2\] have no train interaction"):
        effect_prototypes(effects, np.array([0, 0, 1]), 3)
