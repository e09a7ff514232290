"""Where the learning stages write, derived from ``cfg.paths.exp_dir`` only.

Shared stages (independent of the sweep over object K x bottleneck):

- ``effects_dir(exp)``            ``<exp>/effects/``: ``EFFECT_MODEL``, ``EFFECT_CATEGORIES``
- ``autoencoder_dir(exp, B)``     ``<exp>/ae/bottleneck~B/``: ``AE_MODEL``, ``AE_LOSS``, ``LATENT``
- ``svm_dir(exp)``                ``<exp>/svm/``: ``svm_file(name)`` for the four shared baselines

Per sweep point:

- ``point_dir(exp, K, B)``        ``<exp>/sweep/object_k~K/bottleneck~B/``: ``CATEGORIES``,
  ``OBJECT_MODEL`` (+ ``OBJECT_SPACE`` for pca/raw), ``NETWORK``, ``svm_file("object_from_effect_action")``, ``CONFIG``
"""

from __future__ import annotations

import os
from pathlib import Path

EFFECT_MODEL = "effect_kmeans.joblib"
EFFECT_CATEGORIES = "effect_categories.parquet"
AE_MODEL = "autoencoder.pt"
AE_LOSS = "loss.csv"
LATENT = "latent.parquet"
CATEGORIES = "categories.parquet"
OBJECT_MODEL = "object_kmeans.joblib"
OBJECT_SPACE = "object_space.joblib"  # pca/raw spaces only
NETWORK = "network.json"
CONFIG = "config.yaml"
# The SVM baselines that never see object categories, so are fitted once per experiment
# (aff.learn.svm.BASELINES defines all five); here so the Snakefile names their files
# without importing scikit-learn.
SHARED_BASELINES = ("effect_from_object_action", "action_from_object_effect", "effect_from_action",
                    "effect_from_object")


def effects_dir(exp_dir: str | os.PathLike) -> Path:
    return Path(exp_dir) / "effects"


def autoencoder_dir(exp_dir: str | os.PathLike, bottleneck: int) -> Path:
    return Path(exp_dir) / "ae" / f"bottleneck~{bottleneck}"


def svm_dir(exp_dir: str | os.PathLike) -> Path:
    return Path(exp_dir) / "svm"


def point_dir(exp_dir: str | os.PathLike, object_k: int, bottleneck: int) -> Path:
    return Path(exp_dir) / "sweep" / f"object_k~{object_k}" / f"bottleneck~{bottleneck}"


def svm_file(name: str) -> str:
    return f"svm_{name}.joblib"
