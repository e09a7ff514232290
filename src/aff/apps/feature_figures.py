"""The paper's Fig. 4 from ``features.parquet``: ``python -m aff.apps.feature_figures experiment=smoke``.

Writes into the experiment's ``figures/``:

* ``features_cylinder.png``: the 43 initial features of one cylinder (the first by
  interaction id), bars coloured by group (visibility, position, shape); in an experiment
  that simulates no cylinder (``sim.objects``), of the first object of the first type;
* ``features_by_object.png``: the same for the mean initial features of each object type.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

from aff.apps import stage_app  # noqa: E402
from aff.data.atomic import write_figure  # noqa: E402
from aff.data.features import POSITION_FEATURES, VISIBILITY_FEATURE, columns, feature_names, n_bins_of  # noqa: E402
from aff.data.shards import OBJECT_TYPES  # noqa: E402
from aff.paths import FEATURE_FIGURES, ExperimentPaths, required  # noqa: E402

GROUP_COLOURS = {"visibility": "tab:red", "position": "tab:blue", "shape": "tab:green"}


def plot_feature_figures(features_path: str | os.PathLike, figures_dir: str | os.PathLike) -> list[Path]:
    """Draw both figures from the initial features; returns the files written."""
    df = pd.read_parquet(required(features_path, "gather_features"))
    names = feature_names(n_bins_of(list(df.columns)))
    init = columns("init", names=names)
    one = example_interaction(df)
    figures_dir = Path(figures_dir)

    fig, ax = plt.subplots(figsize=(12, 3.5))
    _bars(ax, names, one[init].to_numpy(float))
    ax.set_title(f"Initial features of a {one.object_type} (interaction {one.interaction_id})")
    ax.legend(handles=_legend(), loc="upper right")
    written = [_save(fig, figures_dir / FEATURE_FIGURES[0])]

    means = df.groupby("object_type")[init].mean()
    present = [t for t in OBJECT_TYPES if t in means.index]
    fig, axes = plt.subplots(len(present), 1, figsize=(12, 2.2 * len(present)), sharex=True, squeeze=False)
    for ax, obj in zip(axes[:, 0], present):
        _bars(ax, names, means.loc[obj].to_numpy(float))
        ax.set_ylabel(obj, rotation=0, ha="right", va="center")
    axes[0, 0].set_title("Mean initial features per object type")
    axes[0, 0].legend(handles=_legend(), loc="upper right")
    written.append(_save(fig, figures_dir / FEATURE_FIGURES[1]))
    return written


def example_interaction(df: pd.DataFrame) -> pd.Series:
    """The row Fig. 4 draws: the first cylinder by interaction id, as the paper shows one; in an
    experiment without cylinders, the first interaction of the first object type it simulates."""
    cylinders = df[df.object_type.str.startswith("cylinder")]
    first_type = df[df.object_type == min(df.object_type.unique(), key=OBJECT_TYPES.index)]
    return (first_type if cylinders.empty else cylinders).sort_values("interaction_id").iloc[0]


def _group(name: str) -> str:
    if name == VISIBILITY_FEATURE:
        return "visibility"
    return "position" if name in POSITION_FEATURES else "shape"


def _bars(ax, names: tuple[str, ...], values: np.ndarray) -> None:
    ax.bar(np.arange(len(names)), values, color=[GROUP_COLOURS[_group(n)] for n in names])
    ax.set_xticks(np.arange(len(names)), names, rotation=90, fontsize=7)
    ax.axhline(0, color="black", linewidth=0.5)
    ax.set_xlim(-0.7, len(names) - 0.3)


def _legend():
    return [matplotlib.patches.Patch(color=c, label=g) for g, c in GROUP_COLOURS.items()]


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    write_figure(fig, path, dpi=120)
    return path


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    plot_feature_figures(exp.features, exp.feature_figures_dir)


if __name__ == "__main__":
    main()
