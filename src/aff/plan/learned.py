"""The learned models of one sweep point, as one-step models for the planner.

Reads what the learning stages wrote (``aff.learn.layout``): the effect categories, the
object categoriser (K-means on the object space: autoencoder latent, PCA or raw), the
network, and the SVM effect predictor of [29] (baseline ``effect_from_object_action``).
The prototype effect of each category is its mean 43-d effect on the train split.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from aff.data.shards import ACTIONS
from aff.learn import layout
from aff.learn.bayesnet import AffordanceNetwork
from aff.learn.categories import load_model
from aff.learn.inputs import effect_columns, object_columns, read_features, train_mask
from aff.learn.svm import load_baseline
from aff.plan.goals import FeatureLayout
from aff.plan.model import DeterministicModel, NetworkModel, effect_prototypes

SVM_BASELINE = "effect_from_object_action"


@dataclass
class LearnedModels:
    network: AffordanceNetwork
    network_model: NetworkModel
    svm_model: DeterministicModel
    layout: FeatureLayout
    features: pd.DataFrame  # the learning columns of features.parquet


def _require_file(path: Path, stage: str) -> Path:
    if not path.is_file():
        raise FileNotFoundError(f"{path}: missing; run the {stage} stage first")
    return path


def object_categorizer(exp_dir: Path, object_k: int, bottleneck: int, space: str):
    """states (n, 43) -> object categories (n,), as the sweep point assigned them."""
    point = layout.point_dir(exp_dir, object_k, bottleneck)
    kmeans = load_model(_require_file(point / layout.OBJECT_MODEL, f"learn_point (object_k={object_k}, "
                                                                  f"bottleneck={bottleneck})"))
    if space == "ae":
        from aff.learn.autoencoder import AutoencoderEmbedding

        embed = AutoencoderEmbedding.load(_require_file(layout.autoencoder_dir(exp_dir, bottleneck) / layout.AE_MODEL,
                                                        f"learn_autoencoder (bottleneck={bottleneck})")).transform
    else:
        embed = load_model(_require_file(point / layout.OBJECT_SPACE, "learn_point")).transform
    centres = np.asarray(kmeans.cluster_centers_, dtype=np.float64)

    def categorize(states: np.ndarray) -> np.ndarray:
        # KMeans.predict's nearest centre, without its per-call input validation (about
        # 1 ms, most of a search expansion when the planner categorises one state at a time)
        z = embed(np.asarray(states, dtype=np.float64))
        return np.argmin(((z[:, None, :] - centres[None, :, :]) ** 2).sum(axis=2), axis=1).astype(np.int64)

    return categorize


def load_learned(features: str | os.PathLike, exp_dir: str | os.PathLike, object_k: int, bottleneck: int,
                 space: str) -> LearnedModels:
    exp_dir = Path(exp_dir)
    df = read_features(features)
    names = tuple(c.removeprefix("init_") for c in object_columns(df))
    effects_path = _require_file(layout.effects_dir(exp_dir) / layout.EFFECT_CATEGORIES, "learn_effects")
    categories = pd.read_parquet(effects_path).set_index("interaction_id")["effect_category"]
    labels = categories.reindex(df["interaction_id"])
    if labels.isna().any():
        raise ValueError(f"{effects_path}: no effect category for some interactions of {features}; "
                         "rerun the effects stage")
    network = AffordanceNetwork.load(_require_file(layout.point_dir(exp_dir, object_k, bottleneck) / layout.NETWORK,
                                                   "learn_point"))
    n_effects = network.cardinality["effect"]
    train = train_mask(df)
    prototypes = effect_prototypes(df.loc[train, effect_columns(df)].to_numpy(dtype=np.float64),
                                   labels.to_numpy(dtype=np.int64)[train], n_effects)
    categorize = object_categorizer(exp_dir, object_k, bottleneck, space)
    svm = load_baseline(_require_file(layout.svm_dir(exp_dir) / layout.svm_file(SVM_BASELINE), "learn_svm"))
    one_hot = np.eye(len(ACTIONS))

    def svm_predict(states: np.ndarray, actions: np.ndarray) -> np.ndarray:
        # the baseline's inputs: object features, then the one-hot action (aff.learn.svm)
        return svm.predict(np.hstack([states, one_hot[actions]]))

    return LearnedModels(
        network=network,
        network_model=NetworkModel.from_network(network, object_k, categorize, prototypes, ACTIONS),
        svm_model=DeterministicModel(svm_predict, prototypes, ACTIONS),
        layout=FeatureLayout(names),
        features=df,
    )
