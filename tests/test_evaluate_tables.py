"""The network's questions on a hand-built network, and the tables built from them."""

import numpy as np
import pytest

from aff.evaluate import queries, tables
from aff.learn.bayesnet import AffordanceNetwork, effect_table

# two object categories, four actions, two effect categories
P_EFFECT = np.array([
    [[0.9, 0.1], [0.9, 0.1], [0.5, 0.5], [0.1, 0.9]],
    [[0.2, 0.8], [0.2, 0.8], [0.2, 0.8], [0.2, 0.8]],
])


def hand_built_network() -> AffordanceNetwork:
    net = AffordanceNetwork(object_k=2, effect_k=2)
    net.p_object_ = np.array([0.5, 0.5])
    net.p_action_ = np.full(4, 0.25)
    net.p_effect_ = P_EFFECT.copy()
    return net


ROWS = {
    "object": np.array([0, 0, 1, 0]),
    "action": np.array([0, 3, 2, 2]),
    "effect": np.array([0, 1, 1, 0]),
}


def test_posteriors_match_bayes_rule_by_hand():
    answers = queries.ask(hand_built_network(), ROWS)
    np.testing.assert_allclose(answers["effect"].proba[0], [0.9, 0.1])
    # p(o | a=0, e=0) ~ p(o) p(e=0 | o, a=0) = [0.45, 0.10]
    np.testing.assert_allclose(answers["object"].proba[0], [0.45 / 0.55, 0.10 / 0.55])
    # p(a | o=0, e=1) ~ [0.1, 0.1, 0.5, 0.9]
    np.testing.assert_allclose(answers["action"].proba[1], np.array([0.1, 0.1, 0.5, 0.9]) / 1.6)
    # eq. 8: p(e | a=2) = sum_o p(o) p(e | o, a=2)
    np.testing.assert_allclose(answers["effect_from_action"].proba[2], [0.35, 0.65])
    # eq. 7: p(e | o=0) = sum_a p(a) p(e | o=0, a)
    np.testing.assert_allclose(answers["effect_from_object"].proba[0], [0.6, 0.4])
    assert answers["action"].y_true.tolist() == ROWS["action"].tolist()
    assert answers["object"].y_true.tolist() == ROWS["object"].tolist()


def test_tuple_posterior_is_flattened_action_major():
    tuples = queries.ask_tuples(hand_built_network(), ROWS)
    assert tuples.proba.shape == (4, 8)
    # p(a=3, o=0 | e=1) = 0.9 / (0.1 + 0.1 + 0.5 + 0.9 + 4 * 0.8)
    assert tuples.proba[1, 3 * 2 + 0] == pytest.approx(0.9 / 4.8)
    assert tuples.y_true.tolist() == [0, 6, 5, 4]
    np.testing.assert_allclose(tuples.proba.sum(axis=1), 1.0)


def test_effect_table_is_the_cpt():
    np.testing.assert_allclose(effect_table(hand_built_network(), 2, 4), P_EFFECT)


def test_rows_out_of_range_are_named():
    with pytest.raises(ValueError, match="object states must lie in"):
        queries.ask(hand_built_network(), {**ROWS, "object": np.array([0, 0, 2, 0])})
    with pytest.raises(KeyError, match="effect"):
        queries.ask(hand_built_network(), {"object": ROWS["object"], "action": ROWS["action"]})


def test_undefined_rows_are_scored_uniform_and_counted():
    net = hand_built_network()
    net.p_object_ = np.array([1.0, 0.0])  # object 1 is impossible: p(e | o=1) undefined
    answers = queries.ask(net, ROWS)
    np.testing.assert_allclose(answers["effect_from_object"].proba[2], [0.5, 0.5])
    assert answers["effect_from_object"].n_undefined == 1


def perfect_svm(answers):
    return {name: (a.y_true, a.y_true.copy()) for name, a in answers.items()}


def point_tables(svm=None):
    net = hand_built_network()
    answers = queries.ask(net, ROWS)
    tuples = queries.ask_tuples(net, ROWS)
    thresholds = tables.Thresholds(sets=[0.33, 0.25, 0.15, 0.0], tuples=[0.33, 0.25, 0.18], missing=[0.3, 0.25])
    return answers, tables.point_tables(answers, tuples, svm or perfect_svm(answers), thresholds,
                                        calibration_bins=10, log_loss_eps=1e-12)


def test_table1_by_hand():
    answers, out = point_tables()
    t1 = out["table1_argmax"].set_index("prediction")
    # effect argmax per row: p(e|o,a) = [.9,.1] [.1,.9] [.2,.8] [.5,.5] -> 0, 1, 1, 0 (tie -> 0): all right
    assert t1.loc["effect", "bn_accuracy"] == 1.0
    # action argmax: row0 p(a|o0,e0) ~ [.9,.9,.5,.1] -> 0 right; row1 -> 3 right;
    # row2 p(a|o1,e1) uniform -> 0, wrong (2); row3 p(a|o0,e0) -> 0, wrong (2)
    assert t1.loc["action", "bn_accuracy"] == 0.5
    assert (t1["svm_accuracy"] == 1.0).all()
    assert t1.loc["action", "given"] == "object + effect"


def test_table3_counts_tuples_over_the_test_set():
    _, out = point_tables()
    t3 = out["table3_action_object_tuples"].set_index("threshold")
    assert (t3["exhaustive"] == 4 * 4 * 2).all()
    # given e=1, p(a,o|e) = [.1,.8,.1,.8,.5,.8,.9,.8] / 4.8: above 0.18 only .9/4.8 = .1875 (1 tuple)
    # given e=0, p(a,o|e) = [.9,.2,.9,.2,.5,.2,.1,.2] / 3.2: above 0.18 .9/3.2 twice (2 tuples)
    assert t3.loc[0.18, "tuples_searched"] == 2 * 1 + 2 * 2
    # true tuples: (a0,o0)|e0 .28 in; (a3,o0)|e1 in; (a2,o1)|e1 .167 out; (a2,o0)|e0 .156 out
    assert t3.loc[0.18, "accuracy"] == 0.5
    # above 0.25 only the .28 pair given e=0
    assert t3.loc[0.25, "tuples_searched"] == 2 * 2 and t3.loc[0.25, "accuracy"] == 0.25


def test_threshold_table_has_svm_row_and_set_sizes():
    _, out = point_tables()
    t2 = out["table2_threshold_sets"]
    svm_rows = t2[t2["method"] == "svm"]
    assert len(svm_rows) == 3 and (svm_rows["mean_set_size"] == 1.0).all()
    at_zero = t2[(t2["method"] == "bn") & (t2["threshold"] == 0.0)].set_index("prediction")
    assert at_zero.loc["action", "mean_set_size"] == 4.0 and at_zero.loc["action", "hit_rate"] == 1.0
    assert at_zero.loc["action", "n_states"] == 4


def test_metrics_json_schema():
    answers, out = point_tables()
    flat = tables.flat_metrics(out)
    for key in ("bn_effect_acc", "bn_object_acc", "bn_action_acc", "svm_effect_acc", "svm_object_acc",
                "svm_action_acc", "bn_effect_from_action_acc", "svm_effect_from_object_acc",
                "tuple_acc_p0.25", "bn_object_hit_p0.15", "bn_effect_log_loss", "bn_action_ece"):
        assert key in flat, key
    accs = [v for k, v in flat.items() if k.endswith("_acc") or "_hit_" in k or k.startswith("tuple_acc")]
    assert all(0.0 <= v <= 1.0 for v in accs)
    assert flat["bn_action_acc"] == 0.5


def test_confusion_tables_cover_every_question_and_method():
    _, out = point_tables()
    confusion = {k: v for k, v in out.items() if k.startswith("confusion_")}
    assert len(confusion) == 2 * 5
    assert out["confusion_bn_action"].shape == (4, 4)
    assert out["confusion_svm_effect"].values.trace() == 4


def test_svm_predictions_of_wrong_length_are_named():
    answers = queries.ask(hand_built_network(), ROWS)
    svm = perfect_svm(answers)
    svm["object"] = (svm["object"][0][:3], svm["object"][1][:3])
    with pytest.raises(ValueError, match="SVM 'object' has 3 predictions for 4 test rows"):
        point_tables(svm)


def test_the_path_registry_names_every_question():
    """aff.paths (light, read by the Snakefile) spells the questions out again; keep it in step."""
    from aff import paths

    assert paths._QUESTIONS == tuple(queries.QUESTIONS)
