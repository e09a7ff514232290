"""SVM baselines: input assembly (one-hot actions), targets, training, persistence."""

import numpy as np
import pandas as pd
import pytest

from aff.data.features import columns
from aff.data.shards import ACTIONS
from aff.learn.svm import BASELINES, BaselineSVM, baseline_xy, load_baseline, save_baseline
from aff.paths import SHARED_BASELINES
from synthetic_features import synthetic_features


@pytest.fixture(scope="module")
def frame():
    df = synthetic_features(40, seed=2)
    cats = pd.DataFrame({"interaction_id": df["interaction_id"][::-1],  # order must not matter
                         "effect_category": np.arange(40)[::-1] % 3, "object_category": np.arange(40)[::-1] % 5})
    return df, cats


def test_one_hot_actions_in_contract_order(frame):
    df, cats = frame
    X, y = baseline_xy("effect_from_action", df, cats)
    assert X.shape == (40, 4)
    np.testing.assert_array_equal(X.argmax(axis=1), [ACTIONS.index(a) for a in df["action"]])
    np.testing.assert_array_equal(X.sum(axis=1), 1)
    np.testing.assert_array_equal(y, df["interaction_id"] % 3)


def test_blocks_and_targets(frame):
    df, cats = frame
    X, y = baseline_xy("effect_from_object_action", df, cats)
    np.testing.assert_array_equal(X[:, :43], df[columns("init")].to_numpy())
    np.testing.assert_array_equal(X[:, 43:].argmax(axis=1), [ACTIONS.index(a) for a in df["action"]])
    X, y = baseline_xy("object_from_effect_action", df, cats)
    np.testing.assert_array_equal(X[:, :43], df[columns("effect")].to_numpy())
    np.testing.assert_array_equal(y, df["interaction_id"] % 5)
    X, y = baseline_xy("action_from_object_effect", df)  # needs no categories
    assert X.shape == (40, 86)
    np.testing.assert_array_equal(y, [ACTIONS.index(a) for a in df["action"]])
    assert baseline_xy("effect_from_object", df, cats)[0].shape == (40, 43)
    assert set(SHARED_BASELINES) == {n for n, b in BASELINES.items() if b.target != "object_category"}


def test_assembly_errors(frame):
    df, cats = frame
    with pytest.raises(ValueError, match="baseline 'colour' unknown"):
        baseline_xy("colour", df, cats)
    with pytest.raises(ValueError, match="column 'object_category'"):
        baseline_xy("object_from_effect_action", df, cats.drop(columns="object_category"))
    with pytest.raises(ValueError, match="no effect_category for interaction_id"):
        baseline_xy("effect_from_object", df, cats.iloc[1:])


def test_svm_learns_a_separable_rule_on_a_subsample(tmp_path):
    rng = np.random.default_rng(0)
    X = rng.normal(size=(600, 5)) * [1, 100, 1, 1, 0.01]  # units must not matter (standardised)
    y = (X[:, 1] > 0).astype(int) + 2 * (X[:, 4] > 0)
    model = BaselineSVM(C=10.0, max_train_rows=300, random_state=0).fit(X, y)
    assert model.svc_.shape_fit_[0] == 300
    assert (model.predict(X) == y).mean() > 0.9  # chance 0.25; unstandardised, column 4 would be lost (~0.5)
    save_baseline(model, tmp_path / "svm.joblib")
    back = load_baseline(tmp_path / "svm.joblib")
    np.testing.assert_array_equal(back.predict(X), model.predict(X))
    again = BaselineSVM(C=10.0, max_train_rows=300, random_state=0).fit(X, y)
    np.testing.assert_array_equal(again.svc_.support_, model.svc_.support_)


@pytest.mark.parametrize("kernel", ["rbf", "poly", "sigmoid", "linear"])
@pytest.mark.parametrize("labels", [(3, 7), (0, 1, 2, 3, 4)])
def test_predict_is_libsvms_vote(kernel, labels):
    """BaselineSVM.predict computes the one-against-one vote itself; it must agree with libsvm's
    SVC.predict, for two classes (where sklearn shows the coefficients negated) and several,
    on overlapping classes and across a chunk of rows."""
    rng = np.random.default_rng(1)
    X = rng.normal(size=(400, 6))
    score = X[:, 0] + 0.5 * X[:, 1] + rng.normal(0, 0.5, len(X))  # classes overlap at their borders
    y = np.asarray(labels)[np.digitize(score, np.quantile(score, np.linspace(0, 1, len(labels) + 1)[1:-1]))]
    model = BaselineSVM(kernel=kernel, C=1.0).fit(X, y)
    rows = rng.normal(size=(2500, 6)) * 1.5  # more than one kernel-matrix chunk
    expected = model.svc_.predict(model.scaler_.transform(rows))
    assert len(set(expected)) == len(labels)
    np.testing.assert_array_equal(model.predict(rows), expected)


@pytest.mark.parametrize("rows, cap, k", [
    (103, 100, 5),  # fewer rows left out than categories: no stratified split has room
    (200, 10, 12),  # more categories than the subsample holds
])
def test_a_subsample_without_room_for_every_category_is_drawn_plainly(rows, cap, k):
    rng = np.random.default_rng(0)
    X = rng.normal(size=(rows, 3))
    y = np.arange(rows) % k
    X[:, 0] += 4 * (y % 2)  # the parity of the category is separable
    model = BaselineSVM(max_train_rows=cap).fit(X, y)
    assert model.svc_.support_vectors_.shape[0] <= cap
    assert np.mean(model.predict(X) % 2 == y % 2) > 0.8  # chance 0.5


def test_no_rows_to_predict_give_no_answers():
    rng = np.random.default_rng(1)
    X, y = rng.normal(size=(40, 3)), np.arange(40) % 2
    model = BaselineSVM().fit(X, y)
    empty = model.predict(np.empty((0, 3)))
    assert empty.shape == (0,) and empty.dtype == model.classes_.dtype
