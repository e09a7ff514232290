"""Wall time of the evaluation of one sweep point at the paper's scale (4288 test rows,
K = 7, 5 effect categories), by step: the network's questions, the tables, the figures,
and logging the point to a fresh MLflow SQLite store. Prints one line per step.

    .venv/bin/python benchmarks/bench_evaluate.py [--rows 4288]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from aff import track
from aff.data.shards import ACTIONS
from aff.evaluate import figures, queries, tables
from aff.learn.bayesnet import AffordanceNetwork, effect_table


def random_network(rng: np.random.Generator, k: int, e: int) -> AffordanceNetwork:
    net = AffordanceNetwork(object_k=k, effect_k=e)
    net.p_object_ = rng.dirichlet(np.ones(k))
    net.p_action_ = np.full(len(ACTIONS), 1 / len(ACTIONS))
    net.p_effect_ = rng.dirichlet(np.ones(e) * 0.5, size=(k, len(ACTIONS)))
    return net


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rows", type=int, default=4288)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    k, e, n = 7, 5, args.rows
    net = random_network(rng, k, e)
    rows = {"object": rng.integers(k, size=n), "action": rng.integers(4, size=n), "effect": rng.integers(e, size=n)}
    timings = {}

    start = time.perf_counter()
    answers = queries.ask(net, rows)
    tuples = queries.ask_tuples(net, rows)
    timings["network questions (5 + tuples)"] = time.perf_counter() - start

    svm = {name: (a.y_true, rng.integers(a.proba.shape[1], size=n)) for name, a in answers.items()}
    start = time.perf_counter()
    point_tables = tables.point_tables(answers, tuples, svm, tables.Thresholds([0.33, 0.25, 0.15, 0.0],
                                       [0.33, 0.25, 0.18], [0.3, 0.25]), 10, 1e-12)
    values = tables.flat_metrics(point_tables)
    timings["tables + metrics"] = time.perf_counter() - start

    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder) / "figures"
        start = time.perf_counter()
        latent = rng.normal(size=(n, 3))
        figures.latent_space(latent, rows["object"], np.asarray(["a", "b", "c"])[rng.integers(3, size=n)],
                             [[30, 45], [30, 135], [80, 0], [0, 90]], tmp / "latent.png")
        effects = pd.DataFrame(rng.normal(size=(n, 7)), columns=[f"effect_{i}" for i in range(7)])
        figures.effect_prototypes(effects, rows["effect"], tmp / "prototypes.png")
        figures.threshold_curves(answers, {q: 0.5 for q in queries.FULL_QUESTIONS}, np.linspace(0, 1, 51,
                                 endpoint=False), [0.33, 0.25, 0.15, 0.0], tmp / "curves.png")
        figures.confusion_matrices(point_tables, queries.FULL_QUESTIONS, tmp / "confusion.png")
        figures.effect_heatmap(effect_table(net, k, len(ACTIONS)), ACTIONS, tmp / "heatmap.png")
        timings["figures (5 PNG)"] = time.perf_counter() - start

        uri = f"sqlite:///{Path(folder) / 'mlflow.db'}"
        start = time.perf_counter()
        track.ensure_experiment("bench", uri, track.artifact_root(uri))
        timings["MLflow: create the store"] = time.perf_counter() - start
        start = time.perf_counter()
        mlflow_tables = {name: t.reset_index().set_axis([str(c) for c in t.reset_index().columns], axis=1)
                         for name, t in point_tables.items()}
        track.log_point("bench", "object_k~7/bottleneck~3", {f"p{i}": str(i) for i in range(120)}, values,
                        mlflow_tables, [(tmp, "figures")], uri=uri)
        timings["MLflow: log one point (params, metrics, tables, figures)"] = time.perf_counter() - start

    print(f"evaluation of one point, {n} test rows, K={k}, E={e}:")
    for step, seconds in timings.items():
        print(f"  {step:60s} {seconds:7.3f} s")


if __name__ == "__main__":
    main()
