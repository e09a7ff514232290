"""The Franka Panda from ``pybullet_data``, moved only through its joint motors.

The hand always points down; its yaw is chosen so that the hand's x axis runs along the
direction of motion, so the closed fingers push side by side and the open fingers
straddle the object during a grasp. Cartesian straight-line moves are tracked by
re-solving inverse kinematics every ``steps_per_control`` physics steps and handing the
joint targets to POSITION_CONTROL motors.

Free-space moves that never touch the object (to the start pose of an action, and back
to the retracted pose out of the camera's view) are not simulated: the joints are set to
the IK solution for that pose. Every contact with the object happens under motor control.

Parked (retracted) the arm only holds still, yet its links and nine motors cost a physics
step twice what the table and object cost. So a parked arm sleeps: Bullet skips a
sleeping body, which still collides (a contact wakes it), until the next action wakes it.
A sleeping arm keeps its motors' solver warm start, which PyBullet's ``restoreState`` does
not restore; an arm built with ``may_sleep=False`` never sleeps, so that a restored world
continues bit-identically (the planning scenes, ``aff.sim.world.Scene(branching=True)``).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pybullet_data
from scipy.spatial import ConvexHull

ARM_JOINTS = tuple(range(7))
FINGER_JOINTS = (9, 10)
HAND_LINK = 11            # panda_grasptarget: between the fingertips
FINGER_OPEN = 0.04        # each finger's travel, m (8 cm between open fingers)
_REST = (0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785)
_IK_REFINEMENTS = 4


_OBJ_VERTEX = re.compile(rb"^v ([^\n]*)", re.M)


def _mesh_hull(path: bytes) -> np.ndarray:
    """The corners of the convex hull of a Wavefront OBJ mesh's vertices: a few hundred points
    instead of its thousands. (Parsing the Panda's 10 MB of meshes is most of the cost, 0.1 s
    per scene: hence bytes and one regular expression, not a loop over lines.)"""
    with open(path, "rb") as f:
        coordinates = b" ".join(_OBJ_VERTEX.findall(f.read())).split()
    if len(coordinates) % 3:
        raise ValueError(f"{path!r}: vertices with other than 3 coordinates")
    vertices = np.array(coordinates, dtype=float).reshape(-1, 3)
    return vertices[ConvexHull(vertices).vertices]


class Panda:
    def __init__(self, bc, base_position, step, steps_per_control: int, max_joint_force: float,
                 finger_force: float, may_sleep: bool = True):
        """``step`` advances the world by one physics step (the world owns stepping)."""
        self.bc = bc
        self.may_sleep = may_sleep
        self.body = bc.loadURDF(f"{pybullet_data.getDataPath()}/franka_panda/panda.urdf",
                                basePosition=base_position, useFixedBase=True)
        self._step = step
        self.steps_per_control = steps_per_control
        self.max_joint_force = max_joint_force
        self.finger_force = finger_force
        self.dt = bc.getPhysicsEngineParameters()["fixedTimeStep"]
        info = [bc.getJointInfo(self.body, j) for j in ARM_JOINTS]
        self._lower = [i[8] for i in info] + [0.0, 0.0]
        self._upper = [i[9] for i in info] + [FINGER_OPEN, FINGER_OPEN]
        self._ranges = [u - lo for lo, u in zip(self._lower, self._upper)]
        for link in FINGER_JOINTS:
            bc.changeDynamics(self.body, link, lateralFriction=1.2, spinningFriction=0.01)
        self.finger_target = 0.0
        visuals = bc.getVisualShapeData(self.body)
        self._visual_colours = {v[1]: v[7] for v in visuals}
        hulls = {path: _mesh_hull(path) for path in {v[4] for v in visuals}}   # the fingers share a mesh
        self._hulls = {v[1]: self._in_link_frame(hulls[v[4]], v) for v in visuals}
        self._base_frame = (tuple(base_position), (0.0, 0.0, 0.0, 1.0))   # the fixed base's link frame
        self._drawn = set(self._visual_colours)
        self.asleep = False
        # parked, the arm is hidden from the camera where that changes no pixel: the scene
        # decides, once, by whether its camera sees the parked arm (aff.sim.world.Scene)
        self.drawn_when_parked = False

    # ---- state -----------------------------------------------------------------------
    @property
    def visual_links(self) -> tuple[int, ...]:
        """The links that have a mesh to draw (-1 is the base)."""
        return tuple(self._visual_colours)

    @property
    def visible(self) -> bool:
        return bool(self._drawn)

    def set_visible(self, visible: bool) -> None:
        """Show or hide the arm's meshes in camera images (physics is unaffected).

        The tiny renderer transforms every vertex of a mesh whether it lands in the image
        or not, and the Panda's 100,000 triangles cost it about 18 ms, five times a render
        of the whole table; hiding the arm while it is retracted out of view changes no pixel.
        """
        self.show_links(self._visual_colours if visible else ())

    def show_links(self, links) -> None:
        """Draw only ``links`` of the arm in camera images."""
        links = set(links)
        for link in links ^ self._drawn:
            colour = self._visual_colours[link]
            rgba = list(colour[:3]) + [colour[3] if link in links else 0.0]
            self.bc.changeVisualShape(self.body, link, rgbaColor=rgba)
        self._drawn = links

    def park(self, arm: tuple[float, ...]) -> None:
        """Fold the arm to ``arm`` (rad), fingers closed, asleep, and hidden from the camera
        unless ``drawn_when_parked``."""
        self.set_joints(arm, finger=0.0)
        self.set_visible(self.drawn_when_parked)
        self._set_asleep(self.may_sleep)

    def set_joints(self, arm: tuple[float, ...], finger: float) -> None:
        """Put the arm at ``arm`` (rad) with each finger at ``finger`` (m), at rest, motors holding."""
        self._reset_joints(arm, finger)
        self._command(list(arm))
        self._command_fingers()

    def set_hand_pose(self, position, yaw: float, finger: float) -> None:
        """Put the hand at ``position`` pointing down with ``yaw`` (joint reset, no contact)."""
        self.set_visible(True)
        self._set_asleep(False)
        # the IK starts from the rest pose; no step runs before the motors get the final pose
        self._reset_joints(_REST, finger)
        orn = self._down(yaw)
        for _ in range(_IK_REFINEMENTS):
            q = self._ik(position, orn)
            for j, qj in zip(ARM_JOINTS, q):
                self.bc.resetJointState(self.body, j, qj, 0.0)
        self._command(q)
        self._command_fingers()

    def link_hull(self, link: int) -> np.ndarray:
        """(N, 3) points, table frame, whose convex hull holds the mesh the camera draws of
        ``link``: the corners of its visual mesh's hull, where the link is now."""
        if link == -1:
            position, orientation = self._base_frame
        else:
            state = self.bc.getLinkState(self.body, link, computeForwardKinematics=1)
            position, orientation = state[4], state[5]
        rotation = np.asarray(self.bc.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        return self._hulls[link] @ rotation.T + np.asarray(position)

    def holds(self, body: int) -> bool:
        """Whether both fingers touch ``body`` (a grasp, not a push with the side of the hand)."""
        return all(self.bc.getContactPoints(self.body, body, linkIndexA=f) for f in FINGER_JOINTS)

    def hand_position(self) -> np.ndarray:
        return np.asarray(self.bc.getLinkState(self.body, HAND_LINK, computeForwardKinematics=1)[4])

    # ---- motion under motor control --------------------------------------------------
    def move_hand(self, target, yaw: float, speed: float) -> None:
        """Straight line from the current hand position to ``target`` at ``speed`` m/s."""
        start = self.hand_position()
        target = np.asarray(target, dtype=float)
        distance = float(np.linalg.norm(target - start))
        n = max(1, math.ceil(distance / (speed * self.dt * self.steps_per_control)))
        orn = self._down(yaw)
        for k in range(1, n + 1):
            self._command(self._ik(start + (target - start) * k / n, orn))
            for _ in range(self.steps_per_control):
                self._step()

    def drive_fingers(self, target: float, duration: float) -> None:
        """Drive each finger towards ``target`` (m; 0 shut) with ``finger_force`` for ``duration`` s (arm holding)."""
        self.finger_target = target
        self._command_fingers()
        for _ in range(max(1, round(duration / self.dt))):
            self._step()

    def resume(self, finger_target: float, visible: bool, asleep: bool) -> None:
        """The Python side of a world PyBullet has just restored (``restoreState``), which
        leaves motor targets, visual colours and activation states as they were: set again."""
        self.finger_target = finger_target
        self._command_fingers()
        self.set_visible(visible)
        self.asleep = not asleep  # so that _set_asleep applies the state, whatever Bullet holds
        self._set_asleep(asleep)

    # ---- internals ---------------------------------------------------------------------
    def _in_link_frame(self, points: np.ndarray, visual) -> np.ndarray:
        """Mesh points of a visual shape (a ``getVisualShapeData`` row) scaled and placed in its link's frame."""
        rotation = np.asarray(self.bc.getMatrixFromQuaternion(visual[6])).reshape(3, 3)
        return (points * np.asarray(visual[3])) @ rotation.T + np.asarray(visual[5])

    def _set_asleep(self, asleep: bool) -> None:
        """Sleep (allowed only while parked, so a still arm holding a lifted object never sleeps)."""
        if asleep == self.asleep:
            return
        bc = self.bc
        states = ((bc.ACTIVATION_STATE_ENABLE_SLEEPING, bc.ACTIVATION_STATE_SLEEP) if asleep
                  else (bc.ACTIVATION_STATE_DISABLE_SLEEPING, bc.ACTIVATION_STATE_WAKE_UP))
        for state in states:
            bc.changeDynamics(self.body, -1, activationState=state)
        self.asleep = asleep

    def _down(self, yaw: float):
        return self.bc.getQuaternionFromEuler([math.pi, 0.0, yaw])

    def _ik(self, position, orientation) -> list[float]:
        q = self.bc.calculateInverseKinematics(
            self.body, HAND_LINK, list(position), orientation,
            lowerLimits=self._lower, upperLimits=self._upper, jointRanges=self._ranges,
            restPoses=list(_REST) + [self.finger_target] * 2, maxNumIterations=20,
            residualThreshold=1e-5)
        return list(q[:7])

    def _reset_joints(self, arm: tuple[float, ...], finger: float) -> None:
        """Joint positions set, velocities zero, motors untouched."""
        for j, q in zip(ARM_JOINTS, arm):
            self.bc.resetJointState(self.body, j, q, 0.0)
        for j in FINGER_JOINTS:
            self.bc.resetJointState(self.body, j, finger, 0.0)
        self.finger_target = finger

    def _command(self, arm: list[float]) -> None:
        """The arm's motor targets. The fingers' are set only when they change (a motor keeps
        its target; setting the same one again changes nothing but costs a call per IK step)."""
        self.bc.setJointMotorControlArray(self.body, list(ARM_JOINTS), self.bc.POSITION_CONTROL,
                                          targetPositions=arm, forces=[self.max_joint_force] * 7)

    def _command_fingers(self) -> None:
        self.bc.setJointMotorControlArray(self.body, list(FINGER_JOINTS), self.bc.POSITION_CONTROL,
                                          targetPositions=[self.finger_target] * 2,
                                          forces=[self.finger_force] * 2)
