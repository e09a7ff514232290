"""The features contract: ``results/<exp>/features.parquet``, one row per interaction.

Columns: ``interaction_id``, ``action``, ``split`` (``train``/``test``), then
``init_<f>``, ``final_<f>``, ``effect_<f>`` for every feature name ``<f>`` of
:func:`feature_names` in order, then ground truth for evaluation only (``object_type``
and the other ``object_*`` / ``pose_*`` columns the shards carry).
"""

from __future__ import annotations

POSITION_FEATURES = ("x_min", "x_max", "y_min", "y_max", "z_min", "z_max")
VISIBILITY_FEATURE = "visibility"
# The paper's effect categories use only these (section 4.2): shape effects carry no action information.
NON_SHAPE_FEATURES = (VISIBILITY_FEATURE, *POSITION_FEATURES)
STATES = ("init", "final", "effect")
SPLITS = ("train", "test")


def shape_feature_names(n_bins: int = 18) -> tuple[str, ...]:
    width = max(2, len(str(n_bins - 1)))
    return tuple(f"polar_{i:0{width}d}" for i in range(n_bins)) + tuple(
        f"azimuth_{i:0{width}d}" for i in range(n_bins)
    )


def feature_names(n_bins: int = 18) -> tuple[str, ...]:
    """visibility, x_min..z_max, polar_00.., azimuth_00.. (43 names for 18 bins)."""
    return (VISIBILITY_FEATURE, *POSITION_FEATURES, *shape_feature_names(n_bins))


def columns(state: str, n_bins: int = 18, names: tuple[str, ...] | None = None) -> list[str]:
    """Column names of one state (``init``, ``final`` or ``effect``)."""
    if state not in STATES:
        raise ValueError(f"state {state!r} unknown; expected one of {STATES}")
    return [f"{state}_{f}" for f in (names or feature_names(n_bins))]


def n_bins_of(column_names: list[str]) -> int:
    """Histogram bin count of a features table, read off its ``init_polar_*`` columns."""
    n = sum(1 for c in column_names if c.startswith("init_polar_"))
    if n == 0:
        raise ValueError("features table has no init_polar_* columns")
    return n
