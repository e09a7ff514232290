"""Figures of one sweep point (PNG, matplotlib's Agg backend), each written atomically."""

from __future__ import annotations

import os
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from aff.data.atomic import write_figure  # noqa: E402
from aff.evaluate.queries import FULL_QUESTIONS, Answer  # noqa: E402


def _save(fig, path: str | os.PathLike) -> None:
    write_figure(fig, path, dpi=110, bbox_inches="tight")


def _subset(n: int, max_points: int, seed: int) -> np.ndarray:
    if n <= max_points:
        return np.arange(n)
    return np.sort(np.random.default_rng(seed).choice(n, size=max_points, replace=False))


def _latent_3d(latent: np.ndarray) -> tuple[np.ndarray, str]:
    """Three plotted coordinates and how they were obtained (said in the title)."""
    d = latent.shape[1]
    if d == 3:
        return latent, "dims 1-3"
    if d > 3:
        # the three directions of largest variance: a faithful 3-d view of a wider space
        centred = latent - latent.mean(axis=0)
        _, _, vt = np.linalg.svd(centred, full_matrices=False)
        return centred @ vt[:3].T, f"first 3 principal components of {d} dims"
    padded = np.zeros((len(latent), 3))
    padded[:, :d] = latent
    return padded, f"{d} dims, remaining axes 0"


def latent_space(latent: np.ndarray, clusters: np.ndarray, object_types: np.ndarray,
                 views: Sequence[Sequence[float]], path, max_points: int = 4000, seed: int = 0,
                 space_name: str = "autoencoder latent space") -> None:
    """The paper's Fig. 5: object categories in the object space from several angles (top
    row), and the same points coloured by the true object type (bottom row)."""
    index = _subset(len(latent), max_points, seed)
    xyz, how = _latent_3d(np.asarray(latent, dtype=float)[index])
    clusters, object_types = np.asarray(clusters)[index], np.asarray(object_types)[index]
    types = sorted(set(object_types))
    order = np.random.default_rng(seed).permutation(len(index))
    fig = plt.figure(figsize=(4 * len(views), 8))
    cmap = plt.get_cmap("tab10")
    for col, (elev, azim) in enumerate(views):
        for row, (labels, names, title) in enumerate((
                (clusters, sorted(set(clusters)), "object category"),
                (np.array([types.index(t) for t in object_types]), types, "true object type"))):
            ax = fig.add_subplot(2, len(views), row * len(views) + col + 1, projection="3d")
            codes = labels if row else np.searchsorted(names, labels)
            # one scatter in random order: drawn group by group, the last group would hide the others
            ax.scatter(*xyz[order].T, s=3, c=[cmap(i % 10) for i in codes[order]], depthshade=False)
            ax.view_init(elev=elev, azim=azim)
            ax.set_title(f"{title}, view ({elev:g}, {azim:g})", fontsize=9)
            if col == len(views) - 1:
                handles = [Line2D([], [], ls="", marker="o", ms=4, color=cmap(i % 10), label=str(name))
                           for i, name in enumerate(names)]
                ax.legend(handles=handles, loc="center left", bbox_to_anchor=(1.05, 0.5), fontsize=7)
    fig.suptitle(f"Object categories in the {space_name} ({how}; {len(index)} rows)")
    _save(fig, path)


def effect_prototypes(effects: pd.DataFrame, categories: np.ndarray, path) -> None:
    """Mean non-shape effect (final - initial) per effect category, one panel each."""
    categories = np.asarray(categories)
    ks = sorted(set(categories))
    fig, axes = plt.subplots(1, len(ks), figsize=(3 * len(ks), 3.2), sharey=True, squeeze=False)
    names = [c.removeprefix("effect_") for c in effects.columns]
    for ax, k in zip(axes[0], ks):
        part = effects[categories == k]
        ax.bar(range(len(names)), part.mean().to_numpy(), yerr=part.std().to_numpy(), color="tab:blue")
        ax.axhline(0, color="black", lw=0.5)
        ax.set_xticks(range(len(names)), names, rotation=60, fontsize=8)
        ax.set_title(f"effect category {k} (n={len(part)})", fontsize=9)
    axes[0][0].set_ylabel("mean effect (final - initial), +- 1 sd")
    _save(fig, path)


def threshold_curves(answers: Mapping[str, Answer], svm_accuracy: Mapping[str, float], thresholds: np.ndarray,
                     marked: Sequence[float], path) -> None:
    """Sets {x : p(x) > t}: hit rate and mean set size against t, and hit rate against set
    size, where the SVM (one answer per row) is the point at set size 1."""
    from aff.evaluate.metrics import threshold_sets

    n = len(FULL_QUESTIONS)
    fig, axes = plt.subplots(3, n, figsize=(4.2 * n, 9.5), squeeze=False)
    for col, name in enumerate(FULL_QUESTIONS):
        curve = threshold_sets(answers[name].proba, answers[name].y_true, thresholds)
        hit, size, trade = axes[0][col], axes[1][col], axes[2][col]
        hit.plot(curve["threshold"], curve["hit_rate"], color="tab:blue", label="network: true value in set")
        hit.axhline(svm_accuracy[name], color="tab:red", ls="--", lw=1, label="SVM accuracy")
        size.plot(curve["threshold"], curve["mean_set_size"], color="tab:blue")
        for t in marked:
            hit.axvline(t, color="grey", lw=0.5, ls=":")
            size.axvline(t, color="grey", lw=0.5, ls=":")
        trade.plot(curve["mean_set_size"], curve["hit_rate"], color="tab:blue", marker=".", ms=3)
        trade.scatter([1.0], [svm_accuracy[name]], color="tab:red", zorder=3, label="SVM")
        hit.set_title(f"{name} prediction", fontsize=10)
        hit.set_ylim(0, 1.02)
        trade.set_ylim(0, 1.02)
        hit.set_xlabel("threshold t in p(x) > t", fontsize=8)
        size.set_xlabel("threshold t in p(x) > t", fontsize=8)
        trade.set_xlabel("mean set size", fontsize=8)
    axes[0][0].set_ylabel("hit rate")
    axes[1][0].set_ylabel("mean set size")
    axes[2][0].set_ylabel("hit rate")
    axes[0][0].legend(fontsize=8, loc="lower left")
    axes[2][0].legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    _save(fig, path)


def confusion_matrices(confusion: Mapping[str, pd.DataFrame], questions: Sequence[str], path,
                       action_names: Sequence[str] = ()) -> None:
    """Row-normalised confusion matrices (counts written in): network (top) and SVM (bottom)."""
    fig, axes = plt.subplots(2, len(questions), figsize=(3.8 * len(questions), 7.4), squeeze=False)
    for col, name in enumerate(questions):
        for row, method in enumerate(("bn", "svm")):
            counts = confusion[f"confusion_{method}_{name}"].to_numpy(dtype=float)
            share = counts / np.clip(counts.sum(axis=1, keepdims=True), 1, None)
            ax = axes[row][col]
            ax.imshow(share, vmin=0, vmax=1, cmap="Blues")
            for (i, j), value in np.ndenumerate(counts):
                if value:
                    ax.text(j, i, f"{int(value)}", ha="center", va="center", fontsize=6,
                            color="white" if share[i, j] > 0.5 else "black")
            ticks = range(len(counts))
            labels = list(action_names) if name == "action" and action_names else [str(t) for t in ticks]
            ax.set_xticks(ticks, labels, fontsize=7, rotation=45 if name == "action" else 0)
            ax.set_yticks(ticks, labels, fontsize=7)
            ax.set_title(f"{'network' if method == 'bn' else 'SVM'}: {name}", fontsize=9)
            ax.set_xlabel("predicted", fontsize=8)
            ax.set_ylabel("true", fontsize=8)
    fig.tight_layout()
    _save(fig, path)


def effect_heatmap(p_effect: np.ndarray, action_names: Sequence[str], path) -> None:
    """p(e | o, a) as one heat map per action: object categories as rows, effects as columns."""
    k, n_actions, n_effects = p_effect.shape
    fig, axes = plt.subplots(1, n_actions, figsize=(2.6 * n_actions + 1, 0.35 * k + 2), sharey=True)
    for a, ax in enumerate(np.atleast_1d(axes)):
        image = ax.imshow(p_effect[:, a, :], vmin=0, vmax=1, cmap="viridis", aspect="auto")
        for (o, e), value in np.ndenumerate(p_effect[:, a, :]):
            ax.text(e, o, f"{value:.2f}", ha="center", va="center", fontsize=6,
                    color="black" if value > 0.6 else "white")
        ax.set_title(action_names[a], fontsize=9)
        ax.set_xticks(range(n_effects))
        ax.set_xlabel("effect category")
        ax.set_yticks(range(k))
    np.atleast_1d(axes)[0].set_ylabel("object category")
    fig.colorbar(image, ax=axes, shrink=0.8, label="p(e | o, a)")
    _save(fig, path)


def sweep_heatmap(values: pd.DataFrame, title: str, reference: tuple[int, int], path,
                  paper_value: float | None = None, percent: bool = True) -> None:
    """One headline number over the sweep grid: object K as rows, bottleneck as columns, each
    cell's value printed in it; the paper's reference point framed (and its number, where the
    paper gives one, in the title). ``values`` has columns object_k, bottleneck, value."""
    grid = values.pivot(index="object_k", columns="bottleneck", values="value").sort_index().sort_index(axis=1)
    cells = grid.to_numpy(dtype=float)
    fig, ax = plt.subplots(figsize=(1.3 * cells.shape[1] + 2.4, 1.0 * cells.shape[0] + 1.6))
    image = ax.imshow(cells, cmap="viridis", aspect="auto")
    low, high = np.nanmin(cells), np.nanmax(cells)
    for (i, j), value in np.ndenumerate(cells):
        text = "n/a" if np.isnan(value) else (f"{100 * value:.1f}%" if percent else f"{value:.3f}")
        # dark text on the bright end of viridis, light text elsewhere
        bright = high > low and (value - low) / (high - low) > 0.6
        ax.text(j, i, text, ha="center", va="center", fontsize=10, color="black" if bright else "white")
    ax.set_xticks(range(cells.shape[1]), [str(b) for b in grid.columns])
    ax.set_yticks(range(cells.shape[0]), [str(k) for k in grid.index])
    ax.set_xlabel("bottleneck (latent dimensions)")
    ax.set_ylabel("object K")
    k, b = reference
    if k in grid.index and b in grid.columns:
        row, col = list(grid.index).index(k), list(grid.columns).index(b)
        ax.add_patch(plt.Rectangle((col - 0.5, row - 0.5), 1, 1, fill=False, edgecolor="red", lw=2.5))
    paper = "" if paper_value is None else (f"; paper {100 * paper_value:.1f}%" if percent else f"; paper {paper_value:.3f}")
    ax.set_title(f"{title}\nred frame: the paper's point, K = {k}, bottleneck = {b}{paper}", fontsize=9)
    fig.colorbar(image, ax=ax, shrink=0.8)
    _save(fig, path)
