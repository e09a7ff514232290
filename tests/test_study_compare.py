"""The study comparison (aff.study.compare): numbers, verdicts, wording, figure and bad input,
from metrics.json / closed_loop.csv files planted in tmp_path with known values."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest
from PIL import Image

from aff.study.compare import HEADLINE, StudyInputError, StudyRun, compare
from aff.study.design import member_points

# the headline numbers of issue 9 item 5, spelled out here (not read from the module under test)
HEADLINE_KEYS = [
    "bn_effect_acc", "svm_effect_acc", "bn_object_acc", "svm_object_acc", "bn_action_acc", "svm_action_acc",
    "bn_effect_hit_p0.25", "bn_object_hit_p0.25", "bn_action_hit_p0.25", "tuple_acc_p0.25",
    "bn_effect_from_action_acc", "svm_effect_from_action_acc", "bn_effect_from_object_acc",
    "svm_effect_from_object_acc", "object_nmi", "object_ari", "object_purity",
]


# test rows of a planted run: enough that its test-split error (0.35 points at 52 %) is below the
# planted seed spreads, which the verdicts are then judged against
N_TEST = 20_000


def _metrics(path, n_test=N_TEST, **values):
    """A metrics.json with every headline number (0.6 unless given), n_test and a few extras."""
    data = {key: 0.6 for key in HEADLINE_KEYS}
    data.update({"n_test": float(n_test), "bn_effect_setsize_p0.25": 1.7, "tuple_exhaustive": 0.0})
    data.update(values)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data))
    return path


def _closed_loop(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows, columns=["goal", "policy", "episodes", "successes", "success_rate"]).to_csv(path, index=False)
    return path


# base: object accuracy 0.50/0.52/0.54, effect accuracy 0.70/0.72/0.74, NMI 0.30/0.32/0.34
# pca:  object accuracy 0.40/0.41/0.42 (planted big drop), effect 0.71/0.73/0.69 (planted small change)
BASE = [dict(bn_object_acc=0.50, bn_effect_acc=0.70, object_nmi=0.30),
        dict(bn_object_acc=0.52, bn_effect_acc=0.72, object_nmi=0.32),
        dict(bn_object_acc=0.54, bn_effect_acc=0.74, object_nmi=0.34)]
PCA = [dict(bn_object_acc=0.40, bn_effect_acc=0.71, object_nmi=0.20),
       dict(bn_object_acc=0.41, bn_effect_acc=0.73, object_nmi=0.21),
       dict(bn_object_acc=0.42, bn_effect_acc=0.69, object_nmi=0.22)]


def _runs(tmp_path, variants):
    return [StudyRun(name, seed, _metrics(tmp_path / name / f"seed~{seed}" / "metrics.json", **values))
            for name, per_seed in variants.items() for seed, values in enumerate(per_seed)]


def _se(p, n):
    return math.sqrt(p * (1 - p) / n)


def _finding(result, start):
    hits = [f for f in result.findings if f.startswith(start)]
    assert len(hits) == 1, (start, result.findings)
    return hits[0]


@pytest.fixture
def study(tmp_path):
    out = tmp_path / "studies" / "default"
    # pca listed before base: the reference's row still comes first
    runs = _runs(tmp_path, {"pca": PCA}) + _runs(tmp_path, {"base": BASE})
    return compare(runs, out), out


def test_csv_means_sds_and_test_split_errors(study):
    result, out = study
    csv = pd.read_csv(out / "comparison.csv").set_index("variant")
    assert list(csv.index) == ["base", "pca"]
    assert csv.loc["base", "n_seeds"] == 3 and csv.loc["base", "seeds"] == "0 1 2"
    assert csv.loc["base", "bn_object_acc_mean"] == pytest.approx(0.52, abs=1e-12)
    assert csv.loc["base", "bn_object_acc_sd"] == pytest.approx(0.02, abs=1e-12)
    assert csv.loc["pca", "bn_object_acc_mean"] == pytest.approx(0.41, abs=1e-12)
    assert csv.loc["pca", "bn_object_acc_sd"] == pytest.approx(0.01, abs=1e-12)
    assert csv.loc["pca", "bn_effect_acc_sd"] == pytest.approx(0.02, abs=1e-12)
    assert csv.loc["base", "bn_object_acc_n"] == 3
    # binomial SE per seed, then averaged over seeds (not the SE of the mean accuracy)
    expected = (_se(0.50, N_TEST) + _se(0.52, N_TEST) + _se(0.54, N_TEST)) / 3
    assert csv.loc["base", "bn_object_acc_se_test"] == pytest.approx(expected, rel=1e-12)
    assert csv.loc["base", "bn_object_acc_se_test"] != pytest.approx(_se(0.52, N_TEST), rel=1e-9)
    # an untouched number is 0.6 in every seed: sd exactly 0, SE sqrt(0.24/N_TEST)
    assert csv.loc["pca", "svm_action_acc_sd"] == 0.0
    assert csv.loc["pca", "svm_action_acc_se_test"] == pytest.approx(_se(0.6, N_TEST), rel=1e-12)
    # NMI is no test-split proportion: no SE
    assert math.isnan(csv.loc["base", "object_nmi_se_test"])
    stems = {c.rsplit("_", 1)[0] for c in csv.columns if c.endswith("_mean")}
    assert stems == set(HEADLINE_KEYS)
    for key in HEADLINE_KEYS:
        assert {f"{key}_sd", f"{key}_n", f"{key}_se_test"} <= set(csv.columns)


def test_verdicts_beyond_and_within_the_seed_spread(study):
    result, out = study
    big = _finding(result, "pca: network object accuracy")
    assert big.startswith("pca: network object accuracy 0.410 ± 0.010 vs base 0.520 ± 0.020 (−11.0 points, "
                          "beyond the seed spread")
    # 2 * sqrt(0.01²/3 + 0.02²/3) = 2.58 points
    assert "2.6 points" in big
    small = _finding(result, "pca: network effect accuracy")
    assert "(−1.0 points, within the seed spread" in small
    unitless = _finding(result, "pca: object NMI")
    assert "0.210 ± 0.010 vs base 0.320 ± 0.020 (−0.110, beyond the seed spread" in unitless
    same = _finding(result, "pca: SVM action accuracy")
    assert same.endswith("(+0.0 points, no difference)")
    # the sentences and the rule are in comparison.md, with the explanation of mean ± sd
    text = (out / "comparison.md").read_text()
    assert f"### pca\n\n- {result.findings[0]}" in text
    assert big in text and small in text
    assert "mean ± sd over the variant's learning seeds" in text
    assert "| base | 0 1 2 |" in text
    assert "52.0 ± 2.0% [0.4]" in text  # base's network object accuracy cell
    assert not any(f.startswith("base:") for f in result.findings)


def test_one_seed_falls_back_to_test_split_error(tmp_path):
    runs = _runs(tmp_path, {"base": BASE})
    runs += [StudyRun("raw", 7, _metrics(tmp_path / "raw" / "metrics.json", n_test=100,
                                         bn_object_acc=0.30, bn_effect_acc=0.73, object_nmi=0.1))]
    result = compare(runs, tmp_path / "out")
    csv = pd.read_csv(tmp_path / "out" / "comparison.csv").set_index("variant")
    assert csv.loc["raw", "n_seeds"] == 1 and csv.loc["raw", "seeds"] == "7"
    assert math.isnan(csv.loc["raw", "bn_object_acc_sd"])  # no fake 0
    assert csv.loc["raw", "bn_object_acc_se_test"] == pytest.approx(_se(0.30, 100), rel=1e-12)
    big = _finding(result, "raw: network object accuracy")
    assert big.startswith("raw: network object accuracy 0.300 (1 seed) vs base 0.520 ± 0.020 (−22.0 points, "
                          "beyond the test-split error; only one seed")
    noise = 2 * math.sqrt(_se(0.30, 100) ** 2 + ((_se(0.50, N_TEST) + _se(0.52, N_TEST) + _se(0.54, N_TEST)) / 3) ** 2)
    assert f"{noise * 100:.1f} points" in big
    # 0.73 vs 0.72: 1 point against a ~9.7-point test-split noise
    assert "within the test-split error; only one seed" in _finding(result, "raw: network effect accuracy")
    assert "not judged: only one seed and no test-split error" in _finding(result, "raw: object NMI")
    text = (tmp_path / "out" / "comparison.md").read_text()
    assert "30.0% (1 seed) [4.6]" in text
    assert "30.0 ± " not in text


def test_seeds_that_agree_are_judged_against_the_test_split_error(tmp_path):
    # the smoke study's case: both seeds give the same numbers on a 5-row test split, so the seed
    # spread is 0, and a one-row difference must not count as real
    runs = [StudyRun(variant, seed, _metrics(tmp_path / variant / str(seed) / "metrics.json", n_test=5,
                                             bn_object_acc=acc, bn_effect_from_object_acc=0.6,
                                             svm_effect_from_object_acc=0.4))
            for variant, acc in (("base", 0.4), ("pca", 0.6)) for seed in (0, 1)]
    result = compare(runs, tmp_path / "out")
    noise = 2 * math.sqrt(_se(0.6, 5) ** 2 + _se(0.4, 5) ** 2)  # 62.0 points
    assert _finding(result, "pca: network object accuracy").endswith(
        f"(+20.0 points, within the test-split error; the seed spread is smaller (2 × Welch SE = 0.0 points): "
        f"judged against 2 × combined test-split SE = {100 * noise:.1f} points)")
    claim = next(line for line in result.markdown.splitlines() if line.startswith("- effect from the object alone"))
    assert claim.endswith(f"ours: network 0.600 ± 0.000 vs SVM 0.400 ± 0.000 (+20.0 points, noise {100 * noise:.1f}) "
                          "— ours tie within the noise.")


def test_planning_success_where_present(tmp_path):
    rows = {"base": [[("left 0.1 m", "network", 10, 8, 0.8), ("left 0.1 m", "random", 10, 2, 0.2)],
                     [("left 0.1 m", "network", 20, 12, 0.6), ("left 0.1 m", "random", 20, 4, 0.2)]],
            "pca": [[("left 0.1 m", "network", 10, 3, 0.3), ("left 0.1 m", "random", 10, 2, 0.2)],
                    [("left 0.1 m", "network", 10, 5, 0.5), ("left 0.1 m", "random", 10, 2, 0.2)]]}
    runs = []
    for name, per_seed in rows.items():
        for seed, plan_rows in enumerate(per_seed):
            folder = tmp_path / name / str(seed)
            runs.append(StudyRun(name, seed, _metrics(folder / "metrics.json"),
                                 _closed_loop(folder / "closed_loop.csv", plan_rows)))
    result = compare(runs, tmp_path / "out")
    csv = pd.read_csv(tmp_path / "out" / "comparison.csv").set_index("variant")
    key = "plan_left_0.1_m_network"
    assert csv.loc["base", f"{key}_mean"] == pytest.approx(0.7)
    assert csv.loc["base", f"{key}_sd"] == pytest.approx(math.sqrt(0.02))
    assert csv.loc["base", f"{key}_se_test"] == pytest.approx((_se(0.8, 10) + _se(0.6, 20)) / 2)
    assert csv.loc["pca", "plan_left_0.1_m_random_sd"] == 0.0
    sentence = _finding(result, "pca: planning success at 'left 0.1 m' (network policy)")
    # 0.4 ± 0.141 vs 0.7 ± 0.141: the seed spread's noise 2 * sqrt(0.02/2 + 0.02/2) = 28.3 points, just
    # below the 30-point drop; but 10-20 episodes a seed count more coarsely: 2 * sqrt(se_a² + se_b²), with
    # se_base = (se(0.8, 10) + se(0.6, 20)) / 2 and se_pca = (se(0.3, 10) + se(0.5, 10)) / 2, is 38.4 points
    assert ("(−30.0 points, within the test-split error; the seed spread is smaller (2 × Welch SE = 28.3 points): "
            "judged against 2 × combined test-split SE = 38.4 points)") in sentence
    assert "(+0.0 points, no difference)" in _finding(result, "pca: planning success at 'left 0.1 m' (random")
    assert "planning: closed-loop success" in (tmp_path / "out" / "comparison.md").read_text()


# at the second point base's network object accuracy is 20 points higher, and pca matches it there
BASE_AT_7_3 = [dict(v, bn_object_acc=v["bn_object_acc"] + 0.2) for v in BASE]


def _point_runs(tmp_path, per_point, points):
    """The runs of a study at ``points``, labelled as the workflow labels them (``member_points``)."""
    runs = []
    for variant in ("base", "pca"):
        for label, point in member_points(variant, points):
            runs += [StudyRun(label, seed, _metrics(tmp_path / label / f"seed~{seed}" / "metrics.json", **values))
                     for seed, values in enumerate(per_point[point][variant])]
    return runs


def test_each_point_is_compared_with_the_reference_at_that_point(tmp_path):
    points = [[5, 2], [7, 3]]
    per_point = {(5, 2): {"base": BASE, "pca": PCA}, (7, 3): {"base": BASE_AT_7_3, "pca": BASE_AT_7_3}}
    a, b = "object_k~5/bottleneck~2", "object_k~7/bottleneck~3"
    result = compare(_point_runs(tmp_path, per_point, points), tmp_path / "out",
                     overrides={"base": [], "pca": ["ablation=pca"]})
    assert result.table["variant"].tolist() == [f"base@{a}", f"pca@{a}", f"base@{b}", f"pca@{b}"]
    # against base at its own point: an 11-point drop at the first, none at the second (against
    # the other point's base it would read +9 and -9 points)
    assert _finding(result, f"pca@{a}: network object accuracy").startswith(
        f"pca@{a}: network object accuracy 0.410 ± 0.010 vs base@{a} 0.520 ± 0.020 (−11.0 points, beyond")
    assert _finding(result, f"pca@{b}: network object accuracy").endswith("(+0.0 points, no difference)")
    assert not any(f.startswith("base@") for f in result.findings)
    text = result.markdown
    assert "## What the variants show (against `base` at the same point)" in text
    # the claims and the explanation that pca tests, at each point on that point's base
    for point in (a, b):
        assert f"## The paper's claims, judged on `base@{point}` against the same noise" in text
        assert f"with PCA instead of the autoencoder (`pca@{point}`), object NMI is" in text
    assert f"0.210 ± 0.010 against 0.320 ± 0.020 for `base@{a}`" in text


def test_a_point_without_the_reference_is_refused(tmp_path):
    points = [[5, 2], [7, 3]]
    runs = _point_runs(tmp_path, {(5, 2): {"base": BASE, "pca": PCA}, (7, 3): {"base": [], "pca": PCA}}, points)
    with pytest.raises(StudyInputError, match="reference variant 'base' is not among the runs at point "
                                              "object_k~7/bottleneck~3"):
        compare(runs, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_study_of_one_point_labels_its_runs_by_variant_alone():
    assert member_points("pca", [[7, 3]]) == [("pca", (7, 3))]
    assert member_points("pca", [[7, 3], [5, 2]]) == [("pca@object_k~7/bottleneck~3", (7, 3)),
                                                     ("pca@object_k~5/bottleneck~2", (5, 2))]


def test_figure_is_a_png_of_sane_size(study):
    result, out = study
    path = out / "comparison.png"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > 20_000
    with Image.open(path) as image:
        width, height = image.size
    assert 800 <= width <= 5000 and 400 <= height <= 4000
    assert not list(out.glob(".*.tmp"))


def _assert_nothing_written(out, before):
    assert sorted(p.name for p in out.iterdir()) == ["comparison.csv"]
    assert (out / "comparison.csv").read_text() == before


@pytest.mark.parametrize("break_it, message", [
    (lambda runs, tmp: runs[1].metrics.unlink(), ["'base' seed 1", "metrics.json does not exist"]),
    (lambda runs, tmp: runs[4].metrics.write_text(
        json.dumps({k: 0.5 for k in HEADLINE_KEYS if k != "object_ari"} | {"n_test": 10.0})),
     ["'pca' seed 1", "lacks ['object_ari']"]),
    (lambda runs, tmp: runs.append(StudyRun("pca", 2, runs[5].metrics)), ["'pca' seed 2 is listed twice"]),
    (lambda runs, tmp: runs.__setitem__(slice(0, 3), []), ["reference variant 'base' is not among the runs"]),
    (lambda runs, tmp: runs.__setitem__(0, StudyRun("base", 0, runs[0].metrics, tmp / "nope.csv")),
     ["closed_loop.csv given for seeds [0] but not for [1, 2]", "nope.csv does not exist"]),
])
def test_bad_input_is_refused_before_anything_is_written(tmp_path, break_it, message):
    runs = _runs(tmp_path, {"base": BASE, "pca": PCA})
    out = tmp_path / "out"
    out.mkdir()
    (out / "comparison.csv").write_text("an older comparison\n")
    break_it(runs, tmp_path)
    with pytest.raises(StudyInputError) as err:
        compare(runs, out)
    for part in message:
        assert part in str(err.value)
    _assert_nothing_written(out, "an older comparison\n")


def test_the_paper_claims_and_the_explanations_are_judged_from_the_numbers(tmp_path):
    def run(variant, seed, svm_object, bn_object, nmi):
        metrics = {m.key: 0.5 for m in HEADLINE}
        metrics.update(svm_object_acc=svm_object, bn_object_acc=bn_object, object_nmi=nmi, n_test=N_TEST)
        path = tmp_path / variant / str(seed) / "metrics.json"
        path.parent.mkdir(parents=True)
        path.write_text(json.dumps(metrics))
        return StudyRun(variant, seed, path)

    runs = [run("base", s, 0.85 + d, 0.50 + d, 0.35) for s, d in enumerate((0.0, 0.01, -0.01))]
    runs += [run("no_shape_effect", s, 0.60 + d, 0.50, 0.35) for s, d in enumerate((0.0, 0.01, -0.01))]
    text = compare(runs, tmp_path / "out", overrides={"base": [], "no_shape_effect": ["ablation=no_shape"]}).markdown
    # ours: SVM beats the network on objects by 35 points, the paper's network wins by 12.7
    assert "object given action and effect: the paper's network wins by 12.7 points" in text
    assert "ours disagree: the SVM wins" in text
    # the leak closed: SVM (b) falls 25 points, far beyond a 1-point seed spread
    assert "with the shape leak closed (`no_shape_effect`), SVM object accuracy is 0.600 ± 0.010" in text
    assert "(-25.0 points, beyond the seed spread)" in text
    # effect accuracies are equal (0.5 vs 0.5): a tie, not a win
    assert "effect given object and action: the paper's SVM wins by 12.8 points" in text
    assert "ours tie within the noise" in text
