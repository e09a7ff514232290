"""Goal regions in perceptual (feature) space, relative to where the object started.

Position features are in the table frame (``aff.data.camera_model``): x away from the
robot, y to the robot's left, z up. A goal is a predicate on (start state, state) so the
same test decides success for predicted states (planning) and perceived ones (closed loop).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aff.data.features import VISIBILITY_FEATURE, feature_names
from aff.schema import GOAL_KINDS


class UnknownGoal(ValueError):
    pass


# Distances are compared with this slack so that "at least d" holds for sums of prototype
# effects that equal d up to rounding.
_TOLERANCE_M = 1e-9


@dataclass(frozen=True)
class FeatureLayout:
    """Where the non-shape features sit in a state vector."""

    names: tuple[str, ...]

    def __post_init__(self) -> None:
        missing = [n for n in (VISIBILITY_FEATURE, "x_min", "x_max", "y_min", "y_max", "z_min")
                   if n not in self.names]
        if missing:
            raise ValueError(f"feature layout lacks {missing}; expected names like aff.data.features.feature_names()")

    @classmethod
    def default(cls, n_bins: int = 18) -> "FeatureLayout":
        return cls(feature_names(n_bins))

    def column(self, states: np.ndarray, name: str) -> np.ndarray:
        return np.asarray(states, dtype=float)[..., self.names.index(name)]

    def centre(self, states: np.ndarray, axis: str) -> np.ndarray:
        return 0.5 * (self.column(states, f"{axis}_min") + self.column(states, f"{axis}_max"))


@dataclass(frozen=True)
class Goal:
    """``kind`` from :data:`GOAL_KINDS`; ``amount`` in metres (unused by ``gone``)."""

    kind: str
    amount: float
    layout: FeatureLayout
    visible_min: float = 0.5

    def __post_init__(self) -> None:
        if self.kind not in GOAL_KINDS:
            raise UnknownGoal(f"goal {self.kind!r} unknown; expected one of {list(GOAL_KINDS)}")
        if self.kind != "gone" and not self.amount > 0:
            raise ValueError(f"goal {self.kind!r} needs a positive distance in metres, got {self.amount}")

    def __str__(self) -> str:
        return self.kind if self.kind == "gone" else f"{self.kind} {self.amount:g} m"

    def reached(self, start: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Boolean per state (any leading shape) whether it lies in the goal region."""
        lay = self.layout
        visible = lay.column(states, VISIBILITY_FEATURE) >= self.visible_min
        if self.kind == "gone":
            return ~visible
        if self.kind == "left":
            moved = lay.centre(states, "y") - lay.centre(start, "y")
        elif self.kind == "right":
            moved = lay.centre(start, "y") - lay.centre(states, "y")
        elif self.kind == "farther":
            moved = lay.centre(states, "x") - lay.centre(start, "x")
        else:  # lifted
            moved = lay.column(states, "z_min") - lay.column(start, "z_min")
        return visible & (moved >= self.amount - _TOLERANCE_M)

    def reached_by_pose(self, start_pose, pose, fallen_z: float = -0.05) -> bool:
        """The same goal judged on the simulator's ground-truth poses (x, y, z, ...), a check
        on perception: ``gone`` means fallen below the table top by more than ``-fallen_z``."""
        dx, dy, dz = (float(pose[i]) - float(start_pose[i]) for i in range(3))
        if self.kind == "gone":
            return float(pose[2]) < fallen_z
        if float(pose[2]) < fallen_z:
            return False
        moved = {"left": dy, "right": -dy, "farther": dx, "lifted": dz}[self.kind]
        return moved >= self.amount - _TOLERANCE_M


def make_goals(kinds, distance_m: float, lift_m: float, layout: FeatureLayout,
               visible_min: float = 0.5) -> list[Goal]:
    """The goals named in the config, each with its distance."""
    return [Goal(k, lift_m if k == "lifted" else (0.0 if k == "gone" else distance_m), layout, visible_min)
            for k in kinds]
