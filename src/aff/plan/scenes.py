"""The closed loop's scenes: which object each episode meets, and the seeds that replay it.

Episode ``e`` of goal ``g`` draws everything from ``SeedSequence([seed, PLAN_STREAM, g, e])``:
the object type from the sequence itself, the placement and the camera noise from child 1,
the random policy's actions from child 2. Every policy, the oracle and the fixed policy
replay the same scene from these seeds, so their success rates are paired comparisons.
``g`` is the goal's kind, its place in ``GOAL_KINDS``, not its place in ``plan.goals``: a goal
meets the same scenes in every goal list, so a run of ``plan.goals=[lifted]`` is paired with the
default's ``lifted`` too (for the default list the two are the same).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aff.schema import GOAL_KINDS

# Second entropy word of the closed-loop scene seeds: the simulator's shards use [seed, shard]
# and [seed, shard, index] with shard indices far below it, so planning scenes never repeat a
# training scene.
PLAN_STREAM = 0x706C616E  # "plan"
ALL_OBJECTS = "all"  # closed_loop.csv's object_type of the rows over every object type


@dataclass(frozen=True)
class EpisodeScene:
    goal_index: int
    episode: int
    object_type: str
    entropy: tuple[int, ...]

    def scene_rng(self) -> np.random.Generator:
        """Placement, then camera noise: a fresh generator replays the scene from the start."""
        return np.random.default_rng(np.random.SeedSequence([*self.entropy, 1]))

    def action_rng(self) -> np.random.Generator:
        return np.random.default_rng(np.random.SeedSequence([*self.entropy, 2]))


def episode_scenes(seed: int, goal_kinds, episodes: int, object_types) -> list[EpisodeScene]:
    """``episodes`` scenes per goal of ``goal_kinds`` (``plan.goals``), goal by goal; a scene's
    ``goal_index`` is its goal's place in ``goal_kinds``."""
    object_types = list(object_types)
    scenes = []
    for g, kind in enumerate(goal_kinds):
        for e in range(episodes):
            entropy = (int(seed), PLAN_STREAM, GOAL_KINDS.index(kind), e)
            pick = int(np.random.default_rng(np.random.SeedSequence(entropy)).integers(len(object_types)))
            scenes.append(EpisodeScene(g, e, object_types[pick], entropy))
    return scenes
