"""The report's words follow the numbers; the paper's numbers stand in the right cells."""

import pandas as pd
import pytest

from aff import markdown
from aff.evaluate import report


def _rows(markdown: str) -> list[dict[str, str]]:
    """A markdown table of ``aff.markdown.table`` back to one dict per row."""
    header, _, *body = markdown.splitlines()
    names = [c.strip() for c in header.strip("|").split("|")]
    return [dict(zip(names, (c.strip() for c in line.strip("|").split("|")))) for line in body]


QUESTIONS = ("effect", "object", "action")


def test_report_sets_the_papers_numbers_beside_ours_in_the_right_cells():
    # as printed in the paper's Tables 1 and 2 (section 4), against the report's rows and columns
    printed_t1 = {"effect": ("83.1%", "70.3%"), "object": ("35.7%", "48.4%"), "action": ("58.6%", "59.0%")}
    printed_t2 = {"SVM": ("83.1%", "38.0%", "58.6%"), "p(x) > 0.25": ("81.4%", "69.2%", "84.2%"),
                  "p(x) > 0.15": ("92.3%", "81.3%", "93.0%")}
    ours = {"effect": (0.61, 0.52), "object": (0.43, 0.34), "action": (0.27, 0.18)}  # (svm, bn)
    tables = {"table1_argmax": pd.DataFrame({"prediction": QUESTIONS, "svm_accuracy": [ours[q][0] for q in QUESTIONS],
                                             "bn_accuracy": [ours[q][1] for q in QUESTIONS]})}
    for q in QUESTIONS:
        tables[f"confusion_bn_{q}"] = pd.DataFrame({"true": ["a", "b"], "a": [30, 5], "b": [10, 5]})
    tables["table2_threshold_sets"] = pd.DataFrame(
        [{"method": "svm", "threshold": float("nan"), "prediction": q, "hit_rate": 0.5, "mean_set_size": 1.0,
          "n_states": 4} for q in QUESTIONS]
        + [{"method": "bn", "threshold": t, "prediction": q, "hit_rate": h, "mean_set_size": 1.5, "n_states": 4}
           for t, h in ((0.25, 0.75), (0.15, 0.875)) for q in QUESTIONS])

    table1, notes = report._table1(tables, n=400)
    rows = {r["prediction"]: r for r in _rows(table1)}
    assert set(rows) == set(QUESTIONS)
    for q, (svm, bn) in printed_t1.items():
        assert (rows[q]["paper SVM"], rows[q]["paper network"]) == (svm, bn), q
        assert (rows[q]["our SVM"], rows[q]["our network"]) == tuple(f"{100 * x:.1f}%" for x in ours[q]), q
        assert rows[q]["majority class"] == "80.0%"  # 40 of the 50 rows are of true class a
    # the paper's network beat its SVM on object and action only; the notes must say so per question
    assert [("did better than" in n) for n in notes] == [False, True, True]

    rows = {r["row"]: r for r in _rows(report._table2(tables))}
    assert set(rows) == set(printed_t2)
    for row, printed in printed_t2.items():
        assert tuple(rows[row][f"{q} (paper)"] for q in QUESTIONS) == printed, row
    assert rows["p(x) > 0.15"]["object (ours)"] == "87.5%, set 1.50/4"


@pytest.mark.parametrize("ours, theirs, n, words", [
    (0.90, 0.50, 1000, "higher than"),
    (0.30, 0.50, 1000, "lower than"),
    (0.52, 0.50, 100, "within twice our standard error of"),  # 2 s.e. = 10 points at n = 100
    (0.60, 0.50, 10, "within twice our standard error of"),
])
def test_comparisons_respect_the_standard_error(ours, theirs, n, words):
    assert report._compare(ours, theirs, n) == words


@pytest.mark.parametrize("nmi, words", [(0.9, "largely recover"), (0.5, "partly recover"), (0.1, "do not recover")])
def test_cluster_words_follow_nmi(nmi, words):
    assert words in report._cluster_words({"nmi": nmi, "ari": 0.0, "purity": 0.5})


def test_sweep_words_name_the_best_point():
    summary = pd.DataFrame({"object_k": [5, 7], "bottleneck": [3, 3], "bn_effect_acc": [0.6, 0.7],
                            "bn_object_acc": [0.5, 0.4], "object_nmi": [0.2, 0.8]})
    words = report._sweep_words(summary)
    assert "Highest network effect accuracy: object K = 7, bottleneck = 3 (0.700" in words[0]
    assert "object K = 5" in words[1]
    assert "0.200 to 0.800" in words[2]


def test_markdown_table():
    text = markdown.table(pd.DataFrame({"a": [1, 2], "b": [0.123456, float("nan")], "n": [117600.0, 0.5]}))
    assert text.splitlines() == ["| a | b | n |", "|---|---|---|", "| 1 | 0.1235 | 117600 |", "| 2 |  | 0.5 |"]
    assert markdown.table(pd.DataFrame({"b": [0.123456]}), digits=3).splitlines()[-1] == "| 0.123 |"
