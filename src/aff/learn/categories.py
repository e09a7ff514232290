"""K-means categories (paper section 4.2) and the object spaces they are found in.

- Effect categories: ``effect_model`` = StandardScaler + KMeans on the 7 non-shape effect
  features (``inputs.effect_category_columns``), fitted on the train split.
- Object categories: ``object_model`` = KMeans on the object space of the train split,
  after a StandardScaler (train statistics) when ``cluster.standardize``, as one pipeline.
  The space (``cluster.space``) is the autoencoder latent (``ae``), PCA of the
  standardised initial features with as many dimensions as the bottleneck (``pca``), or
  the standardised initial features themselves (``raw``); ``space_model`` gives the
  transform for ``pca``/``raw`` (the autoencoder has its own file). Its first step,
  ``ObjectView``, applies ``inputs.object_set`` to 43-d states, so the saved pipeline
  says which object features it was fitted on.

Models are scikit-learn objects persisted with joblib (``save_model`` / ``load_model``).
"""

from __future__ import annotations

import os

import joblib
import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.cluster import KMeans
from sklearn.decomposition import PCA
from sklearn.pipeline import Pipeline, make_pipeline
from sklearn.preprocessing import StandardScaler

from aff.data.atomic import atomic_path
from aff.learn.inputs import check_object_set, object_state_view


def kmeans(k: int, n_init: int, max_iter: int, seed: int) -> KMeans:
    return KMeans(n_clusters=k, n_init=n_init, max_iter=max_iter, random_state=seed)


def effect_model(k: int, n_init: int, max_iter: int, seed: int) -> Pipeline:
    """Unfitted: standardise (train statistics) then K-means."""
    return make_pipeline(StandardScaler(), kmeans(k, n_init, max_iter, seed))


def object_model(k: int, n_init: int, max_iter: int, seed: int, standardize: bool):
    """Unfitted object K-means; with ``standardize``, a pipeline StandardScaler + KMeans."""
    model = kmeans(k, n_init, max_iter, seed)
    return make_pipeline(StandardScaler(), model) if standardize else model


def kmeans_space(model, z: np.ndarray) -> np.ndarray:
    """Object-space points ``z`` as the object K-means ``model`` measures distances (scaled if it scales)."""
    z = np.asarray(z, dtype=np.float64)
    return model[:-1].transform(z) if isinstance(model, Pipeline) else z


def nearest_centre(model):
    """``z -> labels`` of the object K-means ``model`` (its scaler first, if any): KMeans.predict's
    nearest centre without its per-call input validation (about 1 ms, most of a planner's search
    expansion when it categorises one state at a time)."""
    if isinstance(model, Pipeline):
        scaler, final = model[0], model[-1]
        mean, scale = np.asarray(scaler.mean_, dtype=np.float64), np.asarray(scaler.scale_, dtype=np.float64)
    else:
        final, mean, scale = model, 0.0, 1.0
    centres = np.asarray(final.cluster_centers_, dtype=np.float64)

    def predict(z: np.ndarray) -> np.ndarray:
        z = (np.asarray(z, dtype=np.float64) - mean) / scale
        return np.argmin(((z[:, None, :] - centres[None, :, :]) ** 2).sum(axis=2), axis=1).astype(np.int64)

    return predict


class ObjectView(TransformerMixin, BaseEstimator):
    """States in contract order -> the object features of ``object_set`` (``aff.learn.inputs.object_view``)."""

    def __init__(self, object_set: str = "all"):
        self.object_set = object_set

    def fit(self, X, y=None) -> "ObjectView":
        self.n_features_in_ = np.asarray(X).shape[1]
        object_state_view(np.asarray(X)[:1], self.object_set)
        return self

    def transform(self, X) -> np.ndarray:
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != self.n_features_in_:
            raise ValueError(f"expected an array of shape (n, {self.n_features_in_}), got {X.shape}")
        return object_state_view(X, self.object_set)


def space_model(space: str, n_components: int, seed: int, object_set: str = "all") -> Pipeline:
    """Unfitted transform of the initial features (43-d states) into the ``pca`` or ``raw``
    object space of the features ``object_set`` selects."""
    if space == "pca":
        return make_pipeline(ObjectView(object_set), StandardScaler(), PCA(n_components=n_components, random_state=seed))
    if space == "raw":
        return make_pipeline(ObjectView(object_set), StandardScaler())
    raise ValueError(f"object space {space!r} has no scikit-learn transform; expected 'pca' or 'raw'")


def labels(model, X: np.ndarray) -> np.ndarray:
    return np.asarray(model.predict(X), dtype=np.int64)


def save_model(model, path: str | os.PathLike) -> None:
    with atomic_path(path) as tmp:
        joblib.dump(model, tmp)


def load_model(path: str | os.PathLike):
    """A scikit-learn model written by :func:`save_model` (joblib: only load trusted files)."""
    return joblib.load(path)


def load_space_model(path: str | os.PathLike, object_set: str) -> Pipeline:
    """A pca/raw space model; a ConfigError unless it was fitted on ``object_set``."""
    model = load_model(path)
    if not isinstance(model, Pipeline):
        raise ValueError(f"{path}: not an object-space pipeline (found {type(model).__name__}); rerun learn_point")
    # a pipeline without ObjectView predates inputs.object_set: it was fitted on all features
    check_object_set(model[0].object_set if isinstance(model[0], ObjectView) else "all", object_set,
                     f"the object space {path}")
    return model
