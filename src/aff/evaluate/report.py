"""``results/<exp>/report.md``: the reference point's tables beside the paper's, the sweep
summary, cluster quality, figure links, and what differs from the paper and why.

Every sentence of judgement is chosen by the measured numbers (differences beyond twice
the binomial standard error of our test set are called differences; smaller ones are
not), so the text cannot claim what the numbers do not show.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Mapping, Sequence

import pandas as pd

from aff.evaluate import paper_numbers as paper
from aff.evaluate.queries import FULL_QUESTIONS
from aff.markdown import table as _markdown
from aff.paths import FIGURES_DIR, POINT_FIGURES, STRUCTURE_DAG, SWEEP_HEATMAPS, ExperimentPaths, PointPaths
from aff.variants import BASE


def read_tables(point_dir: str | os.PathLike) -> dict[str, pd.DataFrame]:
    folder = PointPaths(Path(point_dir)).tables_dir
    return {p.stem: pd.read_csv(p) for p in sorted(folder.glob("*.csv"))}


def _pct(x: float) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.1f}%"


def _se(p: float, n: int) -> float:
    return math.sqrt(max(p * (1 - p), 0.0) / max(n, 1))


def _compare(ours: float, theirs: float, n: int) -> str:
    """'higher' / 'lower' / 'about the same' beyond twice our standard error."""
    margin = 2 * max(_se(ours, n), 1e-9)
    if ours > theirs + margin:
        return "higher than"
    if ours < theirs - margin:
        return "lower than"
    return "within twice our standard error of"


def _majority(confusion: pd.DataFrame) -> float:
    """Accuracy of always answering the most common true class (rows of a confusion table)."""
    counts = confusion.drop(columns=["true"]).sum(axis=1)
    return float(counts.max() / counts.sum()) if counts.sum() else float("nan")


def _table1(t: Mapping[str, pd.DataFrame], n: int) -> tuple[str, list[str]]:
    t1 = t["table1_argmax"].set_index("prediction")
    rows, notes = [], []
    for q in FULL_QUESTIONS:
        ours_bn, ours_svm = t1.loc[q, "bn_accuracy"], t1.loc[q, "svm_accuracy"]
        chance = _majority(t[f"confusion_bn_{q}"])
        rows.append({"prediction": q, "paper SVM": _pct(paper.TABLE1["svm"][q]), "paper network": _pct(paper.TABLE1["bn"][q]),
                     "our SVM": _pct(ours_svm), "our network": _pct(ours_bn),
                     "our network ± 1 s.e.": _pct(_se(ours_bn, n)), "majority class": _pct(chance)})
        paper_order = "better" if paper.TABLE1["bn"][q] > paper.TABLE1["svm"][q] else "worse"
        ours_vs = _compare(ours_bn, ours_svm, n)
        notes.append(f"{q.capitalize()} prediction: our network is {ours_vs} our SVM "
                     f"({_pct(ours_bn)} vs {_pct(ours_svm)}); in the paper the network did {paper_order} than the "
                     f"SVM ({_pct(paper.TABLE1['bn'][q])} vs {_pct(paper.TABLE1['svm'][q])}). Our network is "
                     f"{_compare(ours_bn, paper.TABLE1['bn'][q], n)} the paper's network; always answering the most "
                     f"common class would score {_pct(chance)}.")
    return _markdown(pd.DataFrame(rows)), notes


def _table2(t: Mapping[str, pd.DataFrame]) -> str:
    t2 = t["table2_threshold_sets"]
    rows = []
    svm = t2[t2["method"] == "svm"].set_index("prediction")
    rows.append({"row": "SVM", **{f"{q} (paper)": _pct(paper.TABLE2_SVM[q]) for q in FULL_QUESTIONS},
                 **{f"{q} (ours)": _pct(svm.loc[q, "hit_rate"]) for q in FULL_QUESTIONS}})
    bn = t2[t2["method"] == "bn"]
    for threshold, part in bn.groupby("threshold", sort=False):
        part = part.set_index("prediction")
        ref = paper.TABLE2_BN.get(round(float(threshold), 4), {})
        row = {"row": f"p(x) > {threshold:g}"}
        row.update({f"{q} (paper)": _pct(ref.get(q, float("nan"))) for q in FULL_QUESTIONS})
        row.update({f"{q} (ours)": f"{_pct(part.loc[q, 'hit_rate'])}, set {part.loc[q, 'mean_set_size']:.2f}"
                    f"/{int(part.loc[q, 'n_states'])}" for q in FULL_QUESTIONS})
        rows.append(row)
    return _markdown(pd.DataFrame(rows))


def _table3(t: Mapping[str, pd.DataFrame]) -> tuple[str, str]:
    t3 = t["table3_action_object_tuples"]
    rows = []
    for r in t3.itertuples():
        ref = paper.TABLE3.get(round(float(r.threshold), 4), {})
        rows.append({"threshold": f"p > {r.threshold:g}", "paper test rows": paper.TEST_ROWS,
                     "paper tuples": ref.get("tuples", ""), "paper accuracy": ref.get("accuracy", ""),
                     "our test rows": r.n_test, "our tuples": r.tuples_searched, "our exhaustive": r.exhaustive,
                     "our share searched": _pct(r.fraction_searched), "our accuracy": f"{r.accuracy:.2f}"})
    ref = t3.loc[t3["threshold"].sub(0.25).abs().idxmin()]
    paper_share = paper.TABLE3[0.25]["tuples"] / paper.TABLE3_EXHAUSTIVE
    note = (f"At p > {ref['threshold']:g} our search checks {_pct(ref['fraction_searched'])} of the exhaustive "
            f"{int(ref['exhaustive'])} tuples and finds the true tuple in {_pct(ref['accuracy'])} of the rows; the "
            f"paper checked {_pct(paper_share)} of {paper.TABLE3_EXHAUSTIVE} with accuracy "
            f"{_pct(paper.TABLE3[0.25]['accuracy'])}.")
    return _markdown(pd.DataFrame(rows)), note


def _tables45(t: Mapping[str, pd.DataFrame], n: int) -> tuple[str, str, list[str]]:
    t4 = t["table4_missing_argmax"].set_index("prediction")
    names = {"effect_from_action": "action_only", "effect_from_object": "object_only"}
    rows, notes = [], []
    for method, label in (("svm", "SVM"), ("bn", "network")):
        row = {"row": label}
        for q, key in names.items():
            row[f"{key} (paper)"] = _pct(paper.TABLE4[method][key])
            row[f"{key} (ours)"] = _pct(t4.loc[q, f"{method}_accuracy"])
        rows.append(row)
    for q, key in names.items():
        ours_bn, ours_svm = t4.loc[q, "bn_accuracy"], t4.loc[q, "svm_accuracy"]
        notes.append(f"Effect from the {key.split('_')[0]} alone: our network is {_compare(ours_bn, ours_svm, n)} our "
                     f"SVM ({_pct(ours_bn)} vs {_pct(ours_svm)}; paper {_pct(paper.TABLE4['bn'][key])} vs "
                     f"{_pct(paper.TABLE4['svm'][key])}).")
    t5 = t["table5_missing_threshold_sets"]
    rows5 = []
    for threshold, part in t5[t5["method"] == "bn"].groupby("threshold", sort=False):
        part = part.set_index("prediction")
        ref = paper.TABLE5_BN.get(round(float(threshold), 4), {})
        row = {"row": f"p(x) > {threshold:g}"}
        for q, key in names.items():
            row[f"{key} (paper)"] = _pct(ref.get(key, float("nan")))
            row[f"{key} (ours)"] = f"{_pct(part.loc[q, 'hit_rate'])}, set {part.loc[q, 'mean_set_size']:.2f}"
        rows5.append(row)
    return _markdown(pd.DataFrame(rows)), _markdown(pd.DataFrame(rows5)), notes


def _cluster_words(quality: Mapping[str, float]) -> str:
    nmi, purity = quality["nmi"], quality["purity"]
    if nmi >= 0.8:
        verdict = "largely recover the simulator's object types"
    elif nmi >= 0.4:
        verdict = "partly recover the simulator's object types"
    else:
        verdict = "do not recover the simulator's object types"
    return (f"The object categories {verdict} (NMI {nmi:.2f}, ARI {quality['ari']:.2f}, purity {purity:.2f}); the "
            "network's 'true' object is the learned category, so its object accuracy measures consistency with the "
            "clustering, not recognition of object types.")


def _link(path: Path, exp: ExperimentPaths) -> str:
    """``path`` relative to the report's folder (a variant's report links to the base run's figures)."""
    return os.path.relpath(path, exp.report.parent)


def build_report(exp_name: str, exp: ExperimentPaths, reference: tuple[int, int], summary: pd.DataFrame,
                 svm_settings: Mapping, planning: str | None = None, structure: str | None = None,
                 structures: Sequence[str] = ()) -> str:
    """The report's markdown; ``svm_settings`` is the ``svm`` config group the SVMs were fitted with,
    ``planning`` the planning stage's markdown section (``planning/planning.md``) and ``structure``
    the structure comparison's (``structure/structure.md``), each if it ran; ``structures`` the
    structures whose DAGs that comparison drew."""
    k, b = reference
    point_dir = exp.point(k, b).evaluated_dir
    t = read_tables(point_dir)
    n = int(t["table1_argmax"]["n_rows"].iloc[0])
    quality = t["cluster_quality"].set_index("metric")["value"].to_dict()
    rel = Path(_link(point_dir, exp))
    t1, notes1 = _table1(t, n)
    t3, note3 = _table3(t)
    t4, t5, notes45 = _tables45(t, n)
    scores = t["network_scores"]
    variant = exp.variant("summarize")
    out = [
        f"# aff: experiment `{exp_name}`" + ("" if variant == BASE else f", variant `{variant}`"),
        "",
        f"Reference point: object K = {k}, bottleneck = {b} (the paper's: K = {paper.OBJECT_K}, "
        f"bottleneck = {paper.BOTTLENECK}). Test split: {n} rows (the paper's: {paper.TEST_ROWS}); one standard error "
        f"of an accuracy near 50% is {_pct(_se(0.5, n))} here. Ground truth of each question: the executed action, "
        "and the learned categories of the test row for object and effect (the paper has no labels).",
        "",
        "## Table 1: argmax prediction",
        "", t1, "", *[f"- {s}" for s in notes1], "",
        "## Table 2: threshold sets (hit rate; our mean set size / number of states)",
        "", _table2(t), "",
        "## Table 3: (action, object) tuples given only the effect",
        "", t3, "", f"- {note3}", "",
        "## Table 4: effect with missing information (argmax)",
        "", t4, "", *[f"- {s}" for s in notes45], "",
        "## Table 5: effect with missing information (threshold sets)",
        "", t5, "",
        "## Network log-loss and calibration",
        "", _markdown(scores), "",
        "log_loss in nats (uniform_log_loss: a uniform guess); ece: expected calibration error of the top-1 "
        "probability over equal-width bins.",
        "",
        "## Cluster quality against the simulator's object types",
        "", f"On all {int(quality['n_rows'])} rows, train and test (the clustering never sees the object types).", "", _markdown(t["cluster_quality"]), "", _markdown(t["object_contingency"]), "",
        f"- {_cluster_words(quality)}",
        "", "Effect categories per (object type, action):", "", _markdown(t["effects_by_type_action"]), "",
        "## Sweep summary (object K x bottleneck)",
        "", _markdown(summary), "", *_sweep_words(summary), "",
        # planning.md brings its own "## Planning ..." heading
        planning.strip() if planning else "## Planning with the learned affordances\n\n"
        "The planning stage has not run (python -m aff.apps.plan).", "",
        # structure.md brings its own "## Structure learning" heading
        structure.strip() if structure else "## Structure learning\n\n"
        "The structure stages have not run (python -m aff.apps.compare_structures).", "",
        "## Figures",
        "", f"- [one interaction: the scene and its range images]({_link(exp.scene_figure, exp)})",
        f"- [Fig. 4: one cylinder's features (another type's if none was simulated)]({_link(exp.feature_figures[0], exp)}), "
        f"[mean features per object type]({_link(exp.feature_figures[1], exp)})",
        *[f"- [{caption}]({rel / FIGURES_DIR / name})" for name, caption in POINT_FIGURES.items()],
        *[f"- [sweep heat map: {caption}]({_link(exp.sweep_heatmap(metric), exp)})"
          for metric, caption in SWEEP_HEATMAPS.items()],
        *[f"- [the DAG of structure `{name}`]({_link(exp.structure_dir(name) / STRUCTURE_DAG, exp)})"
          for name in structures], "",
        "## Where our numbers differ from the paper's, and why",
        "",
        *_differences(t, n, quality, svm_settings),
        "",
    ]
    return "\n".join(out)


def _sweep_words(summary: pd.DataFrame) -> list[str]:
    """Which grid point is best by each headline number (ties: the first in grid order)."""
    lines = []
    for column, what in (("bn_effect_acc", "network effect accuracy"), ("bn_object_acc", "network object accuracy"),
                         ("object_nmi", "object categories against the true types (NMI)")):
        values = summary[column]
        if values.notna().any():
            best = summary.loc[values.idxmax()]
            lines.append(f"- Highest {what}: object K = {int(best['object_k'])}, bottleneck = {int(best['bottleneck'])} "
                         f"({best[column]:.3f}; range over the grid {values.min():.3f} to {values.max():.3f}).")
    lines.append("- Object accuracy is measured against the point's own categories: a smaller K makes the question "
                 "easier, so compare it across K only together with the NMI column.")
    return lines


def _differences(t: Mapping[str, pd.DataFrame], n: int, quality: Mapping[str, float],
                 svm_settings: Mapping) -> list[str]:
    t1 = t["table1_argmax"].set_index("prediction")
    lines = []
    if n < 1000:
        lines.append(f"- Our test split has only {n} rows: differences of a few points are noise here "
                     f"(one standard error up to {_pct(_se(0.5, n))}), and every comparison below is that coarse.")
    far = [q for q in FULL_QUESTIONS
           if _compare(t1.loc[q, "bn_accuracy"], paper.TABLE1["bn"][q], n) != "within twice our standard error of"]
    if far:
        lines.append(f"- Our network's argmax accuracy differs from the paper's beyond twice our standard error for: "
                     f"{', '.join(far)}. The tasks are not the same: the categories are learned from our own "
                     "PyBullet simulation (a Panda gripper, not the paper's five-fingered hand, our own object set and "
                     "range camera), so the 'true' object and effect categories, and with them every accuracy, "
                     "belong to a different labelling than the paper's.")
    else:
        lines.append("- Our network's argmax accuracies are within twice our standard error of the paper's for all "
                     "three questions.")
    svm_wins = [q for q in FULL_QUESTIONS
                if _compare(t1.loc[q, "svm_accuracy"], t1.loc[q, "bn_accuracy"], n) == "higher than"]
    if svm_wins:
        lines.append(f"- Our SVM beats our network on {', '.join(svm_wins)}: the SVMs see the full feature vectors, "
                     "the network only the categories, so it loses what the discretisation drops (the paper's own "
                     "explanation of its effect row).")
    if quality["nmi"] < 0.8:
        lines.append("- The object categories mix object types (see the contingency table), so object questions "
                     "are about clusters that are not object types; the paper's Fig. 5 shows imperfect clusters too.")
    settings = ", ".join(f"{k}={v}" for k, v in svm_settings.items() if k != "seed")
    lines.append(f"- Our SVMs ({settings}) are our reading of [29]'s setup, whose kernel and parameters the paper "
                 "does not give" + (f"; each is fitted on at most {svm_settings['max_train_rows']} training rows"
                                    if svm_settings.get("max_train_rows") is not None else "") + ".")
    t2 = t["table2_threshold_sets"]
    zero = t2[(t2["method"] == "bn") & (t2["threshold"] == 0.0)]
    if not zero.empty and (zero["hit_rate"] < 1.0).any():
        lines.append("- At p(x) > 0 some true values are missing from the sets: the network gives them probability "
                     "exactly 0 (possible with bn.estimator = mle); the paper's 100% needs every probability above 0.")
    lines.append("- Table 2 and 5 hit rates grow with the set: the mean set sizes beside them say how much of the "
                 "hit rate is bought by answering several values (at p(x) > 0 every value with non-zero probability).")
    lines.append("- Each explanation that an ablation can test is measured by the default study "
                 "(`bash tools/run-pipeline.sh --config study=default`): `studies/default/comparison.md` gives every "
                 "variant's numbers as mean ± sd over seeds, the paper's claims judged against that spread, and what "
                 "each ablation shows (e.g. SVM (b) object accuracy with the vanished object's shape leak closed).")
    return lines
