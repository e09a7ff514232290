"""K-means categories (paper section 4.2) and the object spaces they are found in.

- Effect categories: ``effect_model`` = StandardScaler + KMeans on the 7 non-shape effect
  features (``inputs.effect_category_columns``), fitted on the train split.
- Object categories: ``object_model`` = KMeans on the object space of the train split.
  The space (``cluster.space``) is the autoencoder latent (``ae``), PCA of the
  standardised initial features with as many dimensions as the bottleneck (``pca``), or
  the standardised initial features themselves (``raw``); ``space_model`` gives the
  transform for ``pca``/``raw`` (the autoencoder has its own file).

Models are scikit-learn objects persisted with joblib (``save_model`` / ``load_model``).
"""

from __future__ import annotations

import os

import joblib
import numpy as np
from sklearn.cluster import KMeans
from sklearn.decomposition import PCA
from sklearn.pipeline import Pipeline, make_pipeline
from sklearn.preprocessing import StandardScaler

from aff.data.atomic import atomic_path


def kmeans(k: int, n_init: int, max_iter: int, seed: int) -> KMeans:
    return KMeans(n_clusters=k, n_init=n_init, max_iter=max_iter, random_state=seed)


def effect_model(k: int, n_init: int, max_iter: int, seed: int) -> Pipeline:
    """Unfitted: standardise (train statistics) then K-means."""
    return make_pipeline(StandardScaler(), kmeans(k, n_init, max_iter, seed))


def space_model(space: str, n_components: int, seed: int) -> Pipeline:
    """Unfitted transform of the initial features into the ``pca`` or ``raw`` object space."""
    if space == "pca":
        return make_pipeline(StandardScaler(), PCA(n_components=n_components, random_state=seed))
    if space == "raw":
        return make_pipeline(StandardScaler())
    raise ValueError(f"object space {space!r} has no scikit-learn transform; expected 'pca' or 'raw'")


def labels(model, X: np.ndarray) -> np.ndarray:
    return np.asarray(model.predict(X), dtype=np.int64)


def save_model(model, path: str | os.PathLike) -> None:
    with atomic_path(path) as tmp:
        joblib.dump(model, tmp)


def load_model(path: str | os.PathLike):
    """A scikit-learn model written by :func:`save_model` (joblib: only load trusted files)."""
    return joblib.load(path)
