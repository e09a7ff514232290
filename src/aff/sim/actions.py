"""The paper's four actions, performed by the Panda's joints on the scene's object.

Pushes: the hand goes (joint reset, no contact) to the side of the object opposite to the
push direction, ``approach_gap`` away from the object's bounding box at the push height,
then moves under motor control through the object's centre line until it is
``push_distance`` past the first possible contact, backs off by ``retract_back`` and the
arm retracts out of view. ``push_left`` moves the object to the robot's left (+y),
``push_right`` to its right (-y), ``push_forward`` away from the robot (+x).

Lift: the hand starts open at the object's back-right diagonal (towards the robot and
to its right), ``approach_gap`` from its bounding box, advances to the object's centre, closes the fingers and lifts vertically
by ``lift_height``; it keeps holding while the result is sensed. An object wider than
the open fingers (8 cm) is pushed over instead of grasped.

Release (before any action that follows a successful lift): the hand goes straight down
by ``lift_height``, putting the object back on the table, opens, and the arm retracts.
Without it the next action's joint reset would drop the object from the hand's height.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from aff.sim.robot import FINGER_OPEN

if TYPE_CHECKING:
    from aff.sim.world import Scene

PUSH_DIRECTIONS = {
    "push_left": np.array([0.0, 1.0]),
    "push_right": np.array([0.0, -1.0]),
    "push_forward": np.array([1.0, 0.0]),
}
# from the back-right corner towards the centre: +x (away from the robot) and +y
_LIFT_DIRECTION = np.array([1.0, 1.0]) / math.sqrt(2.0)
_LIFT_YAW = math.atan2(_LIFT_DIRECTION[1], _LIFT_DIRECTION[0])


def perform(scene: "Scene", action: str) -> None:
    if action in PUSH_DIRECTIONS:
        _push(scene, PUSH_DIRECTIONS[action])
    elif action == "lift":
        _lift(scene)
    else:
        raise ValueError(f"unknown action {action!r}; expected one of {[*PUSH_DIRECTIONS, 'lift']}")


def _push(scene: "Scene", direction: np.ndarray) -> None:
    p = scene.params
    lo, hi = scene.object_aabb()
    centre = (lo + hi) / 2
    # half of the object's extent along the push direction (axis-aligned box)
    half_extent = float(np.abs(direction) @ ((hi - lo)[:2] / 2))
    height = min(centre[2], p["push_height_max"])
    yaw = math.atan2(direction[1], direction[0])
    start = np.r_[centre[:2] - direction * (half_extent + p["approach_gap"]), height]
    end = np.r_[centre[:2] - direction * half_extent + direction * p["push_distance"], height]
    back = end - np.r_[direction * p["retract_back"], 0.0]
    robot = scene.robot
    robot.set_hand_pose(start, yaw, finger=0.0)
    robot.move_hand(end, yaw, p["hand_speed"])
    robot.move_hand(back, yaw, p["hand_speed"])
    scene.retract_arm()


def _lift(scene: "Scene") -> None:
    p = scene.params
    lo, hi = scene.object_aabb()
    centre = (lo + hi) / 2
    half_extent = float(np.abs(_LIFT_DIRECTION) @ ((hi - lo)[:2] / 2))
    # low on the object, but not so low that the palm hits the top of a tall one
    height = max(min(centre[2], p["grasp_height_max"]), hi[2] - p["grasp_depth"])
    yaw = _LIFT_YAW
    start = np.r_[centre[:2] - _LIFT_DIRECTION * (half_extent + p["approach_gap"]), height]
    grasp = np.r_[centre[:2], height]
    robot = scene.robot
    robot.set_hand_pose(start, yaw, finger=FINGER_OPEN)
    robot.move_hand(grasp, yaw, p["hand_speed"])
    robot.drive_fingers(0.0, p["grasp_close_time"])
    robot.move_hand(grasp + np.array([0.0, 0.0, p["lift_height"]]), yaw, p["hand_speed"])
    scene.holding = robot.holds(scene.object)


def release(scene: "Scene") -> None:
    """Put the held object back down where it was lifted from, let go, retract the arm."""
    p = scene.params
    robot = scene.robot
    yaw = _LIFT_YAW
    robot.move_hand(robot.hand_position() - np.array([0.0, 0.0, p["lift_height"]]), yaw, p["hand_speed"])
    robot.drive_fingers(FINGER_OPEN, p["grasp_close_time"])
    scene.holding = False
    scene.retract_arm()
    scene.settle()
