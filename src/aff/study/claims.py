"""What a study says about the paper's claims and about the report's explanations of where
our numbers differ, each judged against the seed spread (``aff.study.compare.judge``).

- The paper's claims: in its Tables 1 and 4 one method beats the other on each question
  (the network wins objects, the SVM effects); the reference variant's network and SVM are
  compared the same way, and the sentence says whether ours point the same way.
- The report's explanations: each is tested by an ablation. A study variant made of that
  ablation (its overrides name it) is compared with the reference on the number the
  explanation is about, e.g. SVM (b) object accuracy once the shape leak of a vanished
  object is closed.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from aff.evaluate import paper_numbers

# (question, metrics.json suffix, the paper's network and SVM accuracies)
_PAPER = (
    ("effect given object and action", "effect_acc", paper_numbers.TABLE1["bn"]["effect"],
     paper_numbers.TABLE1["svm"]["effect"]),
    ("object given action and effect", "object_acc", paper_numbers.TABLE1["bn"]["object"],
     paper_numbers.TABLE1["svm"]["object"]),
    ("action given object and effect", "action_acc", paper_numbers.TABLE1["bn"]["action"],
     paper_numbers.TABLE1["svm"]["action"]),
    ("effect from the action alone", "effect_from_action_acc", paper_numbers.TABLE4["bn"]["action_only"],
     paper_numbers.TABLE4["svm"]["action_only"]),
    ("effect from the object alone", "effect_from_object_acc", paper_numbers.TABLE4["bn"]["object_only"],
     paper_numbers.TABLE4["svm"]["object_only"]),
)

# ablation override -> (the explanation it tests, the metric it moves, what closing it should do)
EXPLANATIONS = {
    "ablation=no_shape": ("the shape of a vanished object leaks into its effect vector (final features 0, so the "
                          "effect is minus the initial shape) and inflates SVM (b)", "svm_object_acc",
                          "with the shape leak closed"),
    "ablation=visibility_only": ("the same leak through the position entries too", "svm_object_acc",
                                 "with a vanished object's effect reduced to its visibility change"),
    "ablation=shape": ("position features dominate the object categories, so they match the true types "
                       "poorly", "object_nmi", "with the object seen by its shape alone"),
    "ablation=no_position": ("position features dominate the object categories", "object_nmi",
                             "with place replaced by size"),
    "ablation=standardized": ("a few latent outliers stretch one axis, so K-means splits along it",
                              "object_nmi", "with the latent space standardised"),
    "ablation=pca": ("the autoencoder's latent space is what makes the categories", "object_nmi",
                     "with PCA instead of the autoencoder"),
    "ablation=raw": ("the autoencoder's latent space is what makes the categories", "object_nmi",
                     "on the raw standardised features"),
}


def paper_claims(stats: Mapping, reference: str, judge, stated) -> list[str]:
    """One sentence per question: the paper's network-vs-SVM direction and ours, judged."""
    lines = []
    ours = stats[reference]
    for question, suffix, paper_bn, paper_svm in _PAPER:
        bn, svm = ours.get(f"bn_{suffix}"), ours.get(f"svm_{suffix}")
        if bn is None or svm is None or not bn.n or not svm.n:
            continue
        v = judge(bn, svm)
        paper_gap, our_gap = paper_bn - paper_svm, v.difference
        if abs(paper_gap) < 0.01:
            claim = f"the paper's network and SVM tie ({100 * paper_bn:.1f} vs {100 * paper_svm:.1f} %)"
        else:
            claim = (f"the paper's {'network' if paper_gap > 0 else 'SVM'} wins by {100 * abs(paper_gap):.1f} points "
                     f"({100 * paper_bn:.1f} vs {100 * paper_svm:.1f} %)")
        if v.basis == "none" or not v.beyond:
            verdict = "ours tie within the noise"
        else:
            same = (our_gap > 0) == (paper_gap > 0) and abs(paper_gap) >= 0.01
            verdict = f"ours {'agree' if same else 'disagree'}: the {'network' if our_gap > 0 else 'SVM'} wins"
        lines.append(f"{question}: {claim}; ours: network {stated(bn)} vs SVM {stated(svm)} "
                     f"({100 * our_gap:+.1f} points, noise {100 * v.noise:.1f}) — {verdict}.")
    return lines


def explanations(stats: Mapping, reference: str, overrides: Mapping[str, Sequence[str]], judge,
                 stated, labels: Mapping[str, str]) -> list[str]:
    """One sentence per study variant that tests one of the report's explanations; ``labels``
    names each metric for a reader."""
    lines = []
    for variant, extra in overrides.items():
        if variant == reference or variant not in stats:
            continue
        for override in extra:
            if override not in EXPLANATIONS:
                continue
            claim, key, closed = EXPLANATIONS[override]
            a, b = stats[variant].get(key), stats[reference].get(key)
            if a is None or b is None or not a.n or not b.n:
                continue
            v = judge(a, b)
            unit = "points" if key.endswith("_acc") else ""
            diff = f"{100 * v.difference:+.1f} points" if unit else f"{v.difference:+.3f}"
            word = "not judged" if v.basis == "none" else ("beyond" if v.beyond else "within")
            lines.append(f"{closed} (`{variant}`), {labels.get(key, key)} is {stated(a)} against {stated(b)} for "
                         f"`{reference}` ({diff}, {word} the {v.basis if v.basis != 'none' else 'noise'}). "
                         f"It tests: {claim}.")
    return lines
