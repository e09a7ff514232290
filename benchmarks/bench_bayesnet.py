"""Batched AffordanceNetwork inference against pgmpy VariableElimination, one query at a time.

Network: K=7 objects, 4 actions, E=5 effects, fitted (BDeu) on 38,000 random rows.
Queries: p(a,o|e), p(o|a,e), p(a|o,e), p(e|o,a) on 10,000 random evidence rows each.
pgmpy is timed on the first ``--pgmpy-rows`` rows of each query type (default 500) and
extrapolated linearly to 10,000; its answers are compared with ours on those rows.

    .venv/bin/python benchmarks/bench_bayesnet.py [--pgmpy-rows 500]
"""

import argparse
import time
import warnings

import numpy as np
import pandas as pd

from aff.learn.bayesnet import AffordanceNetwork

QUERIES = [(("action", "object"), ("effect",)), (("object",), ("action", "effect")),
           (("action",), ("object", "effect")), (("effect",), ("object", "action"))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rows", type=int, default=10_000)
    parser.add_argument("--pgmpy-rows", type=int, default=500)
    args = parser.parse_args()
    warnings.simplefilter("ignore", FutureWarning)
    from pgmpy.inference import VariableElimination

    rng = np.random.default_rng(0)
    n = 38_000
    net = AffordanceNetwork(object_k=7, effect_k=5).fit(pd.DataFrame(
        {"object": rng.integers(0, 7, n), "action": rng.integers(0, 4, n), "effect": rng.integers(0, 5, n)}))
    ve = VariableElimination(net.to_pgmpy())
    for target, ev_vars in QUERIES:
        evidence = {v: rng.integers(0, net.cardinality[v], args.rows) for v in ev_vars}
        start = time.perf_counter()
        ours = net.query(target, evidence)
        t_ours = time.perf_counter() - start

        m = min(args.pgmpy_rows, args.rows)
        start = time.perf_counter()
        theirs = []
        for i in range(m):
            f = ve.query(list(target), evidence={v: int(evidence[v][i]) for v in ev_vars}, show_progress=False)
            theirs.append(np.transpose(f.values, [f.variables.index(t) for t in target]))
        t_pgmpy = (time.perf_counter() - start) * args.rows / m
        diff = np.abs(np.stack(theirs) - ours[:m]).max()
        label = f"p({','.join(t[0] for t in target)}|{','.join(v[0] for v in ev_vars)})"
        print(f"{label:10s} ours {t_ours * 1e3:8.2f} ms for {args.rows} rows | pgmpy {t_pgmpy:7.2f} s "
              f"({t_pgmpy / args.rows * 1e3:.3f} ms/query, extrapolated from {m}) | ratio {t_pgmpy / t_ours:9.0f}x "
              f"| max |diff| {diff:.1e}")


if __name__ == "__main__":
    main()
