"""Range images -> the paper's object feature vectors (visibility, position, shape).

Pipeline, each step vectorised over a stack of images:
segment by geometry -> remove the object's edge -> crop around what is left -> 3-D
points -> extend them by the median radius -> median -> masked Gaussian -> eq. (1)
normals -> angle histograms; position = min and max of the object's filtered points
along x, y, z.
"""

from __future__ import annotations

import numpy as np

from aff.data.camera_model import CameraModel
from aff.data.features import NON_SHAPE_FEATURES
from aff.perception import filters
from aff.perception.geometry import CameraRays
from aff.perception.histograms import angle_histograms
from aff.perception.normals import angles, normals
from aff.perception.params import PerceptionParams
from aff.perception.segmentation import Crops, object_mask, remove_edges

# feature layout (aff.data.features.feature_names): visibility, 6 position, 2*n_bins shape
N_NON_SHAPE = len(NON_SHAPE_FEATURES)
# images per stack of equally sized crops
_GROUP = 32


class ObjectFeaturizer:
    """Feature vectors of the object in range images from one camera."""

    def __init__(self, camera: CameraModel, params: PerceptionParams):
        self.camera, self.params = camera, params
        self.rays = CameraRays.of(camera)
        self.window = self.rays.range_window(params.workspace)

    @property
    def n_features(self) -> int:
        return N_NON_SHAPE + 2 * self.params.n_bins

    def __call__(self, range_m: np.ndarray) -> np.ndarray:
        """(N, H, W) float ranges in metres (NaN = no hit) -> (N, n_features) float32.

        An object with fewer than ``min_pixels`` pixels left after edge removal is not
        visible: its whole vector is 0 (visibility 0, position 0, histograms 0).
        """
        p = self.params
        expected = (self.camera.height, self.camera.width)
        if range_m.ndim != 3 or range_m.shape[1:] != expected:
            raise ValueError(f"range stack has shape {range_m.shape}, expected (N, {expected[0]}, {expected[1]})")
        core = remove_edges(object_mask(range_m, self.window), p.edge_width)
        visible = np.flatnonzero(core.sum(axis=(1, 2)) >= p.min_pixels)
        out = np.zeros((range_m.shape[0], self.n_features), dtype=np.float32)
        # Every image of a stack is cropped to the same size, so images of similar
        # object size are stacked together: the filters then run on little background.
        order = visible[np.argsort(_box_area(core[visible]), kind="stable")]
        for start in range(0, len(order), _GROUP):
            group = order[start:start + _GROUP]
            out[group] = self._visible(range_m[group], core[group])
        return out

    def _visible(self, range_m: np.ndarray, core: np.ndarray) -> np.ndarray:
        """Feature vectors of images whose object is visible (``core``: its pixels)."""
        p = self.params
        # the crop holds the object plus the ring that the median's extension fills
        radius = p.median_size // 2
        crops = Crops.around(core, pad=radius)
        core = crops.take(core)
        # Both filters work on the 3-D points, coordinate by coordinate, not on the range:
        # a range image of a plane is a non-linear function of the pixel, so smoothing
        # it bends a plane seen at a grazing angle by millimetres, whereas a weighted
        # mean of points of a plane stays on the plane.
        pts = self.rays.points(crops.take(range_m), crops.rows, crops.cols)
        pts = filters.median(filters.extend(pts, core, radius), p.median_size)
        pts = filters.masked_gaussian(pts, core, p.gaussian_size, p.gaussian_sigma)
        normal, has_normal = normals(pts, core, p.normal_neighbor)
        polar, azimuth = angles(normal)
        feats = np.empty((len(core), self.n_features), dtype=np.float32)
        feats[:, 0] = 1.0
        feats[:, 1:N_NON_SHAPE] = _extents(pts, core)
        feats[:, N_NON_SHAPE:] = angle_histograms(polar, azimuth, has_normal, p.n_bins)
        return feats


def _box_area(mask: np.ndarray) -> np.ndarray:
    """Area of each image's bounding box of ``mask`` (N, H, W) -> (N,)."""
    return mask.any(axis=2).sum(axis=1) * mask.any(axis=1).sum(axis=1)


def _extents(points: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(N, h, w, 3) points under (N, h, w) non-empty masks -> (N, 6) x_min, x_max, y_min, y_max, z_min, z_max."""
    # boolean indexing keeps C order, so each image's points are one contiguous run
    starts = np.concatenate([[0], np.cumsum(mask.sum(axis=(1, 2)))[:-1]])
    selected = points[mask]
    lo = np.minimum.reduceat(selected, starts, axis=0)
    hi = np.maximum.reduceat(selected, starts, axis=0)
    return np.stack([lo, hi], axis=-1).reshape(-1, 6)
