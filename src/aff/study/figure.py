"""The study's grouped-bar figure: groups are the headline numbers, bars the variants, heights
the means over seeds, error bars the sd over seeds (none for a one-seed variant, said in the legend)."""

from __future__ import annotations

import textwrap
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

# panels of the figure, by metric group (a group not named here, e.g. planning, gets a panel of its own)
PANELS = (
    ("Table 1: argmax accuracy", "Table 4: one input missing"),
    ("Table 2–3: p > 0.25", "object categories vs true types"),
)


def _panels(metrics) -> list[list]:
    groups = list(dict.fromkeys(m.group for m in metrics))
    named = [[m for m in metrics if m.group in panel] for panel in PANELS]
    rest = [[m for m in metrics if m.group == g] for g in groups if not any(g in p for p in PANELS)]
    return [p for p in named + rest if p]


def comparison_figure(table: pd.DataFrame, metrics: Sequence, seeds: Mapping[str, Sequence[int]]):
    """The figure (not yet saved) from :func:`aff.study.compare.compare`'s table: one panel per
    group of metrics, one bar group per metric, one bar per variant."""
    panels = _panels(metrics)
    variants = list(table["variant"])
    by_variant = table.set_index("variant")
    width = 0.8 / len(variants)
    colours = plt.get_cmap("tab10" if len(variants) <= 10 else "tab20")
    widest = max(map(len, panels))
    # an inch a bar group at least, so that its label (wrapped at 10 characters) stays clear of the next
    per_group = max(1.0, 0.2 * (len(variants) + 1))
    fig, axes = plt.subplots(len(panels), 1, figsize=(max(9.0, per_group * widest + 1.5), 3.6 * len(panels)),
                             squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        x = np.arange(len(panel))
        for i, variant in enumerate(variants):
            means = np.array([by_variant.loc[variant, f"{m.key}_mean"] for m in panel], dtype=float)
            sds = np.array([by_variant.loc[variant, f"{m.key}_sd"] for m in panel], dtype=float)
            n = len(seeds[variant])
            label = f"{variant} ({n} seeds)" if n >= 2 else f"{variant} (1 seed: no error bar)"
            ax.bar(x - 0.4 + width * (i + 0.5), np.nan_to_num(means), width, yerr=np.nan_to_num(sds) if n >= 2 else None,
                   capsize=2, color=colours(i), label=label, error_kw={"elinewidth": 0.8})
        ax.set_xticks(x, ["\n".join(textwrap.wrap(m.short, 10)) for m in panel], fontsize=8)
        ax.set_title(" · ".join(dict.fromkeys(m.group for m in panel)), fontsize=10)
        ax.set_ylabel("mean over seeds\n(fraction; NMI, ARI unitless)", fontsize=8)
        ax.set_xlim(-0.6, len(panel) - 0.4)
        ax.axhline(0.0, color="black", linewidth=0.6)
        ax.grid(axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle("Study comparison: bars are means over learning seeds, error bars the sd over seeds", fontsize=11)
    fig.tight_layout()
    return fig
