"""A small synthetic experiment for the evaluation tests: a features file honouring the
contract (object types with distinct features, effects that depend on type and action),
then the real learning stages on it, so evaluation reads exactly what learning writes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

import aff.config
from aff.data.features import columns, feature_names
from aff.data.shards import ACTIONS, OBJECT_TYPES
from aff.paths import ExperimentPaths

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
        f"paths.results={exp_dir.parent}", f"exp_name={exp_dir.name}",
        f"sweep.object_k=[{','.join(map(str, grid_k))}]", f"sweep.bottleneck=[{','.join(map(str, grid_b))}]",
        f"sweep.reference.object_k={grid_k[-1]}", f"sweep.reference.bottleneck={grid_b[-1]}",
        "ae.max_epochs=20", "cluster.n_init=2", *overrides])
    aff.config.validate(cfg)
    return cfg


def learn(cfg, object_k: int, bottleneck: int) -> None:
    """Run learning's stage functions for one point (the shared ones only when missing)."""
    from aff.learn.stages import learn_autoencoder, learn_effects, learn_point, learn_svms

    exp = ExperimentPaths.from_config(cfg)
    if not exp.effect_categories.exists():
        learn_effects(exp.features, exp.effects_dir, cfg.cluster, inputs=cfg.inputs)
    if not exp.latent(bottleneck).exists():
        learn_autoencoder(exp.features, exp.ae_dir(bottleneck), OmegaConf.merge(cfg.ae, {"bottleneck": bottleneck}),
                          inputs=cfg.inputs)
    if not exp.svm_dir.exists():
        learn_svms(exp.features, exp.effects_dir, exp.svm_dir, cfg.svm, inputs=cfg.inputs)
    cluster = OmegaConf.merge(cfg.cluster, {"object_k": object_k})
    learn_point(exp.features, exp.effects_dir, exp.ae_dir(bottleneck), exp.point(object_k, bottleneck).dir, inputs=cfg.inputs, cluster=cluster,
                bottleneck=bottleneck, bn=cfg.bn, svm=cfg.svm, record=OmegaConf.to_yaml(aff.config.provenance(cfg, "learn_point")))
