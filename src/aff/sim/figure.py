"""One interaction as a person would look at it: RGB view, range before and after."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aff.data.atomic import write_figure
from aff.sim.world import Scene


def scene_figure(cfg, out_path: str | Path, object_type: str, action: str) -> Path:
    """Simulate one interaction of ``cfg`` (seed ``cfg.seed``) and save the figure as PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scene = Scene(cfg.sim)
    try:
        rng = np.random.default_rng(np.random.SeedSequence([int(cfg.seed), 0, 0]))
        scene.reset(object_type, rng)
        rgb = scene.camera.render_rgb(width=4 * scene.camera.model.width, height=4 * scene.camera.model.height)
        before = scene.sense(rng)
        scene.execute(action)
        after = scene.sense(rng)
    finally:
        scene.close()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    axes[0].imshow(rgb)
    axes[0].set_title(f"{object_type}, before {action}")
    vmin, vmax = np.nanquantile(np.r_[before.ravel(), after.ravel()], [0.01, 0.99])
    for ax, img, title in ((axes[1], before, "range before (m)"), (axes[2], after, "range after (m)")):
        im = ax.imshow(img, cmap="viridis", vmin=vmin, vmax=vmax)
        ax.set_title(title + ", white = invalid")
        fig.colorbar(im, ax=ax, fraction=0.04)
    for ax in axes:
        ax.set_axis_off()
    fig.tight_layout()
    out_path = Path(out_path)
    write_figure(fig, out_path, dpi=100)
    return out_path
