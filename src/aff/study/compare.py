"""A study's comparison: one row per variant, every headline number as mean ± sd over learning
seeds beside its test-split standard error, and what each variant shows against the reference.

Inputs are the records of the study's runs (:class:`StudyRun`: variant, seed, the sweep point's
``metrics.json``, optionally the run's ``planning/closed_loop.csv``). :func:`compare` reads and
checks all of them before it writes anything, then writes ``comparison.csv``, ``comparison.md`` and
``comparison.png`` (each atomically) into the study's folder.

Noise. A difference between a variant and the reference is called *beyond the seed spread* when
``|mean_a − mean_b| > 2·sqrt(sd_a²/n_a + sd_b²/n_b)`` (Welch's standard error of a difference of
two means, over seeds). When either side has a single seed there is no spread, and when the
seeds agree more closely than the test split can tell (seeds that give the same number have no
spread at all, yet each number is counted on a finite test split), the difference is judged
against ``2·sqrt(se_a² + se_b²)``, the two runs' test-split standard errors combined, and the
sentence says so.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from aff.data.atomic import write_figure, write_text
from aff.markdown import table as markdown_table
from aff.plan.scenes import ALL_OBJECTS
from aff.study.design import member_label, split_label

CSV_NAME, MARKDOWN_NAME, FIGURE_NAME = "comparison.csv", "comparison.md", "comparison.png"
CLOSED_LOOP_COLUMNS = ("goal", "policy", "episodes", "success_rate")


class StudyInputError(ValueError):
    """A study's runs cannot be compared (names the files and variants, and what was expected)."""


@dataclass(frozen=True)
class StudyRun:
    """One variant × seed of a study: its sweep point's ``metrics.json`` and, where the study
    plans, its ``planning/closed_loop.csv``."""

    variant: str
    seed: int
    metrics: str | os.PathLike
    closed_loop: str | os.PathLike | None = None


@dataclass(frozen=True)
class Metric:
    """A headline number. ``key`` is its ``metrics.json`` name (and the stem of its CSV columns);
    ``se_count`` names the count of its binomial standard error sqrt(p(1 − p)/count): ``n_test``
    for test-split fractions, ``episodes`` for planning success, None where no such error applies
    (NMI and ARI are not proportions; purity is measured on all rows, whose count metrics.json
    does not hold). ``percent``: shown as a percentage, its differences in points."""

    key: str
    label: str
    short: str
    group: str
    percent: bool = True
    se_count: str | None = "n_test"


def _accuracies(group: str, names: Sequence[tuple[str, str]], suffix: str, what: str) -> tuple[Metric, ...]:
    return tuple(Metric(f"{method}_{question}{suffix}", f"{word} {text} {what}", f"{word} {text}", group)
                 for question, text in names for method, word in (("bn", "network"), ("svm", "SVM")))


_QUESTIONS = (("effect", "effect"), ("object", "object"), ("action", "action"))
HEADLINE: tuple[Metric, ...] = (
    *_accuracies("Table 1: argmax accuracy", _QUESTIONS, "_acc", "accuracy"),
    *(Metric(f"bn_{q}_hit_p0.25", f"network {q} hit rate at p > 0.25", f"{q} hit", "Table 2–3: p > 0.25")
      for q, _ in _QUESTIONS),
    Metric("tuple_acc_p0.25", "(action, object) tuple accuracy at p > 0.25", "tuple acc.", "Table 2–3: p > 0.25"),
    *_accuracies("Table 4: one input missing", (("effect_from_action", "effect-from-action"),
                                                ("effect_from_object", "effect-from-object")), "_acc", "accuracy"),
    Metric("object_nmi", "object NMI", "NMI", "object categories vs true types", percent=False, se_count=None),
    Metric("object_ari", "object ARI", "ARI", "object categories vs true types", percent=False, se_count=None),
    Metric("object_purity", "object purity", "purity", "object categories vs true types", se_count=None),
)
_REQUIRED_KEYS = tuple(m.key for m in HEADLINE) + ("n_test",)


@dataclass(frozen=True)
class Comparison:
    """What :func:`compare` wrote: the reference variant (without a point), the CSV's table, the
    metrics compared (headline plus planning), the "what the variants show" sentences, the
    markdown, and the three paths."""

    reference: str
    table: pd.DataFrame
    metrics: tuple[Metric, ...]
    findings: tuple[str, ...]
    markdown: str
    paths: tuple[Path, Path, Path]


# ---------------------------------------------------------------------------------------- reading

def _where(run: StudyRun) -> str:
    return f"variant {run.variant!r} seed {run.seed}"


def _check_records(runs: Sequence[StudyRun], reference: str) -> list[str]:
    problems: list[str] = []
    if not runs:
        return ["no runs given: a study compares at least one variant × seed"]
    seen: dict[tuple[str, int], int] = {}
    for i, run in enumerate(runs):
        if not isinstance(run.variant, str) or not run.variant:
            problems.append(f"run {i}: variant must be a non-empty name, got {run.variant!r}")
        if isinstance(run.seed, bool) or not isinstance(run.seed, (int, np.integer)):
            problems.append(f"run {i} ({run.variant!r}): seed must be an integer, got {run.seed!r}")
            continue
        key = (run.variant, int(run.seed))
        if key in seen:
            problems.append(f"{_where(run)} is listed twice (runs {seen[key]} and {i}); "
                            "expected each seed once per variant")
        seen.setdefault(key, i)
    variants = list(dict.fromkeys(r.variant for r in runs))
    for point in dict.fromkeys(split_label(v)[1] for v in variants):
        if member_label(reference, point) not in variants:
            at = "" if point is None else f" at point {point}"
            problems.append(f"reference variant {reference!r} is not among the runs{at}; expected one of {variants}")
    with_plan = {v: {r.closed_loop is not None for r in runs if r.variant == v} for v in variants}
    for variant, kinds in with_plan.items():
        if len(kinds) > 1:
            planned = sorted(r.seed for r in runs if r.variant == variant and r.closed_loop is not None)
            unplanned = sorted(r.seed for r in runs if r.variant == variant and r.closed_loop is None)
            problems.append(f"variant {variant!r}: closed_loop.csv given for seeds {planned} but not for {unplanned}; "
                            "expected planning for every seed of a variant or for none")
    return problems


def _read_metrics(run: StudyRun, problems: list[str]) -> dict[str, float]:
    path = Path(run.metrics)
    if not path.is_file():
        problems.append(f"{_where(run)}: {path} does not exist; expected the sweep point's metrics.json "
                        "(written by evaluate_point)")
        return {}
    try:
        values = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        problems.append(f"{_where(run)}: {path} is not JSON ({err})")
        return {}
    if not isinstance(values, dict):
        problems.append(f"{_where(run)}: {path} holds a {type(values).__name__}; expected a flat dict of numbers")
        return {}
    missing = [k for k in _REQUIRED_KEYS if k not in values]
    if missing:
        problems.append(f"{_where(run)}: {path} lacks {missing}; expected every headline number "
                        f"{list(_REQUIRED_KEYS)}")
    bad = [k for k in _REQUIRED_KEYS
           if k in values and (isinstance(values[k], bool) or not isinstance(values[k], (int, float)))]
    if bad:
        problems.append(f"{_where(run)}: {path} has non-numeric {', '.join(f'{k}={values[k]!r}' for k in bad)}")
    elif "n_test" in values and not values["n_test"] > 0:
        problems.append(f"{_where(run)}: {path} has n_test={values['n_test']!r}; expected a positive count")
    return {k: float(values[k]) for k in _REQUIRED_KEYS if k in values and k not in bad}


def _slug(text: str) -> str:
    return re.sub(r"[^0-9A-Za-z.]+", "_", text).strip("_")


def plan_metric(goal: str, policy: str) -> Metric:
    """The comparison's metric for closed-loop success of ``policy`` at ``goal`` (a closed_loop.csv row)."""
    return Metric(f"plan_{_slug(goal)}_{_slug(policy)}", f"planning success at '{goal}' ({policy} policy)",
                  f"{goal}, {policy}", "planning: closed-loop success", se_count="episodes")


def _read_closed_loop(run: StudyRun, problems: list[str]) -> dict[Metric, tuple[float, float]]:
    """(success_rate, episodes) per planning metric of one run."""
    path = Path(run.closed_loop)
    if not path.is_file():
        problems.append(f"{_where(run)}: {path} does not exist; expected planning's closed_loop.csv")
        return {}
    try:
        df = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
        problems.append(f"{_where(run)}: {path} is not a CSV ({err})")
        return {}
    missing = [c for c in CLOSED_LOOP_COLUMNS if c not in df.columns]
    if missing:
        problems.append(f"{_where(run)}: {path} lacks columns {missing}; expected {list(CLOSED_LOOP_COLUMNS)}")
        return {}
    if "object_type" in df.columns:  # the rows over all object types; the others break them down
        df = df[df["object_type"] == ALL_OBJECTS]
    twice = df[df.duplicated(["goal", "policy"], keep=False)][["goal", "policy"]].drop_duplicates()
    if len(twice):
        problems.append(f"{_where(run)}: {path} has (goal, policy) rows more than once: "
                        f"{list(twice.itertuples(index=False, name=None))}")
        return {}
    return {plan_metric(str(r.goal), str(r.policy)): (float(r.success_rate), float(r.episodes))
            for r in df.itertuples()}


# ------------------------------------------------------------------------------------- statistics

@dataclass(frozen=True)
class Stats:
    mean: float
    sd: float  # ddof = 1; NaN with fewer than 2 seeds
    n: int
    se_test: float  # binomial standard error of one seed's number, averaged over seeds; NaN where none applies


def summarize(values: Sequence[float], counts: Sequence[float] | None) -> Stats:
    """Mean, sd (ddof = 1) and count of the non-NaN ``values``, and the mean over them of the binomial
    standard error sqrt(p(1 − p)/count) (``counts`` None: no standard error)."""
    v = np.asarray(values, dtype=float)
    keep = ~np.isnan(v)
    v = v[keep]
    n = len(v)
    mean = float(v.mean()) if n else math.nan
    sd = float(v.std(ddof=1)) if n >= 2 else math.nan
    if counts is None or not n:
        return Stats(mean, sd, n, math.nan)
    c = np.asarray(counts, dtype=float)[keep]
    se = np.sqrt(np.clip(v * (1 - v), 0.0, None) / c)
    return Stats(mean, sd, n, float(se.mean()))


def _variant_stats(values: dict[str, list[dict]], metrics: Sequence[Metric]) -> dict[str, dict[str, Stats]]:
    out: dict[str, dict[str, Stats]] = {}
    for variant, per_seed in values.items():
        out[variant] = {}
        for m in metrics:
            pairs = [seed[m.key] for seed in per_seed if m.key in seed]
            counts = None if m.se_count is None else [count for _, count in pairs]
            out[variant][m.key] = summarize([value for value, _ in pairs], counts)
    return out


@dataclass(frozen=True)
class Verdict:
    difference: float
    noise: float  # 2 × the standard error of the difference; NaN where it cannot be judged
    basis: str  # "seed spread", "test-split error", or "none"
    spread: float = math.nan  # with basis "test-split error": the seed spread's noise where there was one, smaller

    @property
    def beyond(self) -> bool:
        return abs(self.difference) > self.noise


def judge(a: Stats, b: Stats) -> Verdict:
    """Whether mean ``a`` differs from mean ``b`` by more than twice the noise (see the module doc)."""
    diff = a.mean - b.mean
    test = 2 * math.sqrt(a.se_test ** 2 + b.se_test ** 2)  # NaN for a number without one (NMI, ARI, purity)
    if a.n >= 2 and b.n >= 2:
        spread = 2 * math.sqrt(a.sd ** 2 / a.n + b.sd ** 2 / b.n)
        if test > spread:
            return Verdict(diff, test, "test-split error", spread)
        return Verdict(diff, spread, "seed spread")
    return Verdict(diff, test, "none" if math.isnan(test) else "test-split error")


# ----------------------------------------------------------------------------------------- words

def _num(x: float) -> str:
    return f"{x:.3f}"


def _signed(x: float, m: Metric) -> str:
    sign = "−" if x < 0 else "+"
    return f"{sign}{abs(x) * 100:.1f} points" if m.percent else f"{sign}{abs(x):.3f}"


def _magnitude(x: float, m: Metric) -> str:
    return f"{x * 100:.1f} points" if m.percent else f"{x:.3f}"


def _stated(s: Stats, m: Metric) -> str:
    if s.n >= 2:
        return f"{_num(s.mean)} ± {_num(s.sd)}"
    return f"{_num(s.mean)} (1 seed)"


def finding(variant: str, reference: str, m: Metric, a: Stats, b: Stats) -> str:
    """One sentence: ``variant``'s ``m`` against the reference's, and whether it exceeds the noise."""
    if a.n == 0 or b.n == 0:
        side = variant if a.n == 0 else reference
        return f"{variant}: {m.label} not compared ({side} has no value for it)"
    v = judge(a, b)
    head = f"{variant}: {m.label} {_stated(a, m)} vs {reference} {_stated(b, m)} ({_signed(v.difference, m)}, "
    if abs(v.difference) < 1e-12:
        return head + "no difference)"
    if v.basis == "seed spread":
        word = "beyond" if v.beyond else "within"
        return head + f"{word} the seed spread: 2 × Welch SE = {_magnitude(v.noise, m)})"
    if v.basis == "test-split error":
        word = "beyond" if v.beyond else "within"
        why = ("only one seed, so no seed spread" if math.isnan(v.spread)
               else f"the seed spread is smaller (2 × Welch SE = {_magnitude(v.spread, m)})")
        return head + (f"{word} the test-split error; {why}: judged against 2 × combined test-split SE = "
                       f"{_magnitude(v.noise, m)})")
    return head + "not judged: only one seed and no test-split error for this number)"


def _cell(s: Stats, m: Metric) -> str:
    if s.n == 0:
        return ""
    scale, unit, digits = (100.0, "%", 1) if m.percent else (1.0, "", 3)
    text = f"{s.mean * scale:.{digits}f}"
    text += f" ± {s.sd * scale:.{digits}f}{unit}" if s.n >= 2 else f"{unit} (1 seed)"
    if not math.isnan(s.se_test):
        text += f" [{s.se_test * scale:.{digits}f}]"
    return text


EXPLANATION = (
    "Each cell is mean ± sd over the variant's learning seeds: the mean of the seeds' numbers and "
    "their sample standard deviation (ddof = 1), which says how much the number moves when only the "
    "learning seed changes. Accuracies, hit rates and purity are in percent; NMI and ARI are unitless. "
    "A variant with one seed has no sd: its cell says \"(1 seed)\". The number in brackets is the "
    "test-split standard error of one seed's number, sqrt(p(1 − p)/n), with n the test rows (planning: "
    "the episodes), averaged over seeds; NMI, ARI and purity have none (they are not test-split proportions)."
)
NOISE_RULE = (
    "A difference to the reference counts as beyond the seed spread when |difference| > "
    "2 · sqrt(sd_a²/n_a + sd_b²/n_b) (Welch's standard error of the difference of two means over seeds). "
    "Where either side has one seed, or the combined test-split standard errors 2 · sqrt(se_a² + se_b²) "
    "are the larger (seeds that agree have little or no spread, yet each number is counted on a finite "
    "test split), it is judged against those, and the sentence says so."
)


def _markdown(stats, variants, seeds, metrics, reference, against, findings) -> str:
    lines = ["# Study comparison", "", EXPLANATION, ""]
    for group in dict.fromkeys(m.group for m in metrics):
        in_group = [m for m in metrics if m.group == group]
        rows = [{"variant": v, "seeds": " ".join(map(str, seeds[v])),
                 **{m.short: _cell(stats[v][m.key], m) for m in in_group}} for v in variants]
        lines += [f"## {group}", "", markdown_table(pd.DataFrame(rows)), ""]
    points = " at the same point" if set(against.values()) != {reference} else ""
    lines += [f"## What the variants show (against `{reference}`{points})", "", NOISE_RULE, ""]
    compared = [v for v in variants if v != against[v]]
    for variant in compared:
        lines += [f"### {variant}", ""] + [f"- {text}" for text in findings if text.startswith(f"{variant}: ")] + [""]
    if not compared:
        lines += [f"Only `{reference}` was run: nothing to compare.", ""]
    return "\n".join(lines).rstrip("\n") + "\n"


def _claims(stats, against: Mapping[str, str], overrides: Mapping[str, Sequence[str]]) -> str:
    """The claims and explanations at each point, each judged on that point's reference."""
    from aff.study import claims

    def stated(s: Stats) -> str:
        return _stated(s, None)

    lines = []
    for reference in dict.fromkeys(against.values()):
        at_point = {v: overrides[split_label(v)[0]] for v, ref in against.items()
                    if ref == reference and split_label(v)[0] in overrides}
        paper = claims.paper_claims(stats, reference, judge, stated)
        tested = claims.explanations(stats, reference, at_point, judge, stated, {m.key: m.label for m in HEADLINE})
        lines += ["", f"## The paper's claims, judged on `{reference}` against the same noise", ""]
        lines += [f"- {s}" for s in paper] or ["- (no network and SVM numbers to compare)"]
        lines += ["", "## The report's explanations of where our numbers differ, measured", ""]
        lines += [f"- {s}" for s in tested] or ["- No variant of this study is an ablation that tests one of them "
                                                "(see aff.study.claims.EXPLANATIONS)."]
    return "\n".join(lines) + "\n"


def _csv_table(stats, variants, seeds, metrics) -> pd.DataFrame:
    rows = []
    for v in variants:
        row: dict[str, object] = {"variant": v, "seeds": " ".join(map(str, seeds[v])), "n_seeds": len(seeds[v])}
        for m in metrics:
            s = stats[v][m.key]
            row.update({f"{m.key}_mean": s.mean, f"{m.key}_sd": s.sd, f"{m.key}_n": s.n,
                        f"{m.key}_se_test": s.se_test})
        rows.append(row)
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------------------ entry

def compare(runs: Sequence[StudyRun], out_dir: str | os.PathLike, *, reference: str = "base",
            overrides: Mapping[str, Sequence[str]] | None = None) -> Comparison:
    """Compare a study's variants (one row each) and write ``comparison.csv``, ``comparison.md`` and
    ``comparison.png`` into ``out_dir``.

    A study of several points labels its runs ``<variant>@<point>`` (``aff.study.design.member_label``):
    each is compared with ``reference`` at the same point, and the paper's claims and the
    explanations are judged at each point.

    Every input is read and checked first; any problem (a missing or unreadable metrics.json or
    closed_loop.csv, a missing headline number, a seed listed twice for a variant, planning for
    some seeds of a variant only, a point without the reference) raises :class:`StudyInputError`
    naming the file and variant, and nothing is written. Rows: point by point in the order the
    points first appear in ``runs``, the reference first, the others in the order they first
    appear. ``overrides`` (variant -> its Hydra overrides) lets the markdown say which of the
    report's explanations each ablation tests (``aff.study.claims``).
    """
    from aff.study.figure import comparison_figure  # matplotlib only once the inputs are good

    runs = list(runs)
    problems = _check_records(runs, reference)
    per_run: list[tuple[StudyRun, dict[str, tuple[float, float]]]] = []
    plan_metrics: dict[str, Metric] = {}
    for run in runs:
        values = _read_metrics(run, problems)
        merged = {k: (values[k], values.get("n_test", math.nan)) for k in values}
        if run.closed_loop is not None:
            for m, pair in _read_closed_loop(run, problems).items():
                plan_metrics.setdefault(m.key, m)
                merged[m.key] = pair
        per_run.append((run, merged))
    if problems:
        raise StudyInputError("cannot compare the study's runs:\n  " + "\n  ".join(problems))

    # each run is compared with the reference variant at its own point (aff.study.design.member_label)
    labels = list(dict.fromkeys(r.variant for r in runs))
    against = {v: member_label(reference, split_label(v)[1]) for v in labels}
    references = list(dict.fromkeys(against.values()))
    variants = [v for ref in references for v in [ref, *(v for v in labels if against[v] == ref and v != ref)]]
    per_variant = {v: [merged for run, merged in sorted(per_run, key=lambda p: p[0].seed) if run.variant == v]
                   for v in variants}
    seeds = {v: sorted(int(r.seed) for r in runs if r.variant == v) for v in variants}
    metrics = HEADLINE + tuple(plan_metrics.values())
    stats = _variant_stats(per_variant, metrics)
    findings = tuple(finding(v, against[v], m, stats[v][m.key], stats[against[v]][m.key])
                     for v in variants if v != against[v] for m in metrics)
    table = _csv_table(stats, variants, seeds, metrics)
    text = (_markdown(stats, variants, seeds, metrics, reference, against, findings)
            + _claims(stats, against, overrides or {}))
    fig = comparison_figure(table, metrics, seeds)

    out = Path(out_dir)
    paths = (out / CSV_NAME, out / MARKDOWN_NAME, out / FIGURE_NAME)
    write_figure(fig, paths[2], dpi=110, bbox_inches="tight")
    write_text(table.to_csv(index=False), paths[0])
    write_text(text, paths[1])
    return Comparison(reference, table, metrics, findings, text, paths)
