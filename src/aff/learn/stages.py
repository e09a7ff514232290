"""The four learning stages, as plain functions of explicit paths and config sections.

Fit once what the sweep (object K x bottleneck) does not change, then per point:

1. ``learn_effects``      features -> ``effects_dir``: effect K-means, effect categories
2. ``learn_autoencoder``  features -> ``autoencoder_dir``: autoencoder, loss per epoch, latent codes
3. ``learn_svms``         features + effects -> ``svm_dir``: the four shared SVM baselines
4. ``learn_point``        features + effects (+ autoencoder) -> ``point_dir``: object
   K-means, ``categories.parquet``, the Bayesian network, SVM (b), the resolved config

Every model is fitted on the train split only; categories are predicted for every row.
The section arguments are the config groups as mappings (``cfg.cluster`` etc.). Every
file is written atomically; data-dependent limits are checked before any fitting.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd
import pyarrow as pa
from tqdm import tqdm

from aff.config import require
from aff.data.atomic import write_parquet, write_text
from aff.learn import layout
from aff.learn.autoencoder import AutoencoderEmbedding
from aff.learn.bayesnet import AffordanceNetwork
from aff.learn.categories import effect_model, kmeans, labels, load_model, save_model, space_model
from aff.learn.inputs import (action_index, check_k, effect_category_columns, object_columns, read_features,
                              train_mask)
from aff.learn.layout import SHARED_BASELINES
from aff.learn.svm import BaselineSVM, baseline_xy, save_baseline

PathLike = str | os.PathLike


def learn_effects(features: PathLike, out_dir: PathLike, cluster: Mapping) -> None:
    df = read_features(features)
    train = train_mask(df)
    check_k("cluster.effect_k", cluster["effect_k"], int(train.sum()))
    X = df[effect_category_columns()].to_numpy(dtype=np.float64)
    model = effect_model(cluster["effect_k"], cluster["n_init"], cluster["max_iter"], cluster["seed"]).fit(X[train])
    out_dir = Path(out_dir)
    save_model(model, out_dir / layout.EFFECT_MODEL)
    _write_ids(df, {"effect_category": labels(model, X)}, out_dir / layout.EFFECT_CATEGORIES)


def learn_autoencoder(features: PathLike, out_dir: PathLike, ae: Mapping) -> None:
    df = read_features(features)
    cols = object_columns(df)
    require(ae["bottleneck"] < len(cols), "ae.bottleneck", ae["bottleneck"],
            f"an integer below the {len(cols)} object features of {features}")
    X = df[cols].to_numpy(dtype=np.float64)
    model = AutoencoderEmbedding(**{k: ae[k] for k in AutoencoderEmbedding().get_params()}).fit(X[train_mask(df)])
    out_dir = Path(out_dir)
    model.save(out_dir / layout.AE_MODEL)
    loss = pd.DataFrame(model.history_, columns=["epoch", "train_loss", "val_loss"])
    write_text(loss.to_csv(index=False), out_dir / layout.AE_LOSS)
    z = model.transform(X)
    _write_ids(df, {f"z_{i}": z[:, i] for i in range(z.shape[1])}, out_dir / layout.LATENT)


def learn_svms(features: PathLike, effects_dir: PathLike, out_dir: PathLike, svm: Mapping) -> None:
    df = read_features(features)
    categories = _read_effect_categories(effects_dir, df)
    train = df[train_mask(df)]
    for name in tqdm(SHARED_BASELINES, desc="svm baselines", file=sys.stderr):
        X, y = baseline_xy(name, train, categories)
        save_baseline(svm_from_config(svm).fit(X, y), Path(out_dir) / layout.svm_file(name))


def learn_point(features: PathLike, effects_dir: PathLike, ae_dir: PathLike | None, out_dir: PathLike, *, cluster: Mapping,
                bottleneck: int, bn: Mapping, svm: Mapping, resolved_config: str) -> None:
    """One sweep point; ``ae_dir`` is read only when ``cluster.space`` is ``ae``."""
    df = read_features(features)
    train = train_mask(df)
    check_k("cluster.object_k", cluster["object_k"], int(train.sum()))
    effects = _read_effect_categories(effects_dir, df)
    out_dir = Path(out_dir)

    space = _object_space(df, train, cluster, bottleneck, ae_dir, out_dir)
    objects = kmeans(cluster["object_k"], cluster["n_init"], cluster["max_iter"], cluster["seed"]).fit(space[train])
    save_model(objects, out_dir / layout.OBJECT_MODEL)
    categories = pd.DataFrame({
        "interaction_id": df["interaction_id"].to_numpy(),
        "object_category": labels(objects, space),
        "effect_category": effects.set_index("interaction_id")["effect_category"]
        .reindex(df["interaction_id"]).to_numpy(dtype=np.int64),
    })
    _write_ids(df, {c: categories[c].to_numpy() for c in ("object_category", "effect_category")},
               out_dir / layout.CATEGORIES)

    # the effect K actually fitted, so every effect state gets a CPT column even if unseen in train
    network = AffordanceNetwork(object_k=cluster["object_k"], effect_k=_effect_k(effects_dir),
                                estimator=bn["estimator"], prior_type=bn["prior_type"],
                                equivalent_sample_size=bn["equivalent_sample_size"], pseudo_count=bn["pseudo_count"])
    network.fit(pd.DataFrame({"object": categories["object_category"][train],
                              "action": action_index(df)[train],
                              "effect": categories["effect_category"][train]}))
    network.save(out_dir / layout.NETWORK)

    X, y = baseline_xy("object_from_effect_action", df[train], categories)
    save_baseline(svm_from_config(svm).fit(X, y), out_dir / layout.svm_file("object_from_effect_action"))
    write_text(resolved_config, out_dir / layout.CONFIG)


def _object_space(df: pd.DataFrame, train: np.ndarray, cluster: Mapping, bottleneck: int, ae_dir: PathLike | None,
                  out_dir: Path) -> np.ndarray:
    if cluster["space"] == "ae":
        path = Path(ae_dir) / layout.LATENT
        if not path.is_file():
            raise FileNotFoundError(f"{path}: latent codes missing; run the autoencoder stage for bottleneck {bottleneck}")
        latent = pd.read_parquet(path).set_index("interaction_id").reindex(df["interaction_id"])
        z_cols = [f"z_{i}" for i in range(bottleneck)]
        if list(latent.columns.drop("split")) != z_cols or latent[z_cols].isna().any().any():
            raise ValueError(f"{path}: expected columns {z_cols} for every interaction of the features file")
        return latent[z_cols].to_numpy(dtype=np.float64)
    cols = object_columns(df)
    require(cluster["space"] == "raw" or bottleneck < len(cols), "ae.bottleneck", bottleneck,
            f"an integer below the {len(cols)} object features (PCA dimensions)")
    X = df[cols].to_numpy(dtype=np.float64)
    model = space_model(cluster["space"], bottleneck, cluster["seed"]).fit(X[train])
    save_model(model, out_dir / layout.OBJECT_SPACE)
    return model.transform(X)


def _read_effect_categories(effects_dir: PathLike, df: pd.DataFrame) -> pd.DataFrame:
    path = Path(effects_dir) / layout.EFFECT_CATEGORIES
    if not path.is_file():
        raise FileNotFoundError(f"{path}: effect categories missing; run the effects stage first")
    effects = pd.read_parquet(path)
    missing = np.setdiff1d(df["interaction_id"].to_numpy(), effects["interaction_id"].to_numpy())
    if missing.size:
        raise ValueError(f"{path}: no effect category for interaction_id {missing[0]} of the features file "
                         f"({missing.size} missing); rerun the effects stage")
    return effects


def _effect_k(effects_dir: PathLike) -> int:
    return int(load_model(Path(effects_dir) / layout.EFFECT_MODEL)[-1].n_clusters)


def svm_from_config(svm: Mapping) -> BaselineSVM:
    return BaselineSVM(kernel=svm["kernel"], C=svm["C"], gamma=svm["gamma"], max_train_rows=svm["max_train_rows"],
                       random_state=svm["seed"])


def _write_ids(df: pd.DataFrame, values: Mapping[str, np.ndarray], path: Path) -> None:
    """A table keyed like the features file: interaction_id, split, then ``values``."""
    fields = [pa.field("interaction_id", pa.int64(), nullable=False), pa.field("split", pa.string(), nullable=False)]
    arrays = [pa.array(df["interaction_id"].to_numpy(dtype=np.int64)), pa.array(df["split"].to_numpy(dtype=str))]
    for name, v in values.items():
        v = np.asarray(v)
        kind = pa.int64() if v.dtype.kind in "iu" else pa.float64()
        fields.append(pa.field(name, kind, nullable=False))
        arrays.append(pa.array(v.astype(np.int64 if kind == pa.int64() else np.float64)))
    write_parquet(pa.Table.from_arrays(arrays, schema=pa.schema(fields)), path)
