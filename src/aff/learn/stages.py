"""The four learning stages, as plain functions of explicit paths and config sections.

Fit once what the sweep (object K x bottleneck) does not change, then per point:

1. ``learn_effects``      features -> ``effects_dir``: effect K-means, effect categories
2. ``learn_autoencoder``  features -> ``autoencoder_dir``: autoencoder, loss per epoch, latent codes
3. ``learn_svms``         features + effects -> ``svm_dir``: the four shared SVM baselines
4. ``learn_point``        features + effects (+ autoencoder) -> ``point_dir``: object
   K-means, ``categories.parquet``, the Bayesian network, SVM (b), the resolved config

Every model is fitted on the train split only; categories are predicted for every row.
The section arguments are the config groups as mappings (``cfg.cluster`` etc.); every
stage gets ``inputs`` (``cfg.inputs``): effects are read through ``inputs.vanished_effect``
and object features through ``inputs.object_set`` (``aff.learn.inputs``). Every file is
written atomically; data-dependent limits are checked before any fitting.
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
from aff.learn.bayesnet import AffordanceNetwork
from aff.learn.categories import effect_model, labels, load_model, object_model, save_model, space_model
from aff.learn.inputs import (
    action_index,
    check_k,
    effect_category_columns,
    n_object_inputs,
    object_columns,
    read_features,
    read_inputs,
    train_mask,
)
from aff.learn.svm import BaselineSVM, baseline_xy, save_baseline
from aff.paths import (
    AE_LOSS,
    AE_MODEL,
    CATEGORIES,
    CONFIG,
    EFFECT_CATEGORIES,
    EFFECT_MODEL,
    LATENT,
    NETWORK,
    OBJECT_MODEL,
    OBJECT_SPACE,
    POINT_BASELINE,
    SHARED_BASELINES,
    SVM_PREDICTIONS,
    svm_file,
)

PathLike = str | os.PathLike


def learn_effects(features: PathLike, out_dir: PathLike, cluster: Mapping, *, inputs: Mapping) -> None:
    df = read_inputs(features, inputs)
    train = train_mask(df)
    check_k("cluster.effect_k", cluster["effect_k"], int(train.sum()))
    X = df[effect_category_columns()].to_numpy(dtype=np.float64)
    model = effect_model(cluster["effect_k"], cluster["n_init"], cluster["max_iter"], cluster["seed"]).fit(X[train])
    out_dir = Path(out_dir)
    save_model(model, out_dir / EFFECT_MODEL)
    _write_ids(df, {"effect_category": labels(model, X)}, out_dir / EFFECT_CATEGORIES)


def learn_autoencoder(features: PathLike, out_dir: PathLike, ae: Mapping, *, inputs: Mapping) -> None:
    """Reads ``inputs.object_set`` alone (no effects: ``aff.config.STAGES``)."""
    # torch only here: importing it would cost the other learning jobs about 1.5 s each
    from aff.learn.autoencoder import AutoencoderEmbedding

    df = read_features(features)
    n_inputs = n_object_inputs(df, inputs["object_set"])
    require(ae["bottleneck"] < n_inputs, "ae.bottleneck", ae["bottleneck"],
            f"an integer below the {n_inputs} object features of {features} (inputs.object_set = "
            f"{inputs['object_set']!r})")
    X = df[object_columns(df)].to_numpy(dtype=np.float64)
    params = {k: ae[k] for k in AutoencoderEmbedding().get_params() if k != "object_set"}
    model = AutoencoderEmbedding(**params, object_set=inputs["object_set"]).fit(X[train_mask(df)])
    out_dir = Path(out_dir)
    model.save(out_dir / AE_MODEL)
    loss = pd.DataFrame(model.history_, columns=["epoch", "train_loss", "val_loss"])
    write_text(loss.to_csv(index=False), out_dir / AE_LOSS)
    z = model.transform(X)
    _write_ids(df, {f"z_{i}": z[:, i] for i in range(z.shape[1])}, out_dir / LATENT)


def learn_svms(features: PathLike, effects_dir: PathLike, out_dir: PathLike, svm: Mapping, *, inputs: Mapping) -> None:
    """Fit the shared baselines and write them with their predictions for the test rows
    (``SVM_PREDICTIONS``): every sweep point asks the same models about the same rows."""
    df = read_inputs(features, inputs)
    categories = _read_effect_categories(effects_dir, df)
    train, test = df[train_mask(df)], df[df["split"] == "test"]
    predictions = {}
    for name in tqdm(SHARED_BASELINES, desc="svm baselines", file=sys.stderr):
        X, y = baseline_xy(name, train, categories, object_set=inputs["object_set"])
        model = svm_from_config(svm).fit(X, y)
        save_baseline(model, Path(out_dir) / svm_file(name), inputs)
        X_test, _ = baseline_xy(name, test, categories, object_set=inputs["object_set"])
        predictions[name] = model.predict(X_test)
    _write_ids(test, predictions, Path(out_dir) / SVM_PREDICTIONS)


def learn_point(features: PathLike, effects_dir: PathLike, ae_dir: PathLike | None, out_dir: PathLike, *,
                inputs: Mapping, cluster: Mapping, bottleneck: int, bn: Mapping, svm: Mapping, record: str) -> None:
    """One sweep point; ``ae_dir`` is read only when ``cluster.space`` is ``ae``. ``record`` (the
    configuration the point depends on and its hash, as YAML) is written last, as ``config.yaml``.
    The object K-means is fitted on the object space standardised when ``cluster.standardize``."""
    df = read_inputs(features, inputs)
    train = train_mask(df)
    check_k("cluster.object_k", cluster["object_k"], int(train.sum()))
    effects = _read_effect_categories(effects_dir, df)
    out_dir = Path(out_dir)

    space = _object_space(df, train, inputs, cluster, bottleneck, ae_dir, out_dir)
    objects = object_model(cluster["object_k"], cluster["n_init"], cluster["max_iter"], cluster["seed"],
                           cluster["standardize"]).fit(space[train])
    save_model(objects, out_dir / OBJECT_MODEL)
    categories = pd.DataFrame({
        "interaction_id": df["interaction_id"].to_numpy(),
        "object_category": labels(objects, space),
        "effect_category": effects.set_index("interaction_id")["effect_category"]
        .reindex(df["interaction_id"]).to_numpy(dtype=np.int64),
    })
    _write_ids(df, {c: categories[c].to_numpy() for c in ("object_category", "effect_category")},
               out_dir / CATEGORIES)

    # the effect K actually fitted, so every effect state gets a CPT column even if unseen in train
    network = AffordanceNetwork(object_k=cluster["object_k"], effect_k=_effect_k(effects_dir),
                                estimator=bn["estimator"], prior_type=bn["prior_type"],
                                equivalent_sample_size=bn["equivalent_sample_size"], pseudo_count=bn["pseudo_count"])
    network.fit(pd.DataFrame({"object": categories["object_category"][train],
                              "action": action_index(df)[train],
                              "effect": categories["effect_category"][train]}))
    network.save(out_dir / NETWORK)

    X, y = baseline_xy("object_from_effect_action", df[train], categories, object_set=inputs["object_set"])
    save_baseline(svm_from_config(svm).fit(X, y), out_dir / svm_file(POINT_BASELINE), inputs)
    write_text(record, out_dir / CONFIG)


def _object_space(df: pd.DataFrame, train: np.ndarray, inputs: Mapping, cluster: Mapping, bottleneck: int,
                  ae_dir: PathLike | None, out_dir: Path) -> np.ndarray:
    if cluster["space"] == "ae":
        path = Path(ae_dir) / LATENT
        if not path.is_file():
            raise FileNotFoundError(f"{path}: latent codes missing; run the autoencoder stage for bottleneck {bottleneck}")
        latent = pd.read_parquet(path).set_index("interaction_id").reindex(df["interaction_id"])
        z_cols = [f"z_{i}" for i in range(bottleneck)]
        if list(latent.columns.drop("split")) != z_cols or latent[z_cols].isna().any().any():
            raise ValueError(f"{path}: expected columns {z_cols} for every interaction of the features file")
        return latent[z_cols].to_numpy(dtype=np.float64)
    n_inputs = n_object_inputs(df, inputs["object_set"])
    require(cluster["space"] == "raw" or bottleneck < n_inputs, "ae.bottleneck", bottleneck,
            f"an integer below the {n_inputs} object features of inputs.object_set = {inputs['object_set']!r} "
            "(PCA dimensions)")
    X = df[object_columns(df)].to_numpy(dtype=np.float64)
    model = space_model(cluster["space"], bottleneck, cluster["seed"], inputs["object_set"]).fit(X[train])
    save_model(model, out_dir / OBJECT_SPACE)
    return model.transform(X)


def _read_effect_categories(effects_dir: PathLike, df: pd.DataFrame) -> pd.DataFrame:
    path = Path(effects_dir) / EFFECT_CATEGORIES
    if not path.is_file():
        raise FileNotFoundError(f"{path}: effect categories missing; run the effects stage first")
    effects = pd.read_parquet(path)
    missing = np.setdiff1d(df["interaction_id"].to_numpy(), effects["interaction_id"].to_numpy())
    if missing.size:
        raise ValueError(f"{path}: no effect category for interaction_id {missing[0]} of the features file "
                         f"({missing.size} missing); rerun the effects stage")
    return effects


def _effect_k(effects_dir: PathLike) -> int:
    return int(load_model(Path(effects_dir) / EFFECT_MODEL)[-1].n_clusters)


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
