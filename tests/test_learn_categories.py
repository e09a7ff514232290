"""K-means categories: blob recovery, determinism, object spaces."""

import numpy as np
import pytest
from sklearn.metrics import adjusted_rand_score

from aff.learn.categories import effect_model, kmeans, labels, load_model, save_model, space_model


def blobs(n_per=60, k=5, dim=7, seed=0):
    rng = np.random.default_rng(seed)
    centres = rng.normal(0, 10, (k, dim))
    truth = np.repeat(np.arange(k), n_per)
    return centres[truth] + rng.normal(0, 0.3, (len(truth), dim)), truth


def test_kmeans_recovers_well_separated_blobs():
    X, truth = blobs()
    assert adjusted_rand_score(truth, labels(kmeans(5, 10, 300, 0).fit(X), X)) == 1.0


def test_effect_model_is_blind_to_the_units_of_each_column():
    # columns in wildly different units (metres vs a 0/1 flag): standardising first keeps the blobs
    X, truth = blobs(k=3, dim=7)
    scaled = X * np.array([1e-3, 1e3, 1.0, 1e-2, 1e2, 1.0, 1e-4])
    assert adjusted_rand_score(truth, labels(effect_model(3, 10, 300, 0).fit(scaled), scaled)) == 1.0


def test_same_seed_same_categories_and_persistence(tmp_path):
    X, _ = blobs(k=4, seed=3)
    a = effect_model(6, 2, 300, 7).fit(X)
    b = effect_model(6, 2, 300, 7).fit(X)
    np.testing.assert_array_equal(a[-1].cluster_centers_, b[-1].cluster_centers_)
    save_model(a, tmp_path / "m.joblib")
    np.testing.assert_array_equal(labels(load_model(tmp_path / "m.joblib"), X), labels(a, X))


def test_object_spaces():
    X, _ = blobs(k=3, dim=43)
    pca = space_model("pca", 3, 0).fit(X)
    assert pca.transform(X).shape == (len(X), 3)
    raw = space_model("raw", 3, 0).fit(X).transform(X)
    np.testing.assert_allclose(raw.mean(axis=0), 0, atol=1e-9)
    with pytest.raises(ValueError, match="expected 'pca' or 'raw'"):
        space_model("ae", 3, 0)
