"""The flat forest answers exactly what scikit-learn's gradient-boosted trees answer."""

import numpy as np
import pytest
from sklearn.ensemble import HistGradientBoostingClassifier

from aff.plan.forest import FlatForest
from aff.plan.model import boosted_trees


def _fitted(n_classes: int, missing: bool):
    rng = np.random.default_rng(n_classes)
    x = rng.normal(size=(600, 6))
    if missing:  # the trees learn where missing values go
        x[rng.random(x.shape) < 0.1] = np.nan
    # classes set by two features, with noise: trees of several levels
    y = (np.digitize(np.nan_to_num(x[:, 0]) + 0.5 * np.nan_to_num(x[:, 3]), [-0.5, 0.5, 1.2])
         + (rng.random(600) < 0.1)) % n_classes
    model = boosted_trees(rounds=30).fit(x, y)  # the planner's trees, fewer rounds
    return model, rng


@pytest.mark.parametrize("n_classes, missing", [(2, False), (4, False), (4, True)])
def test_the_flat_forest_gives_scikit_learns_probabilities_to_the_bit(n_classes, missing):
    model, rng = _fitted(n_classes, missing)
    forest = FlatForest.of(model)
    states = rng.normal(scale=1.5, size=(40, 6))
    states[::5, 2] = np.nan  # a missing value where the trees never saw one, too
    # values exactly at split thresholds, which go left
    inner = np.flatnonzero(forest.children[:, 0] != np.arange(len(forest.children)))[:40]
    at_threshold = np.zeros((len(inner), 6))
    at_threshold[np.arange(len(inner)), forest.feature[inner]] = forest.threshold[inner]
    for batch in (states[:1], states[:7], states, at_threshold):
        assert np.array_equal(forest.predict_proba(batch), model.predict_proba(batch))
    assert forest.predict_proba(states[:0]).shape == (0, n_classes)
    assert forest.classes_.tolist() == list(range(n_classes))
    # float32 states are compared in float64, as scikit-learn does
    assert np.array_equal(forest.predict_proba(states.astype(np.float32)),
                          model.predict_proba(states.astype(np.float32)))


def test_categorical_splits_are_refused():
    x = np.array([[0.0], [1.0], [2.0], [0.0], [1.0], [2.0]] * 20)
    y = (x[:, 0] == 1.0).astype(int)
    model = HistGradientBoostingClassifier(max_iter=3, categorical_features=[0], min_samples_leaf=2).fit(x, y)
    with pytest.raises(ValueError, match="categorical splits are not supported"):
        FlatForest.of(model)
