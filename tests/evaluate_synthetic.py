"""A small synthetic experiment for the evaluation tests: a features file honouring the
contract (object types with distinct features, effects that depend on type and action),
then the real learning stages on it, so evaluation reads exactly what learning writes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

import aff.config
from aff.evaluate import config as evaluate_config
from aff.learn import config as learn_config
from aff.data.features import columns, feature_names
from aff.data.shards import ACTIONS, OBJECT_TYPES
from aff.learn import layout

TYPES = OBJECT_TYPES[:4]


def write_features(path: Path, n_rows: int = 480, seed: int = 0) -> Path:
    rng = np.random.default_rng(seed)
    names = feature_names(18)
    object_type = rng.integers(len(TYPES), size=n_rows)
    action = rng.integers(len(ACTIONS), size=n_rows)
    centres = rng.normal(size=(len(TYPES), len(names))) * 2.0
    init = centres[object_type] + 0.3 * rng.normal(size=(n_rows, len(names)))
    # effect: type x action sets a displacement of the 7 non-shape features; balls vanish when pushed
    moves = rng.normal(size=(len(TYPES), len(ACTIONS), len(names))) * 1.5
    effect = moves[object_type, action] + 0.2 * rng.normal(size=(n_rows, len(names)))
    final = init + effect
    data = {"interaction_id": np.arange(n_rows, dtype=np.int64),
            "action": np.asarray(ACTIONS)[action],
            "split": np.where(rng.random(n_rows) < 0.25, "test", "train")}
    for state, values in (("init", init), ("final", final), ("effect", effect)):
        data.update(dict(zip(columns(state), values.T)))
    data["object_type"] = np.asarray(TYPES)[object_type]
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(data).to_parquet(path)
    return path


def compose(exp_dir: Path, grid_k=(2, 3), grid_b=(2,), overrides=()):
    """The smoke config pointed at ``exp_dir``, with a short autoencoder training."""
    cfg = aff.config.compose("smoke", [
        f"paths.exp_dir={exp_dir}", f"paths.features={exp_dir}/features.parquet",
        f"sweep.object_k=[{','.join(map(str, grid_k))}]", f"sweep.bottleneck=[{','.join(map(str, grid_b))}]",
        f"sweep.reference.object_k={grid_k[-1]}", f"sweep.reference.bottleneck={grid_b[-1]}",
        "ae.max_epochs=20", "cluster.n_init=2", *overrides])
    # only the groups this test reads: the other stages' checks are theirs to test
    learn_config.validate(cfg)
    evaluate_config.validate(cfg)
    return cfg


def learn(cfg, object_k: int, bottleneck: int) -> None:
    """Run learning's stage functions for one point (the shared ones only when missing)."""
    from aff.learn.stages import learn_autoencoder, learn_effects, learn_point, learn_svms

    exp = Path(cfg.paths.exp_dir)
    effects = layout.effects_dir(exp)
    if not (effects / layout.EFFECT_CATEGORIES).exists():
        learn_effects(cfg.paths.features, effects, cfg.cluster)
    ae_dir = layout.autoencoder_dir(exp, bottleneck)
    if not (ae_dir / layout.LATENT).exists():
        learn_autoencoder(cfg.paths.features, ae_dir, OmegaConf.merge(cfg.ae, {"bottleneck": bottleneck}))
    if not layout.svm_dir(exp).exists():
        learn_svms(cfg.paths.features, effects, layout.svm_dir(exp), cfg.svm)
    cluster = OmegaConf.merge(cfg.cluster, {"object_k": object_k})
    learn_point(cfg.paths.features, effects, ae_dir, layout.point_dir(exp, object_k, bottleneck), cluster=cluster,
                bottleneck=bottleneck, bn=cfg.bn, svm=cfg.svm, resolved_config=OmegaConf.to_yaml(cfg))
