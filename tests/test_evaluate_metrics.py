"""Metrics on hand-made arrays whose answers are worked out by hand."""

import numpy as np
import pytest

from aff.evaluate import metrics

# three rows, three classes; true classes 0, 2, 1
PROBA = np.array([
    [0.5, 0.3, 0.2],
    [0.1, 0.6, 0.3],
    [0.4, 0.4, 0.2],
])
Y = np.array([0, 2, 1])


def test_argmax_accuracy_counts_ties_as_lowest_class():
    # row 0 right, row 1 wrong (predicts 1), row 2 tie 0/1 -> 0, wrong
    assert metrics.argmax_accuracy(PROBA, Y) == pytest.approx(1 / 3)


def test_threshold_sets_hit_rate_and_set_size():
    table = metrics.threshold_sets(PROBA, Y, [0.35, 0.25, 0.0]).set_index("threshold")
    # p > 0.35: sets {0}, {1}, {0, 1}; true in set for rows 0 and 2
    assert table.loc[0.35, "hit_rate"] == pytest.approx(2 / 3)
    assert table.loc[0.35, "mean_set_size"] == pytest.approx(4 / 3)
    assert table.loc[0.35, "total_set_size"] == 4
    # p > 0.25: sets {0, 1}, {1, 2}, {0, 1}: every true class in its set
    assert table.loc[0.25, "hit_rate"] == 1.0
    assert table.loc[0.25, "total_set_size"] == 6
    # p > 0: everything with non-zero probability
    assert table.loc[0.0, "mean_set_size"] == 3.0
    assert (table["exhaustive"] == 9).all()


def test_threshold_is_strict():
    proba = np.array([[0.25, 0.25, 0.25, 0.25]])
    table = metrics.threshold_sets(proba, np.array([3]), [0.25])
    assert table["hit_rate"].iloc[0] == 0.0 and table["mean_set_size"].iloc[0] == 0.0


def test_branching_factor_of_flattened_tuples():
    # 2 rows, 2 actions x 3 objects; sets of p > 0.1
    joint = np.array([
        [[0.5, 0.2, 0.0], [0.05, 0.25, 0.0]],
        [[0.0, 0.0, 0.9], [0.05, 0.05, 0.0]],
    ])
    y = np.array([1 * 3 + 1, 0 * 3 + 1])  # (a=1, o=1) and (a=0, o=1)
    table = metrics.threshold_sets(joint.reshape(2, 6), y, [0.1])
    assert table["total_set_size"].iloc[0] == 3 + 1
    assert table["exhaustive"].iloc[0] == 2 * 2 * 3
    assert table["hit_rate"].iloc[0] == 0.5


def test_log_loss_by_hand():
    expected = -(np.log(0.5) + np.log(0.3) + np.log(0.4)) / 3
    assert metrics.log_loss(PROBA, Y) == pytest.approx(expected)


def test_log_loss_clips_zero_probability():
    proba = np.array([[1.0, 0.0]])
    assert metrics.log_loss(proba, np.array([1]), eps=1e-6) == pytest.approx(-np.log(1e-6))


def test_expected_calibration_error_by_hand():
    # confidences 0.9, 0.9, 0.6, 0.6; right, wrong, right, right
    proba = np.array([[0.9, 0.1], [0.9, 0.1], [0.6, 0.4], [0.4, 0.6]])
    y = np.array([0, 1, 0, 1])
    # bins of width 0.5: [0.5, 1.0] holds all: acc 0.75, conf 0.75 -> 0
    assert metrics.expected_calibration_error(proba, y, n_bins=2) == pytest.approx(0.0)
    # bins of width 0.1: (0.5, 0.6] acc 1 conf 0.6; (0.8, 0.9] acc 0.5 conf 0.9
    assert metrics.expected_calibration_error(proba, y, n_bins=10) == pytest.approx(0.5 * 0.4 + 0.5 * 0.4)


def test_perfect_confident_predictions_are_calibrated():
    proba = np.eye(3)
    assert metrics.expected_calibration_error(proba, np.arange(3)) == 0.0
    bins = metrics.calibration_bins(proba, np.arange(3), n_bins=4)
    assert bins["count"].sum() == 3 and bins["count"].iloc[-1] == 3


def test_confusion_matrix_shows_every_class():
    table = metrics.confusion_matrix(np.array([0, 0, 2]), np.array([0, 1, 1]), n_classes=4)
    assert table.shape == (4, 4)
    assert table.loc[0, 0] == 1 and table.loc[0, 1] == 1 and table.loc[2, 1] == 1
    assert table.values.sum() == 3


def test_cluster_quality_of_known_labellings():
    truth = np.array(["ball", "ball", "box", "box", "cyl", "cyl"])
    same = np.array([5, 5, 1, 1, 3, 3])  # a relabelling: perfect
    assert metrics.cluster_quality(same, truth) == {"nmi": pytest.approx(1.0), "ari": pytest.approx(1.0),
                                                    "purity": pytest.approx(1.0)}
    merged = np.array([0, 0, 0, 0, 1, 1])  # balls and boxes merged
    quality = metrics.cluster_quality(merged, truth)
    assert quality["purity"] == pytest.approx(4 / 6)
    # ARI by hand: sum C(n_ij, 2) = 1 + 1 + 1 = 3; rows C(4,2) + C(2,2) = 7; columns 3 x 1 = 3; C(6, 2) = 15
    expected_ari = (3 - 7 * 3 / 15) / (0.5 * (7 + 3) - 7 * 3 / 15)
    assert quality["ari"] == pytest.approx(expected_ari)
    # NMI by hand: I = H(merged) since merged is a function of truth; H(truth) = log 3
    h_merged = -(4 / 6 * np.log(4 / 6) + 2 / 6 * np.log(2 / 6))
    assert quality["nmi"] == pytest.approx(2 * h_merged / (h_merged + np.log(3)))


@pytest.mark.parametrize("proba, y, message", [
    (np.ones(3), np.array([0, 1, 2]), "2-d"),
    (PROBA, np.array([0, 1]), "does not match"),
    (PROBA, np.array([0, 1, 3]), r"\[0, 3\)"),
    (PROBA, np.array([0.0, 1.0, 2.0]), "integer"),
])
def test_bad_input_is_named(proba, y, message):
    with pytest.raises(ValueError, match=message):
        metrics.argmax_accuracy(proba, y)

