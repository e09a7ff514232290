"""The perception parameters as one immutable value, built from the ``perception`` config."""

from __future__ import annotations

from dataclasses import dataclass

from aff.perception.geometry import Box


@dataclass(frozen=True)
class PerceptionParams:
    # segmentation, metres in the table frame: the object is what lies inside the
    # workspace box and at least table_margin above the table plane z = 0
    table_margin: float = 0.01
    x_min: float = -0.65
    x_max: float = 0.30
    y_min: float = -0.40
    y_max: float = 0.40
    z_max: float = 0.60
    edge_width: int = 2            # pixels removed at the object's edge
    median_size: int = 5           # odd window side, 1 = off
    gaussian_size: int = 5         # odd window side, 1 = off
    gaussian_sigma: float = 1.0    # pixels
    normal_neighbor: int = 2       # n of eq. (1), pixels
    n_bins: int = 18
    min_pixels: int = 20           # object pixels (after edge removal) for visibility 1

    @property
    def workspace(self) -> Box:
        return Box(lower=(self.x_min, self.y_min, self.table_margin), upper=(self.x_max, self.y_max, self.z_max))

    @classmethod
    def from_config(cls, perception) -> "PerceptionParams":
        """From the validated ``cfg.perception`` section."""
        ws = perception.workspace
        return cls(
            table_margin=float(perception.table_margin),
            x_min=float(ws.x_min), x_max=float(ws.x_max),
            y_min=float(ws.y_min), y_max=float(ws.y_max), z_max=float(ws.z_max),
            edge_width=int(perception.edge_width),
            median_size=int(perception.median_size),
            gaussian_size=int(perception.gaussian_size),
            gaussian_sigma=float(perception.gaussian_sigma),
            normal_neighbor=int(perception.normal_neighbor),
            n_bins=int(perception.n_bins),
            min_pixels=int(perception.min_pixels),
        )
