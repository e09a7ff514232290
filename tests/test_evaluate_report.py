"""The report's words follow the numbers; the paper's numbers are transcribed consistently."""

import pandas as pd
import pytest

from aff.evaluate import paper_numbers as paper
from aff.evaluate import report


def test_paper_numbers_agree_with_the_papers_own_arithmetic():
    # section 4.3: "4288 x 4 actions x 7 objects, in total 120064 leaves"
    assert paper.TABLE3_EXHAUSTIVE == 120064
    assert paper.TABLE2_SVM["effect"] == paper.TABLE1["svm"]["effect"]
    assert paper.TABLE2_SVM["action"] == paper.TABLE1["svm"]["action"]
    # hit rates can only grow as the threshold falls
    for q in ("effect", "object", "action"):
        rates = [paper.TABLE2_BN[t][q] for t in sorted(paper.TABLE2_BN, reverse=True)]
        assert rates == sorted(rates)
    tuples = [paper.TABLE3[t]["tuples"] for t in sorted(paper.TABLE3, reverse=True)]
    assert tuples == sorted(tuples)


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
    text = report._markdown(pd.DataFrame({"a": [1, 2], "b": [0.123456, float("nan")]}))
    assert text.splitlines() == ["| a | b |", "|---|---|", "| 1 | 0.1235 |", "| 2 |  |"]
