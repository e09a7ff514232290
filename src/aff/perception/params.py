"""The perception parameters as one immutable value, built from the ``perception`` config
(``aff.schema.Perception`` declares each one, its range and its default)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from aff.perception.geometry import Box


@dataclass(frozen=True)
class PerceptionParams:
    table_margin: float
    x_min: float
    x_max: float
    y_min: float
    y_max: float
    z_max: float
    edge_width: int
    median_size: int
    gaussian_size: int
    gaussian_sigma: float
    normal_neighbor: int
    n_bins: int
    min_pixels: int

    @property
    def workspace(self) -> Box:
        """The segmentation box: inside the workspace and at least table_margin above z = 0."""
        return Box(lower=(self.x_min, self.y_min, self.table_margin), upper=(self.x_max, self.y_max, self.z_max))

    @classmethod
    def from_config(cls, perception: Mapping) -> "PerceptionParams":
        """From the validated ``cfg.perception`` section."""
        ws = perception["workspace"]
        return cls(
            table_margin=float(perception["table_margin"]),
            x_min=float(ws["x_min"]), x_max=float(ws["x_max"]),
            y_min=float(ws["y_min"]), y_max=float(ws["y_max"]), z_max=float(ws["z_max"]),
            **{key: int(perception[key]) for key in ("edge_width", "median_size", "gaussian_size",
                                                      "normal_neighbor", "n_bins", "min_pixels")},
            gaussian_sigma=float(perception["gaussian_sigma"]),
        )
