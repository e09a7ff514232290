"""Finding the object in a range image by geometry alone, and cutting it out.

The object is every pixel whose ray's first hit lies inside the workspace box, whose
floor is ``table_margin`` above the table plane z = 0: the table, the floor beyond it and
anything outside the workspace fall outside the box. No simulator ids are used, so a real
robot's range images go through the same code.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def object_mask(range_m: np.ndarray, window: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """(N, H, W) ranges -> bool mask of object pixels; NaN (no hit) is never object."""
    enter, exit_ = window
    return (range_m > enter) & (range_m < exit_)


def remove_edges(mask: np.ndarray, width: int) -> np.ndarray:
    """Drop every object pixel within ``width`` pixels (chessboard distance) of a
    non-object pixel or of the image border.

    Range cameras give mixed, unreliable values where a pixel straddles the object's
    silhouette; removing a rim also removes isolated pixels that noise lifted above
    the table margin.
    """
    # a square erosion is separable: one pixel at a time along rows, then along columns
    # (boolean slices: several times faster than scipy's generic minimum filter)
    out = mask
    for axis in (1, 2):
        for _ in range(width):
            out = _erode1(out, axis)
    return out


def _erode1(mask: np.ndarray, axis: int) -> np.ndarray:
    """Keep pixels whose two neighbours along ``axis`` are set (outside the image: unset)."""
    out = np.zeros_like(mask)
    inner = [slice(None)] * mask.ndim
    before, after = list(inner), list(inner)
    inner[axis], before[axis], after[axis] = slice(1, -1), slice(None, -2), slice(2, None)
    out[tuple(inner)] = mask[tuple(inner)] & mask[tuple(before)] & mask[tuple(after)]
    return out


@dataclass(frozen=True)
class Crops:
    """Where a stack of equally sized crops sits in its images."""

    rows: np.ndarray  # (N, h) image row of each crop row
    cols: np.ndarray  # (N, w) image column of each crop column

    @classmethod
    def around(cls, mask: np.ndarray, pad: int) -> "Crops":
        """The smallest common crop size holding every image's mask plus ``pad`` pixels,
        placed per image around its mask and kept inside the image (images without
        object pixels get a crop in the corner, which holds no object pixels)."""
        n, height, width = mask.shape
        rows_any, cols_any = mask.any(axis=2), mask.any(axis=1)
        r0, r1 = _span(rows_any)
        c0, c1 = _span(cols_any)
        h = min(height, int((r1 - r0).max(initial=0)) + 2 * pad)
        w = min(width, int((c1 - c0).max(initial=0)) + 2 * pad)
        rs = np.clip(r0 - pad, 0, height - h)
        cs = np.clip(c0 - pad, 0, width - w)
        return cls(rows=rs[:, None] + np.arange(h), cols=cs[:, None] + np.arange(w))

    def take(self, images: np.ndarray) -> np.ndarray:
        """(N, H, W, ...) -> (N, h, w, ...) crops."""
        n = np.arange(images.shape[0])[:, None, None]
        return images[n, self.rows[:, :, None], self.cols[:, None, :]]


def _span(any_: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First index and one past the last index of True along axis 1 (0, 0 if none)."""
    has = any_.any(axis=1)
    first = np.argmax(any_, axis=1)
    last = any_.shape[1] - np.argmax(any_[:, ::-1], axis=1)
    return np.where(has, first, 0), np.where(has, last, 0)
