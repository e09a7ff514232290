"""The one-step models (paper, conditioned, local), the fixed policy and the oracle's summary, on
hand-built numbers and a synthetic world whose answer is known."""

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pandas as pd
import pytest

from aff.plan.goals import Goal
from aff.plan.model import (
    BoostedProba,
    InView,
    Local,
    Memoized,
    NearestEffects,
    NetworkModel,
    Released,
    conditioned_effects,
    effect_prototypes,
    rest_ceiling,
    seen_extent,
)
from aff.plan.oracle import fixed_action
from aff.plan.report import UpperBoundViolated, closed_loop_summary
from aff.plan.search import best_first, most_likely_to_succeed, success_probability
from test_plan_core import ACTIONS, LAYOUT, categorize, closed_loop, shift, state

WORKSPACE = {"x_min": -0.3, "x_max": 0.3, "y_min": -0.4, "y_max": 0.4}
BOX, BALL = 1, 0  # categorize(): polar_00 = 1 is a box


def test_conditioned_effects_are_cell_means_with_fallbacks_by_hand():
    # 1-d effects; (object, action, effect) cells: (0,0,0) x3, (1,0,0) x1, (1,1,0) x1
    effects = np.array([[1.0], [2.0], [3.0], [10.0], [20.0]])
    labels = np.zeros(5, dtype=int)
    objects = np.array([0, 0, 0, 1, 1])
    actions = np.array([0, 0, 0, 0, 1])
    table = conditioned_effects(effects, labels, objects, actions, 2, 2, 1, min_count=2)
    assert table.shape == (2, 2, 1, 1)
    assert table[0, 0, 0, 0] == pytest.approx(2.0)   # its own mean: 3 interactions
    assert table[1, 0, 0, 0] == pytest.approx(4.0)   # 1 of its own: (action 0, effect 0) over objects, (1+2+3+10)/4
    assert table[1, 1, 0, 0] == pytest.approx(7.2)   # (action 1, effect 0) has 1: the effect's mean, 36/5
    assert table[0, 1, 0, 0] == pytest.approx(7.2)   # nothing at all: the effect's mean
    every = conditioned_effects(effects, labels, objects, actions, 2, 2, 1, min_count=1)
    assert every[1, 0, 0, 0] == 10.0 and every[1, 1, 0, 0] == 20.0
    with pytest.raises(ValueError, match=r"object labels span \[0, 1\]; expected \[0, 1\)"):
        conditioned_effects(effects, labels, objects, actions, 1, 2, 1, min_count=1)


def _network(effects, keep_category=False):
    table = np.full((2, len(ACTIONS), 2), 0.5)
    return NetworkModel(table, categorize, effects, ACTIONS, keep_category)


def test_in_view_hides_objects_predicted_off_the_workspace_and_ends_their_branches():
    effects = np.stack([shift(dy=0.3), shift()])  # 0: 30 cm to the left, 1: nothing
    model = InView(_network(effects), LAYOUT, WORKSPACE, visible_min=0.5)
    states = np.stack([state(x=0.0, y=0.0), state(x=0.0, y=0.2), state(x=0.0, y=0.0, visible=0.0)])
    proba, children = model.branches(states)
    vis = LAYOUT.names.index("visibility")
    assert children[0, 0, 0, vis] == 1.0 and children[1, 0, 0, vis] == 0.0  # y 0.3 stays, 0.5 leaves
    assert (children[:2, :, 1, vis] == 1.0).all()
    assert (proba[2] == 0).all() and (proba[:2] == 0.5).all()  # a lost object has no next state
    # so a push to the left that goes over the edge is a plan for "gone", not for "left"
    start = states[1]
    assert best_first(model, Goal("gone", 0.0, LAYOUT), start, start, 1, 0.1).actions == ("push_left",)


def test_seen_extent_spans_the_visible_objects_centres():
    init = np.stack([state(x=-0.2, y=0.1), state(x=0.25, y=-0.3, visible=0.0)])
    final = np.stack([state(x=0.1, y=0.35), state(x=0.0, y=0.0, visible=0.0)])
    assert seen_extent(init, final, LAYOUT, 0.5) == pytest.approx({"x_min": -0.2, "x_max": 0.1, "y_min": 0.1,
                                                                  "y_max": 0.35})
    with pytest.raises(ValueError, match="no visible object"):
        seen_extent(init[1:], final[1:], LAYOUT, 0.5)


def test_keep_category_freezes_the_start_states_category():
    # effect 0 turns a box (polar_00 = 1) into what the categoriser calls a ball
    effects = np.stack([shift() - state(kind=1.0) + state(kind=0.0), shift()])
    box = state(kind=1.0)
    for keep, expected in ((False, BALL), (True, BOX)):
        model = _network(effects, keep_category=keep).given(box, box)
        child = model.branches(box[None])[1][0, 0, 0]
        assert int(model.categorize(child[None])[0]) == expected


def test_a_held_start_is_put_down_at_the_origins_height_and_nothing_else_moves():
    model = Released(_network(np.stack([shift(dy=0.1), shift()])), LAYOUT, ceiling=0.05)
    with pytest.raises(RuntimeError, match=r"given\(origin, start\)"):
        model.branches(state()[None])
    origin = state(x=0.1, y=0.2, z=0.03)
    model = model.given(origin, origin)
    held, resting = state(x=0.15, y=0.25, z=0.14, size=0.06), state(x=-0.1, z=0.045)
    released = model.release(np.stack([held, resting]))
    z_min, z_max = LAYOUT.names.index("z_min"), LAYOUT.names.index("z_max")
    assert released[0, z_min] == pytest.approx(0.03) and released[0, z_max] == pytest.approx(0.09)  # 11 cm down
    others = [i for i in range(len(LAYOUT.names)) if i not in (z_min, z_max)]
    assert np.array_equal(released[0, others], held[others])  # it lands where the hand is
    assert np.array_equal(released[1], resting)  # below the ceiling: on the table already
    proba, children = model.branches(held[None])
    expected = model.base.branches(released[:1])
    assert np.array_equal(proba, expected[0]) and np.array_equal(children, expected[1])
    init = np.stack([state(z=0.03), state(z=0.048), state(z=0.2, visible=0.0)])
    assert rest_ceiling(init, LAYOUT, 0.5) == pytest.approx(0.048)  # the invisible one does not count


def test_a_predicted_lift_puts_the_object_back_where_it_was_lifted_from():
    # the lift's effect also turns the object (polar_00 +0.5, as the hand's view of it changes);
    # the release puts back the object as it was, not the held one lowered
    lift = shift(dz=0.11)
    lift[LAYOUT.names.index("polar_00")] = 0.5
    model = Released(_network(np.stack([lift, shift(dy=0.1)])), LAYOUT, ceiling=0.05)
    start = state(z=0.03)
    model = model.given(start, start)
    held = model.branches(start[None])[1][0, ACTIONS.index("lift"), 0]
    assert np.array_equal(model.release(held[None])[0], start)
    proba, children = model.branches(held[None])
    assert np.array_equal(children, model.base.branches(start[None])[1])
    unknown = held.copy()
    unknown[LAYOUT.names.index("x_min")] += 1e-3  # a held state it did not predict: lowered
    assert model.release(unknown[None])[0, LAYOUT.names.index("polar_00")] == held[LAYOUT.names.index("polar_00")]


def test_a_held_small_ball_is_planned_as_the_ball_it_is_and_not_lifted_again_for_gone():
    # The categoriser tells a ball held 11 cm up from one on the table only by its height, and
    # takes it for category 1 (say, a large ball) that every action takes off the table, a
    # lift likeliest; a ball at rest rolls off under a push with 0.9, and a lift lifts it.
    z_min = LAYOUT.names.index("z_min")

    def by_height(states):
        return (np.asarray(states)[:, z_min] > 0.1).astype(int)

    gone, lifted, still = shift(dvis=-1.0), shift(dz=0.11), shift()
    table = np.zeros((2, len(ACTIONS), 3))  # effect categories: 0 gone, 1 lifted, 2 nothing
    table[0, :3] = (0.9, 0.0, 0.1)
    table[0, 3] = (0.0, 1.0, 0.0)
    table[1, :3] = (0.95, 0.0, 0.05)  # at rest, category 1 is what a ball held up looks like
    table[1, 3] = (0.97, 0.0, 0.03)
    network = NetworkModel(table, by_height, np.stack([gone, lifted, still]), ACTIONS, keep_category=True)
    goal, origin = Goal("gone", 0.0, LAYOUT), state(z=0.03)
    held = origin + lifted
    unreleased = most_likely_to_succeed(network, goal, origin, held, 1)
    assert unreleased.actions == ("lift",) and unreleased.probability == pytest.approx(0.97)
    model = Released(network, LAYOUT, ceiling=0.05)
    plan = most_likely_to_succeed(model, goal, origin, held, 1)
    assert plan.actions == ("push_left",) and plan.probability == pytest.approx(0.9)
    after_lift = model.given(origin, held).branches(held[None])[1][0, ACTIONS.index("lift"), 1]
    assert after_lift[z_min] == pytest.approx(held[z_min])  # lifted again to the hand's height, not above it
    # from the table, a lift first wastes a step: three pushes (0.999) beat a lift and two (0.99)
    plan = most_likely_to_succeed(model, goal, origin, origin, 3)
    assert plan.actions == ("push_left",) * 3 and plan.probability == pytest.approx(0.999)


# --------------------------------------------------------------- a synthetic world

class World:
    """Boxes slide 10 cm per push and lift 6 cm; balls roll 35 cm and cannot be lifted. An
    object whose centre leaves the workspace falls off: visibility and position become 0.
    Effect categories: 0-2 moved by push_left / push_right / push_forward, 3 lifted, 4 gone,
    5 nothing."""

    STEP = {BOX: 0.10, BALL: 0.35}
    DIRECTION = {"push_left": (0.0, 1.0), "push_right": (0.0, -1.0), "push_forward": (1.0, 0.0)}

    def __init__(self, start):
        self.state = np.array(start, dtype=float)

    def effect(self, action):
        kind = int(categorize(self.state[None])[0])
        if action == "lift":
            return (3, shift(dz=0.06)) if kind == BOX else (5, shift())
        dx, dy = (self.STEP[kind] * d for d in self.DIRECTION[action])
        x, y = LAYOUT.centre(self.state, "x") + dx, LAYOUT.centre(self.state, "y") + dy
        if not (WORKSPACE["x_min"] <= x <= WORKSPACE["x_max"] and WORKSPACE["y_min"] <= y <= WORKSPACE["y_max"]):
            gone = -self.state.copy()
            gone[LAYOUT.names.index("polar_00")] = 0.0  # the shape features stay as they were
            return 4, gone
        return ACTIONS.index(action), shift(dx=dx, dy=dy)

    # the Scene API that run_episode uses
    def execute(self, action):
        self.state = self.state + self.effect(action)[1]

    def object_pose(self):
        return (LAYOUT.centre(self.state, "x"), LAYOUT.centre(self.state, "y"), 0.0, 0.0, 0.0, 0.0, 1.0)


def _starts(rng, n):
    return [state(x=float(rng.uniform(-0.28, 0.28)), y=float(rng.uniform(-0.38, 0.38)), kind=float(k))
            for k in (BOX, BALL) for _ in range(n)]


def _models():
    """The network p(e | o, a) counted from interactions with the world, with each one-step model."""
    rows = []
    for start in _starts(np.random.default_rng(0), 300):
        for a in ACTIONS:
            label, effect = World(start).effect(a)
            rows.append((int(categorize(start[None])[0]), ACTIONS.index(a), label, effect, start))
    objects, actions, labels = (np.array([r[i] for r in rows]) for i in range(3))
    effects = np.stack([r[3] for r in rows])
    starts = np.stack([r[4] for r in rows])
    extent = seen_extent(starts, starts + effects, LAYOUT, visible_min=0.5)  # where the world showed objects
    counts = np.zeros((2, len(ACTIONS), 6))
    np.add.at(counts, (objects, actions, labels), 1)
    table = counts / counts.sum(axis=2, keepdims=True)
    paper = NetworkModel(table, categorize, effect_prototypes(effects, labels, 6), ACTIONS)
    conditioned = InView(NetworkModel(table, categorize, conditioned_effects(effects, labels, objects, actions, 2,
                                                                             len(ACTIONS), 6, min_count=5),
                                      ACTIONS, keep_category=True), LAYOUT, extent, visible_min=0.5)
    near = NearestEffects.fit(starts, effects, labels, actions, len(ACTIONS), 6, k=20)
    local = InView(Local(conditioned.base, near, prior_weight=10.0), LAYOUT, extent, visible_min=0.5)
    trees = BoostedProba.fit(starts, labels, actions, {ACTIONS.index("lift"): "lift"}, 6, rounds=20)
    # memoized as in the plan job: the trees' predictions cost a millisecond a call
    boosted = InView(Memoized(Local(conditioned.base, near, prior_weight=10.0, particles=5, boosted=trees)), LAYOUT,
                     extent, visible_min=0.5)
    return {"paper": paper, "conditioned": conditioned, "local": local, "boosted": boosted}


def test_the_conditioned_local_and_boosted_models_are_never_worse_than_the_papers_in_a_known_world():
    goals = [Goal("left", 0.15, LAYOUT), Goal("right", 0.15, LAYOUT), Goal("farther", 0.15, LAYOUT),
             Goal("lifted", 0.05, LAYOUT), Goal("gone", 0.0, LAYOUT)]
    success, _ = closed_loop(_models(), World, _starts(np.random.default_rng(1), 40), goals)
    for goal in goals:
        assert success["conditioned", goal.kind] >= success["paper", goal.kind], (goal.kind, success)
        assert success["local", goal.kind] >= success["paper", goal.kind], (goal.kind, success)
        assert success["boosted", goal.kind] >= success["paper", goal.kind], (goal.kind, success)
    # where the paper's mean effect misleads: a box needs three pushes to fall off, and
    # only the conditioned model knows a box's push is 10 cm and where the table ends
    assert success["conditioned", "gone"] > success["paper", "gone"] + 0.1, success


# --------------------------------------------------------------- fixed policy, oracle summary

def test_fixed_policy_pushes_towards_the_nearest_edge_for_gone():
    table = {"x_min": -0.65, "x_max": 0.30, "y_min": -0.40, "y_max": 0.40}
    gone = Goal("gone", 0.0, LAYOUT)
    assert fixed_action(gone, state(x=0.0, y=0.35), table, ACTIONS) == "push_left"
    assert fixed_action(gone, state(x=0.0, y=-0.3), table, ACTIONS) == "push_right"
    assert fixed_action(gone, state(x=0.25, y=0.0), table, ACTIONS) == "push_forward"
    assert fixed_action(Goal("lifted", 0.05, LAYOUT), state(), table, ACTIONS) == "lift"


def test_fixed_policy_for_gone_pushes_only_as_the_robot_can():
    """Without push_forward, an object nearest the far edge goes to the nearer of the side edges."""
    table = {"x_min": -0.65, "x_max": 0.30, "y_min": -0.40, "y_max": 0.40}
    gone, pushes = Goal("gone", 0.0, LAYOUT), ("push_left", "push_right", "lift")
    assert fixed_action(gone, state(x=0.25, y=0.1), table, pushes) == "push_left"
    assert fixed_action(gone, state(x=0.25, y=-0.1), table, pushes) == "push_right"


def _episodes(outcomes):
    """episodes.csv rows: (policy, episode, object_type, success) on one goal."""
    return pd.DataFrame([dict(goal="left 0.15 m", episode=e, object_type=t, policy=p, success=s,
                              outcome="reached" if s else "not_reached", pose_success=s, steps=1, actions="push_left",
                              predicted_success=np.nan) for p, e, t, s in outcomes])


def test_share_of_achievable_is_one_for_the_oracle_and_counts_by_object_type():
    episodes = _episodes([("network/paper", 0, "box", True), ("network/paper", 1, "box", False),
                          ("network/paper", 2, "ball", False), ("oracle", 0, "box", True),
                          ("oracle", 1, "box", True), ("oracle", 2, "ball", False)])
    summary = closed_loop_summary(episodes).set_index(["object_type", "policy"])
    assert summary.loc[("all", "oracle"), "share_of_achievable"] == 1.0
    assert summary.loc[("all", "network/paper"), "achievable"] == pytest.approx(2 / 3)
    assert summary.loc[("all", "network/paper"), "share_of_achievable"] == pytest.approx(0.5)
    assert summary.loc[("box", "network/paper"), "share_of_achievable"] == pytest.approx(0.5)
    assert np.isnan(summary.loc[("ball", "oracle"), "share_of_achievable"])  # nothing achievable


def test_the_oracles_mean_steps_are_over_the_scenes_it_solves():
    episodes = _episodes([("network/paper", 0, "box", True), ("network/paper", 1, "box", False),
                          ("oracle", 0, "box", True), ("oracle", 1, "box", False)])
    # the planner tried one action in both scenes; the oracle's two-action sequence solved one, and
    # in the other no sequence succeeds, so it executed none
    episodes.loc[episodes["policy"] == "oracle", "steps"] = [2, 0]
    summary = closed_loop_summary(episodes).set_index(["object_type", "policy"])
    assert summary.loc[("all", "oracle"), "mean_steps"] == 2.0
    assert summary.loc[("all", "network/paper"), "mean_steps"] == 1.0  # a policy's: every episode
    unsolved = closed_loop_summary(episodes[episodes["episode"] == 1]).set_index(["object_type", "policy"])
    assert np.isnan(unsolved.loc[("all", "oracle"), "mean_steps"])


def test_a_goal_meets_the_same_scenes_in_every_goal_list():
    """Before, a scene was seeded by its goal's place in plan.goals: [lifted] alone met the
    default list's left scenes, and its success was paired with nothing of the default's."""
    from aff.plan.scenes import PLAN_STREAM, episode_scenes
    from aff.schema import GOAL_KINDS

    types = ["box", "sphere", "cylinder"]
    every = episode_scenes(3, GOAL_KINDS, 4, types)
    # the default list keeps its scenes: goal g's are [seed, PLAN_STREAM, g, e]
    assert [s.entropy for s in every] == [(3, PLAN_STREAM, g, e) for g in range(len(GOAL_KINDS)) for e in range(4)]
    lifted = [(s.entropy, s.object_type) for s in every if GOAL_KINDS[s.goal_index] == "lifted"]
    alone = episode_scenes(3, ["lifted", "left"], 4, types)
    assert [(s.entropy, s.object_type) for s in alone if s.goal_index == 0] == lifted
    assert {s.goal_index for s in alone} == {0, 1}  # the index is the list's, for goals[spec.goal_index]


def test_the_search_statistics_draw_from_a_stream_of_their_own():
    from aff.plan.scenes import PLAN_STREAM, episode_scenes
    from aff.plan.stage import SEARCH_STREAM

    # SeedSequence pads with zeros: without the third word, the draw would be scene (0, 0)'s
    scene = episode_scenes(0, ["left"], 1, ["box"])[0]
    assert np.random.SeedSequence([0, PLAN_STREAM]).generate_state(4).tolist() == \
        np.random.SeedSequence(scene.entropy).generate_state(4).tolist()
    assert np.random.SeedSequence([0, PLAN_STREAM, SEARCH_STREAM]).generate_state(4).tolist() != \
        np.random.SeedSequence(scene.entropy).generate_state(4).tolist()


def test_a_policy_beating_the_oracle_is_refused():
    episodes = _episodes([("random", 0, "box", True), ("oracle", 0, "box", False)])
    with pytest.raises(UpperBoundViolated, match="1 episodes reached their goal where the oracle found no sequence"):
        closed_loop_summary(episodes)


# --------------------------------------------------------------- the sequence most likely to succeed

def test_most_likely_to_succeed_sums_branches_where_best_first_follows_one():
    from aff.plan.search import best_first, most_likely_to_succeed

    # effects 0: 12 cm to the left, 1: 6 cm to the left, 2: nothing; one object category
    effects = np.stack([shift(dy=0.12), shift(dy=0.06), shift()])
    table = np.zeros((1, len(ACTIONS), 3))
    table[0, 0] = [0.5, 0.0, 0.5]  # push_left: the likeliest single branch into the goal
    table[0, 1] = [0.4, 0.6, 0.0]  # push_right (in this made-up world): twice is sure to get there
    table[0, 2] = table[0, 3] = [0.0, 0.0, 1.0]
    model = NetworkModel(table, lambda s: np.zeros(len(s), dtype=int), effects, ACTIONS)
    s, left = state(), Goal("left", 0.10, LAYOUT)
    assert best_first(model, left, s, s, 2, 0.0).actions == ("push_left",)  # p 0.5
    plan = most_likely_to_succeed(model, left, s, s, 2)
    # push_right twice: 0.4 at once, else 0.6 x (0.4 + 0.6); push_left twice only 0.5 + 0.5 x 0.5
    assert plan.actions == ("push_right", "push_right") and plan.probability == pytest.approx(1.0)
    assert most_likely_to_succeed(model, left, s, s, 1).actions == ("push_left",)


@pytest.mark.parametrize("seed", range(6))
def test_most_likely_to_succeed_is_the_best_of_every_sequence(seed):
    import itertools

    from aff.plan.search import most_likely_to_succeed, success_probability
    from test_plan_core import _random_model

    model = _random_model(np.random.default_rng(seed))
    s = state(y=0.0)
    for g in (Goal("left", 0.08, LAYOUT), Goal("farther", 0.06, LAYOUT), Goal("gone", 0.0, LAYOUT)):
        best = max(success_probability(model, g, s, s, seq) for d in (1, 2, 3)
                   for seq in itertools.product(ACTIONS, repeat=d))
        if best == 0.0:
            continue
        plan = most_likely_to_succeed(model, g, s, s, 3)
        assert plan.probability == pytest.approx(best)
        assert success_probability(model, g, s, s, plan.actions) == pytest.approx(plan.probability)


_KIND = LAYOUT.names.index("polar_00")  # the scripted worlds' marker: 1 at the start, 0.5 once lifted, 0 lost


@dataclass
class _LiftThenPushLeft:
    """One object, scripted: ``lift`` only marks it lifted; ``push_left`` has two branches,
    the first 20 cm to the left, the second there too if ``second_reaches``, else to a lost
    state that no action moves. Their probabilities: ``at_start``, and ``after_lift``."""

    at_start: tuple[float, float]
    after_lift: tuple[float, float]
    second_reaches: bool
    actions: ClassVar[tuple[str, ...]] = ACTIONS

    def given(self, origin, start):
        return self

    def branches(self, states):
        proba = np.zeros((len(states), len(ACTIONS), 2))
        children = np.repeat(states[:, None, None, :], 2, axis=2).repeat(len(ACTIONS), axis=1).copy()
        left, lift = ACTIONS.index("push_left"), ACTIONS.index("lift")
        for i, s in enumerate(states):
            if s[_KIND] == 0.0:
                proba[i, :, 0] = 1.0
                continue
            children[i, left] += shift(dy=0.2)
            if not self.second_reaches:
                children[i, left, 1] = state(y=0.0, kind=0.0)
            proba[i, left] = self.after_lift if s[_KIND] == 0.5 else self.at_start
            proba[i, lift, 0] = 1.0
            children[i, lift, 0] = state(y=0.0, kind=0.5)
        return proba, children


def test_a_longer_sequence_does_not_win_by_the_rounding_of_its_sum():
    # push_left reaches the goal for sure in one branch; after a lift it reaches it in two
    # branches whose probabilities sum to 1 + 2^-52 in floating point
    start, goal = state(y=0.0), Goal("left", 0.15, LAYOUT)
    model = _LiftThenPushLeft(at_start=(1.0, 0.0), after_lift=(0.5, 0.5 + 2.0 ** -52), second_reaches=True)
    plan = most_likely_to_succeed(model, goal, start, start, 2)
    assert 0.5 + (0.5 + 2.0 ** -52) > 1.0  # what would win without the tolerance
    assert plan.actions == ("push_left",) and plan.probability == 1.0


def test_a_discount_keeps_a_longer_sequence_only_where_it_wins_by_more_than_the_discount():
    # push_left reaches the goal with 0.9 and otherwise loses the object for good; after a lift
    # it reaches it with 0.95: (lift, push_left) 0.95 against 0.9, discounted 0.95 d against 0.9,
    # so the longer one wins only for d > 0.9 / 0.95 = 0.947
    start, goal = state(y=0.0), Goal("left", 0.15, LAYOUT)
    model = _LiftThenPushLeft(at_start=(0.9, 0.1), after_lift=(0.95, 0.05), second_reaches=False)
    assert success_probability(model, goal, start, start, ("lift", "push_left")) == pytest.approx(0.95)
    undiscounted = most_likely_to_succeed(model, goal, start, start, 2)
    assert undiscounted.actions == ("lift", "push_left") and undiscounted.probability == pytest.approx(0.95)
    assert most_likely_to_succeed(model, goal, start, start, 2, discount=0.96).actions == ("lift", "push_left")
    discounted = most_likely_to_succeed(model, goal, start, start, 2, discount=0.94)
    # the plan's probability is its success probability, not the discounted ranking value
    assert discounted.actions == ("push_left",) and discounted.probability == pytest.approx(0.9)
    with pytest.raises(ValueError, match=r"discount must be in \(0, 1\], got 0"):
        most_likely_to_succeed(model, goal, start, start, 2, discount=0.0)


@dataclass
class _Counting:
    """A one-step model over ``base`` that records every state it is asked about in ``asked``;
    given a start it is a new model, as ``Released`` and ``Local`` are."""

    base: object
    asked: list

    @property
    def actions(self):
        return self.base.actions

    def given(self, origin, start):
        return _Counting(self.base, self.asked)

    def branches(self, states):
        self.asked.extend(s.tobytes() for s in states)
        return self.base.branches(states)


def test_memoized_answers_as_its_base_and_asks_it_once_per_state():
    base = _network(np.stack([shift(dy=0.10), shift()]))
    asked = []
    memo = Memoized(_Counting(base, asked))
    a, b = state(y=0.0), state(y=0.2)
    proba, children = memo.branches(np.stack([a, b, a]))
    again = memo.branches(np.stack([b, a]))
    expected = base.branches(np.stack([a, b, a]))
    assert np.array_equal(proba, expected[0]) and np.array_equal(children, expected[1])
    assert np.array_equal(again[1], expected[1][[1, 0]])
    assert sorted(asked) == sorted([a.tobytes(), b.tobytes()])  # each state once
    s, left = state(), Goal("left", 0.15, LAYOUT)
    plans = [best_first(m, left, s, s, 3, 0.0) for m in (memo, base)]
    assert len({(p.actions, p.effects, p.probability, p.expanded) for p in plans}) == 1


def test_memoized_keeps_one_start_for_a_search_and_its_score_then_starts_afresh():
    base = _network(np.stack([shift(dy=0.10), shift()]))
    asked = []
    memo, left = Memoized(_Counting(base, asked)), Goal("left", 0.15, LAYOUT)
    s, t = state(), state(x=0.05)
    plan = most_likely_to_succeed(memo, left, s, s, 2)
    searched = len(asked)
    assert memo.given(s, s) is memo.given(s, s).given(s, s)  # the search's own memo, whoever asks
    p = success_probability(memo, left, s, s, plan.actions)
    assert len(asked) == searched  # the score's nodes are the search's: nothing asked again
    assert p == success_probability(base, left, s, s, plan.actions) > 0.0
    memo.given(s, t).branches(t[None, :])
    memo.given(s, s).branches(s[None, :])
    assert asked[searched:] == [t.tobytes(), s.tobytes()]  # another start, then the first again: new memos
