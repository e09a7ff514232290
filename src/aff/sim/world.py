"""The robot's world: one PyBullet DIRECT client with table, Panda, range camera and
at most one object. The shard loop and closed-loop planning use the same API::

    scene = Scene(sim_cfg)
    scene.reset("box_small", rng)      # spawn, resting on the table, arm retracted
    before = scene.sense(rng)          # (H, W) range, metres, NaN = invalid
    scene.execute("push_left")         # through the joints, then settle
    after = scene.sense(rng)
    scene.object_pose()                # (x, y, z, qx, qy, qz, qw), table frame
    snap = scene.snapshot()            # the whole world; scene.restore(snap) continues from
                                       # it exactly as if nothing had happened since


The world frame is the table frame (origin on the table top, x away from the robot,
y left, z up). URDFs are loaded once per Scene; each interaction removes the previous
object and spawns the next, so a sequence of interactions is a pure function of the
sequence of (object, rng) it is given.

Several actions on one object (planning): after ``lift`` the hand keeps holding the object
while it is sensed; the next action first puts it back down under motor control
(``aff.sim.actions.release``), so that no re-posing of the arm drops or knocks it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet
from omegaconf import DictConfig
from pybullet_utils import bullet_client

from aff.config import to_container
from aff.sim import actions as _actions
from aff.sim.camera import RangeCamera, camera_model
from aff.sim.objects import SPECS, ObjectSpec, Placement, create_body, resting_pose, sample_placement
from aff.sim.robot import Panda

# how far the box that bounds what the camera draws of the object reaches beyond Bullet's own
_OBJECT_MARGIN = 0.01   # m


@dataclass(frozen=True)
class Snapshot:
    """A saved world (PyBullet's in-memory state) and what the Python side keeps beside it."""

    state_id: int
    finger_target: float
    arm_visible: bool
    arm_asleep: bool
    holding: bool


class _Client(bullet_client.BulletClient):
    """A ``BulletClient`` that keeps the callables it makes.

    ``BulletClient`` looks every call up anew (``getattr`` on pybullet, an ``inspect`` check, a
    new ``functools.partial`` with the client id): 1.3 us of the 3 us that a call of
    ``getBasePositionAndOrientation`` takes, and an interaction makes about 220 look-ups
    besides its physics steps. The first look-up of a name is kept on the instance, so later
    ones are plain attribute reads; the calls made are the same, and the simulator ran 1.02
    times as many interactions per CPU second (docs/simulation-speed.md, "The client keeps its
    callables").
    """

    def __getattr__(self, name):
        attribute = super().__getattr__(name)
        if name != "disconnect":   # its look-up marks the client as closed, so it stays a look-up
            self.__dict__[name] = attribute
        return attribute


class Scene:
    def __init__(self, sim_cfg, branching: bool = False):
        """``sim_cfg``: the ``sim`` config section (DictConfig or plain dict). ``branching``: the
        scene will be snapshotted and restored, so its parked arm never sleeps (``aff.sim.robot``):
        the same physics, but without the sleeping arm's cache that a restore cannot reset."""
        cfg = to_container(sim_cfg) if isinstance(sim_cfg, DictConfig) else dict(sim_cfg)
        self.cfg = cfg
        self.params = cfg["actions_params"]
        self._settle = cfg["settle"]
        self._workspace = cfg["workspace"]
        bc = _Client(connection_mode=pybullet.DIRECT)
        self.bc = bc
        phys = cfg["physics"]
        bc.setPhysicsEngineParameter(fixedTimeStep=phys["time_step"],
                                     numSolverIterations=phys["solver_iterations"],
                                     deterministicOverlappingPairs=1)
        bc.setGravity(0, 0, -phys["gravity"])
        self.table = self._build_table(cfg["table"])
        rob = cfg["robot"]
        self._retract = tuple(rob["retract_joints"])
        self.robot = Panda(bc, [rob["base_x"], rob["base_y"], 0.0], self.step,
                           phys["steps_per_control"], rob["max_joint_force"], rob["finger_force"],
                           may_sleep=not branching)
        self.retract_arm()
        cam = cfg["camera"]
        # the table is the only visible body now (the arm is hidden): the camera draws it once
        self.camera = RangeCamera(bc, camera_model(cam), cam["near"], cam["far"], static_body=self.table)
        # hiding the parked arm saves its meshes in every render, and changes no pixel only where
        # the camera cannot see it (the default pose); a camera that sees it gets it drawn and
        # masked, as while the hand holds a lift
        self.robot.drawn_when_parked = self._parked_arm_seen()
        self.robot.set_visible(self.robot.drawn_when_parked)
        self.object: int | None = None
        self.spec: ObjectSpec | None = None
        self.holding = False  # the hand holds the object up since the last lift

    # ---- the API ---------------------------------------------------------------------
    def reset(self, object_type: str, rng: np.random.Generator) -> Placement:
        """Remove any object, retract the arm, spawn ``object_type`` at a random resting placement."""
        if object_type not in SPECS:
            raise ValueError(f"unknown object type {object_type!r}; expected one of {list(SPECS)}")
        if self.object is not None:
            self.bc.removeBody(self.object)
        self.holding = False
        self.retract_arm()
        ws = self._workspace
        spec = SPECS[object_type]
        placement = sample_placement(spec, rng, (ws["x_min"], ws["x_max"]), (ws["y_min"], ws["y_max"]),
                                     ws["cylinder_lying_probability"])
        position, orientation = resting_pose(spec, placement)
        self.object = create_body(self.bc, spec, position, orientation)
        self.spec = spec
        for _ in range(self._settle["spawn_steps"]):
            self.step()
        return placement

    def sense(self, rng: np.random.Generator | None = None) -> np.ndarray:
        """(H, W) range image in metres, the robot filtered out; ``rng`` adds the camera noise."""
        exclude = (self.robot.body,)
        box = self._object_box()
        if not self.robot.visible:
            return self.camera.sense(exclude_bodies=exclude, rng=rng, within=box)
        # holding a lifted object, the arm reaches across the view, and its meshes are most of
        # a render's cost: draw only the links that may cover the table or the object
        robot = self.robot
        robot.show_links([link for link in robot.visual_links
                          if self.camera.may_show(robot.link_hull(link), beside=box)])
        try:
            return self.camera.sense(exclude_bodies=exclude, rng=rng)
        finally:
            robot.set_visible(True)

    def execute(self, action: str) -> None:
        """Perform ``action`` on the object through the arm's joints and let the scene settle."""
        self._require_object()
        if self.holding:
            _actions.release(self)
        _actions.perform(self, action)
        self.settle()

    def snapshot(self) -> Snapshot:
        """Save the world, to try several continuations from it (``restore``; a scene built
        with ``branching=True``)."""
        if self.robot.may_sleep:
            raise RuntimeError("snapshots of a scene whose parked arm sleeps do not continue exactly; "
                               "build it with Scene(sim_cfg, branching=True)")
        robot = self.robot
        return Snapshot(self.bc.saveState(), robot.finger_target, robot.visible, robot.asleep, self.holding)

    def restore(self, snap: Snapshot) -> None:
        """Put the world back as it was at ``snap`` (the same object must still be loaded).

        Continuing from a restored world is bit-identical to continuing from the original
        (tests/test_sim_sequences.py): PyBullet restores the contact cache too, and the arm
        is told its motor targets and sleep state again.
        """
        self.bc.restoreState(snap.state_id)
        self.robot.resume(snap.finger_target, snap.arm_visible, snap.arm_asleep)
        self.holding = snap.holding

    def forget(self, snap: Snapshot) -> None:
        """Free a snapshot's memory in PyBullet."""
        self.bc.removeState(snap.state_id)

    def object_pose(self) -> tuple[float, ...]:
        self._require_object()
        pos, orn = self.bc.getBasePositionAndOrientation(self.object)
        return (*pos, *orn)

    def close(self) -> None:
        self.bc.disconnect()

    # ---- used by the actions -------------------------------------------------------------
    def step(self) -> None:
        self.bc.stepSimulation()

    def _parked_arm_seen(self) -> bool:
        """Whether a render draws a pixel of the parked arm (conservatively: the table hidden).
        Ray casts (``equiangular``) see its collision shapes drawn or not."""
        if self.camera.model.model != "pinhole":
            return False
        self.robot.set_visible(True)
        try:
            return self.camera.draws(self.robot.body)
        finally:
            self.robot.set_visible(False)

    def retract_arm(self) -> None:
        """Fold the arm out of the camera's view (tests check that no pixel then sees it)."""
        self.robot.park(self._retract)

    def object_aabb(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.bc.getAABB(self.object)
        return np.asarray(lo), np.asarray(hi)

    def settle(self) -> int:
        """Step until the object is still for ``still_steps`` steps, has fallen off, or time is up."""
        s = self._settle
        max_steps = round(s["max_time"] / self.robot.dt)
        lin_tol, ang_tol, fallen_z = s["linear_velocity_tol"], s["angular_velocity_tol"], s["fallen_z"]
        # this loop runs a hundred steps per interaction: local names for the calls, and
        # norms of 3-vectors are cheaper in math than in numpy
        step, velocity, pose = self.step, self.bc.getBaseVelocity, self.bc.getBasePositionAndOrientation
        still = 0
        for n in range(max_steps):
            step()
            lin, ang = velocity(self.object)
            if math.hypot(*lin) < lin_tol and math.hypot(*ang) < ang_tol:
                still += 1
                if still >= s["still_steps"]:
                    return n + 1
            else:
                still = 0
            if pose(self.object)[0][2] < fallen_z:
                return n + 1
        return max_steps

    # ---- internals ---------------------------------------------------------------------
    def _object_box(self) -> tuple[np.ndarray, np.ndarray] | None:
        """A box that holds what the camera draws of the object: its bounding box, widened
        (Bullet's box is the collision shape's; the visual primitive of the same size lies
        within it)."""
        if self.object is None:
            return None
        lo, hi = self.object_aabb()
        return lo - _OBJECT_MARGIN, hi + _OBJECT_MARGIN

    def _build_table(self, t) -> int:
        half = [(t["x_max"] - t["x_min"]) / 2, (t["y_max"] - t["y_min"]) / 2, t["thickness"] / 2]
        centre = [(t["x_max"] + t["x_min"]) / 2, (t["y_max"] + t["y_min"]) / 2, -t["thickness"] / 2]
        col = self.bc.createCollisionShape(self.bc.GEOM_BOX, halfExtents=half)
        vis = self.bc.createVisualShape(self.bc.GEOM_BOX, halfExtents=half, rgbaColor=[0.6, 0.45, 0.3, 1])
        body = self.bc.createMultiBody(0, col, vis, centre)
        self.bc.changeDynamics(body, -1, lateralFriction=t["lateral_friction"])
        return body

    def _require_object(self) -> None:
        if self.object is None:
            raise RuntimeError("no object in the scene: call reset(object_type, rng) first")
