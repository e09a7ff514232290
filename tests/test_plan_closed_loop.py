"""Closed loop in PyBullet with a hand-built one-step model: plan, act, perceive, judge; and the
oracle in a scripted scene (a small box in the middle of the table, pushed to the right)."""

import numpy as np
import pytest

from aff.config import compose
from aff.data.features import feature_names
from aff.data.shards import ACTIONS
from aff.plan.closed_loop import OUTCOMES, PlanningWorld, perceiver, run_episode
from aff.plan.goals import FeatureLayout, Goal
from aff.plan.model import NetworkModel
from aff.plan.search import PlanningPolicy, planner

pytestmark = pytest.mark.slow  # runs PyBullet

LAYOUT = FeatureLayout(feature_names())


def _shift(dx=0.0, dy=0.0):
    e = np.zeros(len(LAYOUT.names))
    for axis, d in (("x", dx), ("y", dy)):
        e[[LAYOUT.names.index(f"{axis}_min"), LAYOUT.names.index(f"{axis}_max")]] = d
    return e


# effects: 0 left 10 cm, 1 right 10 cm, 2 farther 10 cm, 3 nothing; one object category
PROTOTYPES = np.stack([_shift(dy=0.1), _shift(dy=-0.1), _shift(dx=0.1), _shift()])
TABLE = np.array([[[0.9, 0.0, 0.0, 0.1],    # push_left
                   [0.0, 0.9, 0.0, 0.1],    # push_right
                   [0.0, 0.0, 0.9, 0.1],    # push_forward
                   [0.0, 0.0, 0.0, 1.0]]])  # lift
MODEL = NetworkModel(TABLE, lambda states: np.zeros(len(states), dtype=int), PROTOTYPES, ACTIONS)


@pytest.fixture(scope="module")
def world():
    with PlanningWorld(compose("smoke")) as planning:
        yield planning.scene, planning.featurize


def _episode(world, goal, policy, seed, object_type="box_small", depth=2):
    scene, featurize = world
    rng = np.random.default_rng(seed)
    scene.reset(object_type, rng)
    before = scene.object_pose()
    result = run_episode(scene, perceiver(scene, featurize, rng), goal, policy, depth=depth, replan=True,
                         actions=ACTIONS, planning=PlanningPolicy(MODEL, MODEL, planner("paper", 0.15, 1.0)),
                         action_rng=np.random.default_rng(seed + 1))
    return before, result


@pytest.mark.parametrize("kind, axis, sign, action", [("left", 1, 1, "push_left"), ("right", 1, -1, "push_right")])
def test_planned_push_moves_the_box_and_is_judged_a_success(world, kind, axis, sign, action):
    before, result = _episode(world, Goal(kind, 0.06, LAYOUT), "network", seed=3)
    assert result.actions[0] == action
    assert result.plan_probability == pytest.approx(0.9)
    assert result.predicted_success == pytest.approx(0.9)  # of the one-push plan, open loop
    # ground truth agrees with the perceived judgement
    moved = sign * (result.final_pose[axis] - before[axis])
    assert result.success == (result.outcome == "reached")
    assert result.success and moved > 0.05


def test_unreachable_goal_is_no_plan_and_nothing_is_executed(world):
    _, result = _episode(world, Goal("gone", 0.0, LAYOUT), "network", seed=4)
    assert result.outcome == "no_plan" and result.actions == () and not result.success


def test_random_policy_is_repeatable_and_bounded(world):
    goal = Goal("farther", 0.06, LAYOUT)
    _, a = _episode(world, goal, "random", seed=5, object_type="cylinder_small")
    _, b = _episode(world, goal, "random", seed=5, object_type="cylinder_small")
    assert (a.actions, a.outcome, a.final_pose) == (b.actions, b.outcome, b.final_pose)
    assert a.outcome in OUTCOMES and 1 <= len(a.actions) <= 2
    assert np.isnan(a.plan_probability)


def test_a_planning_policy_needs_a_model(world):
    scene, featurize = world
    rng = np.random.default_rng(1)
    scene.reset("box_small", rng)
    with pytest.raises(ValueError, match=r"policy 'greedy' plans, so it needs its planning \(aff.plan.search"):
        run_episode(scene, perceiver(scene, featurize, rng), Goal("left", 0.06, LAYOUT), "greedy", depth=2,
                    replan=True, actions=ACTIONS)


# ------------------------------------------- the oracle in a scripted scene

def _centred_box_seed(scene):
    """A seed whose small box rests well inside the table: two pushes either way keep it there."""
    for seed in range(100):
        scene.reset("box_small", np.random.default_rng(seed))
        x, y = scene.object_pose()[:2]
        if abs(y) < 0.08 and -0.2 < x < 0.05:
            return seed
    raise AssertionError("no centred placement in 100 seeds")


def test_oracle_finds_the_known_best_sequence(world):
    from aff.plan.oracle import oracle_search

    scene, featurize = world
    seed = _centred_box_seed(scene)
    goal = Goal("right", 0.15, LAYOUT)  # one push moves a box about 10 cm: two are needed

    def search():
        noise = np.random.default_rng(seed)
        scene.reset("box_small", noise)
        return oracle_search(scene, perceiver(scene, featurize, noise), noise, goal, ACTIONS, depth=3)

    result, simulated = search()
    assert result.success and result.outcome == "reached"
    assert result.actions == ("push_right", "push_right")
    # breadth-first in action order: the 4 single actions, push_left's 4 continuations, then
    # push_right + push_left and push_right + push_right
    assert simulated == 4 + 4 + 2
    again, simulated_again = search()  # deterministic
    assert (again.actions, again.final_pose, simulated_again) == (result.actions, result.final_pose, simulated)

    # replayed from the seeds without snapshots, the sequence reaches the goal just the same
    noise = np.random.default_rng(seed)
    scene.reset("box_small", noise)
    perceive = perceiver(scene, featurize, noise)
    origin = perceive()
    for action in result.actions:
        scene.execute(action)
    assert goal.reached(origin, perceive())
    assert tuple(scene.object_pose()) == result.final_pose


def test_oracle_reports_an_unachievable_goal(world):
    from aff.plan.oracle import oracle_search

    scene, featurize = world
    noise = np.random.default_rng(0)
    scene.reset("box_large", noise)  # wider than the open fingers: it cannot be lifted
    result, simulated = oracle_search(scene, perceiver(scene, featurize, noise), noise, Goal("lifted", 0.05, LAYOUT),
                                      ACTIONS, depth=2)
    assert not result.success and result.outcome == "not_reached" and result.actions == ()
    assert 4 < simulated <= 4 + 16  # the second level, less the prefixes that lost the box


# ------------------------------------------- policies sharing one scene

def test_a_shared_scene_looks_up_what_a_replay_from_the_seeds_would_simulate(world):
    from aff.plan.closed_loop import SharedScene

    scene, featurize = world
    seed = _centred_box_seed(scene)
    sequences = [("push_left", "push_left"), ("push_left", "lift"), ("push_right",), ("push_left", "lift")]

    def replay(actions):
        noise = np.random.default_rng(seed)
        scene.reset("box_small", noise)
        perceive = perceiver(scene, featurize, noise)
        states = [perceive()]
        for action in actions:
            scene.execute(action)
            states.append(perceive())
        return states, tuple(scene.object_pose())

    expected = [replay(actions) for actions in sequences]
    noise = np.random.default_rng(seed)
    scene.reset("box_small", noise)
    with SharedScene(scene, perceiver(scene, featurize, noise), noise) as shared:
        for actions, (states, pose) in zip(sequences, expected):
            shared.rewind()
            seen = [shared.perceive()]
            for action in actions:
                shared.execute(action)
                seen.append(shared.perceive())
            assert all(np.array_equal(a, b) for a, b in zip(seen, states, strict=True)), actions
            assert shared.object_pose() == pose
        # push_left once for the first two sequences, and the last one entirely looked up
        assert shared.simulated == 2 + 1 + 1
