"""The simulated range camera: exact ranges along the rays of an ``aff.data.CameraModel``.

Two ways to get the range along each ray, one per camera model:

* ``pinhole``: PyBullet's tiny renderer depth buffer, converted exactly -- the OpenGL
  depth ``d`` gives the z-depth ``far*near/(far-(far-near)*d)`` and the range along a
  ray is that depth divided by the cosine between the ray and the optical axis. About
  ten times faster than ray casting, so it is the default.
* ``equiangular``: the paper's ray array, cast with ``rayTestBatch`` (at most 16383 rays
  per call).

The robot filters itself out of its own range image (as a real robot does with its
kinematic model): pixels that see the robot are invalid (NaN), like pixels that see
nothing. Noise is zero-mean Gaussian on the valid ranges, variance in cm^2.

The tiny renderer shades every pixel a surface covers, and the table covers the whole
image: drawing it was two thirds of a render without the arm. The table never moves, so
the pinhole camera draws it once (``static_body``) and then only what stands on it; a
z-buffer keeps the nearer surface per pixel, so the per-pixel minimum of the two depth
buffers is the depth buffer of the whole scene, bit for bit. Outside the pixels the bodies
on the table can cover (their bounding box, projected) the image is the table's, so only
that window is rendered: an off-centre frustum with the same rays, whose depths agree with
a whole render's to the last bit of float32, a micrometre of range (so a range rounded to
the shards' millimetre differs in about one pixel of a hundred images; tests/test_sim_shortcuts.py).
"""

from __future__ import annotations

import math

import numpy as np

from aff.data.camera_model import CameraModel, look_at

_MAX_RAYS_PER_CALL = 16383


def camera_model(cam_cfg) -> CameraModel:
    """The CameraModel for the ``sim.camera`` config: pose from ``position``/``target``."""
    width, height = int(cam_cfg["width"]), int(cam_cfg["height"])
    res = float(cam_cfg["angular_resolution_deg"])
    common = dict(width=width, height=height, model=cam_cfg["model"], angular_resolution_deg=res,
                  T_table_camera=look_at(cam_cfg["position"], cam_cfg["target"]),
                  noise_variance_cm2=float(cam_cfg["noise_variance_cm2"]))
    if cam_cfg["model"] == "pinhole":
        # same angular step as the paper's camera at the image centre. The principal point
        # is where the tiny renderer puts it (it samples pixel corners, and flips rows):
        # tests/test_sim_camera.py checks every pixel against exact ray-box geometry.
        f = 1.0 / math.tan(math.radians(res))
        return CameraModel(fx=f, fy=f, cx=width / 2, cy=height / 2 - 1, **common)
    return CameraModel(**common)


class RangeCamera:
    """Senses range images of a PyBullet scene for one fixed CameraModel."""

    def __init__(self, bc, model: CameraModel, near: float, far: float, static_body: int | None = None):
        """``static_body``: a body that never moves nor changes (the table), drawn once, here:
        it must then be the only visible body."""
        self.bc, self.model, self.near, self.far = bc, model, near, far
        T = model.transform
        self._origin = T[:3, 3]
        self._rays_camera = model.ray_directions()                      # (H, W, 3) unit
        self._rays_table = self._rays_camera @ T[:3, :3].T              # (H, W, 3) unit
        self._sigma_m = math.sqrt(model.noise_variance_cm2) / 100.0
        if model.model == "pinhole":
            self._view = self._view_matrix()
            fov_v = math.degrees(2 * math.atan((model.height / 2) / model.fy))
            self._proj = bc.computeProjectionMatrixFOV(fov_v, model.width / model.height, near, far)
            # the frustum's half extents on the near plane, to cut windows out of it
            self._near_top = near * math.tan(math.radians(fov_v) / 2)
            self._near_right = self._near_top * model.width / model.height
            self._view_proj = (np.asarray(self._proj).reshape(4, 4).T
                               @ np.asarray(self._view).reshape(4, 4).T)   # column-major lists
        self._static_body = static_body if model.model == "pinhole" else None
        if self._static_body is not None:
            self._static_colour = list(bc.getVisualShapeData(static_body)[0][7])
            self._static_depth, self._static_seg = self._depth_and_segmentation()
            # seen pixels of the static body summed over every top-left rectangle of the
            # image, with a zero row and column in front: any window's count in four look-ups
            self._static_seen = np.pad((self._static_seg >= 0).cumsum(0).cumsum(1), ((1, 0), (1, 0)))
            self._show_static(False)

    def sense(self, exclude_bodies: tuple[int, ...] = (), rng: np.random.Generator | None = None,
              within=None) -> np.ndarray:
        """(H, W) float64 range in metres, NaN where nothing (or an excluded body) is seen.

        ``rng`` adds the camera's Gaussian noise; without it the ranges are exact. ``within``:
        see :meth:`render_depth`.
        """
        if self.model.model == "pinhole":
            rng_m = self.render_depth(exclude_bodies, within)
        else:
            rng_m = self.cast_rays(exclude_bodies)
        if rng is not None and self._sigma_m > 0:
            noise = rng.normal(0.0, self._sigma_m, size=rng_m.shape)
            rng_m = rng_m + noise   # NaN stays NaN
        return rng_m

    def render_depth(self, exclude_bodies: tuple[int, ...] = (), within=None) -> np.ndarray:
        """Exact range along each pinhole ray from the tiny renderer's depth buffer.

        ``within``: (lower, upper) corners of a table-frame box that holds every visible body
        but the static one; the camera then renders only the pixels the box may cover.
        """
        if self._static_body is None:
            d, seg = self._depth_and_segmentation()
        else:
            d, seg = self._static_depth.copy(), self._static_seg.copy()
            rows, cols = self._window(within)
            whole = (rows, cols) == (slice(0, self.model.height), slice(0, self.model.width))
            if rows.start < rows.stop and cols.start < cols.stop:
                wd, wseg = self._depth_and_segmentation() if whole else self._depth_and_segmentation(rows, cols)
                # on a tie the static body wins, as it does drawn first in the same render
                behind = d[rows, cols] <= wd
                d[rows, cols] = np.where(behind, d[rows, cols], wd)
                seg[rows, cols] = np.where(behind, seg[rows, cols], wseg)
        d = d.astype(np.float64)
        z = self.far * self.near / (self.far - (self.far - self.near) * d)
        out = z / self._rays_camera[..., 2]
        invalid = (d >= 1.0) | (seg < 0) | np.isin(seg, exclude_bodies)
        out[invalid] = np.nan
        return out

    def draws(self, body: int) -> bool:
        """Whether a render of the visible bodies, the static one left out, has a pixel of ``body``."""
        _, seg = self._depth_and_segmentation()
        return bool((seg == body).any())

    def may_show(self, hull: np.ndarray, beside=None) -> bool:
        """Whether a body within the convex hull of the points ``hull`` ((N, 3), table frame)
        may change a pixel of the range image, the static body and what lies in the box
        ``beside`` being all else there is to see: a body that covers only pixels where
        nothing else is seen is excluded from the image as those pixels are (both are invalid)."""
        if self._static_body is None:
            return True
        rows, cols = self._window_of(hull)
        if rows.start >= rows.stop or cols.start >= cols.stop:
            return False                      # out of the view
        if beside is not None:
            near_rows, near_cols = self._window(beside)
            if (max(rows.start, near_rows.start) < min(rows.stop, near_rows.stop)
                    and max(cols.start, near_cols.start) < min(cols.stop, near_cols.stop)):
                return True
        seen = self._static_seen
        return bool(seen[rows.stop, cols.stop] - seen[rows.start, cols.stop]
                    - seen[rows.stop, cols.start] + seen[rows.start, cols.start])

    def _show_static(self, shown: bool) -> None:
        """Draw the static body in renders or not (the tiny renderer skips zero alpha)."""
        if self._static_body is not None:
            rgba = self._static_colour[:3] + [self._static_colour[3] if shown else 0.0]
            self.bc.changeVisualShape(self._static_body, -1, rgbaColor=rgba)

    def _window(self, within) -> tuple[slice, slice]:
        """Rows and columns of the pixels the box ``within`` may cover (all, without a box or
        when part of it is behind the camera), a pixel of margin around them."""
        if within is None:
            return slice(0, self.model.height), slice(0, self.model.width)
        lo, hi = within
        return self._window_of(np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                                         for z in (lo[2], hi[2])]))

    def _window_of(self, hull: np.ndarray) -> tuple[slice, slice]:
        """Rows and columns of the pixels the convex hull of the points ``hull`` ((N, 3),
        table frame) may cover, as ``_window``: a triangle projects into the hull of its
        projected corners, so a body drawn within the hull lands inside these pixels."""
        h, w = self.model.height, self.model.width
        clip = np.c_[hull, np.ones(len(hull))] @ self._view_proj.T
        if (clip[:, 3] <= self.near).any():
            return slice(0, h), slice(0, w)
        col = (clip[:, 0] / clip[:, 3] + 1) / 2 * w
        row = (1 - clip[:, 1] / clip[:, 3]) / 2 * h        # image rows run down
        return (slice(max(0, math.floor(row.min()) - 1), min(h, math.ceil(row.max()) + 1)),
                slice(max(0, math.floor(col.min()) - 1), min(w, math.ceil(col.max()) + 1)))

    def _depth_and_segmentation(self, rows: slice | None = None, cols: slice | None = None
                                ) -> tuple[np.ndarray, np.ndarray]:
        """The tiny renderer's float32 depth buffer and segmentation of the visible bodies, in
        the window ``rows`` x ``cols`` of the image (default: all of it)."""
        h, w = self.model.height, self.model.width
        proj = self._proj
        if rows is not None:
            top, right = self._near_top, self._near_right
            proj = self.bc.computeProjectionMatrix(-right + 2 * right * cols.start / w, -right + 2 * right * cols.stop / w,
                                                   top - 2 * top * rows.stop / h, top - 2 * top * rows.start / h,
                                                   self.near, self.far)
            h, w = rows.stop - rows.start, cols.stop - cols.start
        _, _, _, depth, seg = self.bc.getCameraImage(w, h, self._view, proj, renderer=self.bc.ER_TINY_RENDERER)
        return np.asarray(depth, dtype=np.float32).reshape(h, w), np.asarray(seg).reshape(h, w)

    def render_rgb(self, width: int, height: int) -> np.ndarray:
        """(height, width, 3) uint8 picture from the camera's pose (for people, not data)."""
        view = self._view_matrix()
        fov_v = 2 * math.degrees(math.atan(math.tan(math.radians(self.model.angular_resolution_deg))
                                           * self.model.height / 2))
        proj = self.bc.computeProjectionMatrixFOV(fov_v, width / height, self.near, self.far)
        self._show_static(True)
        try:
            rgba = self.bc.getCameraImage(width, height, view, proj, renderer=self.bc.ER_TINY_RENDERER)[2]
        finally:
            self._show_static(False)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3]

    def _view_matrix(self):
        """OpenGL view matrix of the camera's pose (image up = camera -y)."""
        T = self.model.transform
        eye, z, y = T[:3, 3], T[:3, 2], T[:3, 1]
        return self.bc.computeViewMatrix(eye.tolist(), (eye + z).tolist(), (-y).tolist())

    def cast_rays(self, exclude_bodies: tuple[int, ...] = ()) -> np.ndarray:
        """Exact range along every ray of the model by ray casting (any camera model)."""
        h, w = self.model.height, self.model.width
        dirs = self._rays_table.reshape(-1, 3)
        starts = np.broadcast_to(self._origin, dirs.shape)
        ends = self._origin + dirs * self.far
        out = np.full(h * w, np.nan)
        for lo in range(0, len(dirs), _MAX_RAYS_PER_CALL):
            hi = min(lo + _MAX_RAYS_PER_CALL, len(dirs))
            hits = self.bc.rayTestBatch(starts[lo:hi].tolist(), ends[lo:hi].tolist())
            for k, hit in enumerate(hits):
                if hit[0] >= 0 and hit[0] not in exclude_bodies:
                    out[lo + k] = hit[2] * self.far
        return out.reshape(h, w)
