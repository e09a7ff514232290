"""The seven object types of the paper, built from PyBullet primitives.

``object_size`` in the shards holds three type-specific dimensions in metres:

=================  ==========================================================
ball_*             (diameter, diameter, diameter)
cylinder_*         (diameter, diameter, length along the axis)
box_*              (extent along the box's own x, y, z axes)
pitcher            (body diameter, reach from body axis to handle's outer edge,
                   height)
=================  ==========================================================

Sizes are chosen so that the small objects fit between the Panda's fingers (at most
8 cm apart) and the large ones do not, so that a lift can fail for a real reason.
Cylinders stand upright or lie on their side (then they roll when pushed across their
axis and slide when pushed along it); pitchers always stand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aff.data.shards import OBJECT_TYPES


@dataclass(frozen=True)
class ObjectSpec:
    shape: str                      # "ball", "cylinder", "box" or "pitcher"
    size: tuple[float, float, float]  # as documented in the module docstring
    mass: float                     # kg
    lateral_friction: float
    rolling_friction: float
    spinning_friction: float

    @property
    def symmetric_about_z(self) -> bool:
        """Yaw would change nothing (balls; upright cylinders are handled per pose)."""
        return self.shape == "ball"


SPECS: dict[str, ObjectSpec] = {
    "ball_small": ObjectSpec("ball", (0.06, 0.06, 0.06), 0.10, 0.5, 0.0005, 0.0005),
    "ball_large": ObjectSpec("ball", (0.12, 0.12, 0.12), 0.40, 0.5, 0.0005, 0.0005),
    "cylinder_small": ObjectSpec("cylinder", (0.05, 0.05, 0.11), 0.20, 0.5, 0.001, 0.001),
    "cylinder_large": ObjectSpec("cylinder", (0.10, 0.10, 0.16), 0.80, 0.5, 0.001, 0.001),
    "box_small": ObjectSpec("box", (0.04, 0.05, 0.06), 0.12, 0.6, 0.0, 0.001),
    "box_large": ObjectSpec("box", (0.12, 0.16, 0.10), 0.90, 0.6, 0.0, 0.001),
    "pitcher": ObjectSpec("pitcher", (0.09, 0.085, 0.15), 0.45, 0.6, 0.0, 0.001),
}
assert tuple(SPECS) == OBJECT_TYPES, "every contract object type needs a spec, in order"

# pitcher handle: a C of three bars outside the body, in the body's +x direction
_HANDLE_BAR = 0.015  # square cross-section side, m


@dataclass(frozen=True)
class Placement:
    """Where an object is spawned: resting on the table, table frame."""
    x: float
    y: float
    yaw: float
    lying: bool  # cylinders only: axis horizontal


def sample_placement(spec: ObjectSpec, rng: np.random.Generator,
                     x_range: tuple[float, float], y_range: tuple[float, float],
                     lying_probability: float) -> Placement:
    """A random reachable resting placement; yaw only where the shape is not symmetric."""
    x = float(rng.uniform(*x_range))
    y = float(rng.uniform(*y_range))
    lying = spec.shape == "cylinder" and bool(rng.random() < lying_probability)
    symmetric = spec.symmetric_about_z or (spec.shape == "cylinder" and not lying)
    yaw = 0.0 if symmetric else float(rng.uniform(-math.pi, math.pi))
    return Placement(x, y, yaw, lying)


def resting_pose(spec: ObjectSpec, placement: Placement) -> tuple[tuple[float, float, float],
                                                                  tuple[float, float, float, float]]:
    """Base position and quaternion (table frame) for ``placement``, touching the table."""
    d0, _, d2 = spec.size
    if spec.shape == "ball":
        z = d0 / 2
    elif spec.shape == "cylinder" and placement.lying:
        z = d0 / 2
    else:
        z = d2 / 2
    # PyBullet cylinders have their axis along local z; lying = rotated 90 deg about x
    roll = math.pi / 2 if placement.lying else 0.0
    quat = _euler_to_quat(roll, 0.0, placement.yaw)
    return (placement.x, placement.y, z), quat


def create_body(bc, spec: ObjectSpec, position, orientation) -> int:
    """Create the object's multibody in client ``bc``; its base frame is the object centre."""
    d0, d1, d2 = spec.size
    if spec.shape == "ball":
        col = bc.createCollisionShape(bc.GEOM_SPHERE, radius=d0 / 2)
        vis = bc.createVisualShape(bc.GEOM_SPHERE, radius=d0 / 2, rgbaColor=[0.85, 0.2, 0.2, 1])
    elif spec.shape == "cylinder":
        col = bc.createCollisionShape(bc.GEOM_CYLINDER, radius=d0 / 2, height=d2)
        vis = bc.createVisualShape(bc.GEOM_CYLINDER, radius=d0 / 2, length=d2, rgbaColor=[0.2, 0.5, 0.85, 1])
    elif spec.shape == "box":
        half = [d0 / 2, d1 / 2, d2 / 2]
        col = bc.createCollisionShape(bc.GEOM_BOX, halfExtents=half)
        vis = bc.createVisualShape(bc.GEOM_BOX, halfExtents=half, rgbaColor=[0.2, 0.7, 0.3, 1])
    elif spec.shape == "pitcher":
        col, vis = _pitcher_shapes(bc, spec)
    else:
        raise ValueError(f"unknown object shape {spec.shape!r}")
    body = bc.createMultiBody(baseMass=spec.mass, baseCollisionShapeIndex=col,
                              baseVisualShapeIndex=vis, basePosition=position,
                              baseOrientation=orientation)
    bc.changeDynamics(body, -1, lateralFriction=spec.lateral_friction,
                      rollingFriction=spec.rolling_friction, spinningFriction=spec.spinning_friction,
                      restitution=0.1)
    return body


def _pitcher_shapes(bc, spec: ObjectSpec) -> tuple[int, int]:
    """Compound shape: a cylindrical body and a C-shaped handle of three bars on its +x side."""
    diameter, reach, height = spec.size
    r = diameter / 2
    bar = _HANDLE_BAR
    grip_x = reach - bar / 2                     # outer vertical bar's centre
    strut_len = reach - r + 0.005                # overlaps the body wall a little
    strut_x = r - 0.005 + strut_len / 2
    grip_len = 0.6 * height
    strut_z = grip_len / 2 - bar / 2
    types = [bc.GEOM_CYLINDER, bc.GEOM_BOX, bc.GEOM_BOX, bc.GEOM_BOX]
    half_extents = [[0, 0, 0], [bar / 2, bar / 2, grip_len / 2],
                    [strut_len / 2, bar / 2, bar / 2], [strut_len / 2, bar / 2, bar / 2]]
    positions = [[0, 0, 0], [grip_x, 0, 0.05 * height], [strut_x, 0, 0.05 * height + strut_z],
                 [strut_x, 0, 0.05 * height - strut_z]]
    col = bc.createCollisionShapeArray(shapeTypes=types, radii=[r, 0, 0, 0], lengths=[height, 0, 0, 0],
                                       halfExtents=half_extents, collisionFramePositions=positions)
    colour = [0.9, 0.75, 0.3, 1]
    vis = bc.createVisualShapeArray(shapeTypes=types, radii=[r, 0, 0, 0], lengths=[height, 0, 0, 0],
                                    halfExtents=half_extents, visualFramePositions=positions,
                                    rgbaColors=[colour] * 4)
    return col, vis


def _euler_to_quat(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """Same convention as PyBullet's getQuaternionFromEuler (x, y, z fixed axes), xyzw."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)
