"""Structure learning on one core: the factored network's nodes from a features file, then
each structure's search, CPT fit and test measures (the stage's work, without the files).

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_structure.py [results/paper/features.parquet]

The target (issue 12): a search over about 10 nodes on 42,000 rows in at most 60 s on one
core. Prints the node-table time, then per structure: search seconds, edges, parameters,
test log-likelihood per row and the three questions' accuracies. It runs under the stage's
``PYTHONHASHSEED`` (``aff.apps.run_with_fixed_hash_seed``): pgmpy's hill climbing breaks ties in
the order of sets of strings, so under another seed it may learn another graph than the stage.
"""

import argparse
import os
import time
import warnings

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")  # one core, before numpy and scikit-learn start their pools

from aff.apps import run_with_fixed_hash_seed  # noqa: E402
from aff.config import compose, to_container  # noqa: E402
from aff.learn.factored import factored_table  # noqa: E402
from aff.learn.inputs import read_features  # noqa: E402
from aff.learn.nodes import FACTORED_NODES, roles_of  # noqa: E402
from aff.learn.structure import evaluate  # noqa: E402


def main(path: str) -> None:
    warnings.simplefilter("ignore", FutureWarning)
    cfg = to_container(compose("paper"))
    bn = cfg["bn"]
    df = read_features(path)
    start = time.perf_counter()
    table, description = factored_table(df, bn["nodes"], cfg["cluster"])
    print(f"{path}: {len(df)} rows; node table of {len(FACTORED_NODES)} nodes in {time.perf_counter() - start:.1f} s")
    cardinality = {n: len(d["states"]) for n, d in description["nodes"].items()}
    for structure in bn["structures"]:
        start = time.perf_counter()
        _, m = evaluate(structure, table, roles_of(), cardinality, bn["search"], bn)
        total = time.perf_counter() - start
        print(f"{structure:10s} search {m['search_seconds']:6.1f} s (with fit and measures {total:5.1f} s) | "
              f"{m['n_edges']:2d} edges, {m['n_parameters']:6d} parameters | test log-likelihood "
              f"{m['test_log_likelihood']:.4f} nats/row | accuracy effect {m['accuracy.effect']:.3f}, "
              f"object {m['accuracy.object']:.3f}, action {m['accuracy.action']:.3f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("features", nargs="?", default="results/paper/features.parquet")
    features = parser.parse_args().features
    run_with_fixed_hash_seed(__file__)
    main(features)
