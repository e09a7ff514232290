"""The five SVM baselines at paper scale: SVC on a subsample (the default) against SVC on every row.

Data: a synthetic features table of 42,000 interactions (``tests/synthetic_features.py``, about
37,800 train / 4,200 test rows), or a real one with ``--features``; effect categories by the effects stage's K-means (K=5)
and object categories by K-means (K=7) on PCA(3) of the standardised initial features.
Both use the conf/svm defaults (rbf, C, gamma='scale'); "subsample" trains on
svm.max_train_rows rows, "all rows" on every train row; one core. Prints fit time
(prediction excluded) and test accuracy of each baseline for both, and the totals.

    .venv/bin/python benchmarks/bench_svm.py [--rows 42000] [--skip-all-rows]
    .venv/bin/python benchmarks/bench_svm.py --features results/paper/features.parquet
"""

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import pandas as pd  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from aff.config import compose  # noqa: E402
from aff.learn.categories import effect_model, kmeans, space_model  # noqa: E402
from aff.learn.inputs import effect_category_columns, object_columns, read_features, train_mask  # noqa: E402
from aff.learn.stages import svm_from_config  # noqa: E402
from aff.learn.svm import BASELINES, baseline_xy  # noqa: E402
from synthetic_features import synthetic_features  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rows", type=int, default=42_000)
    parser.add_argument("--skip-all-rows", action="store_true")
    parser.add_argument("--features", help="a real features.parquet instead of the synthetic table")
    args = parser.parse_args()
    svm_cfg = compose("paper").svm
    df = read_features(args.features) if args.features else synthetic_features(args.rows, seed=0)
    train = train_mask(df)
    X_eff = df[effect_category_columns()].to_numpy()
    effects = effect_model(5, 10, 300, 0).fit(X_eff[train]).predict(X_eff)
    space = space_model("pca", 3, 0).fit(df.loc[train, object_columns(df)].to_numpy())
    Z = space.transform(df[object_columns(df)].to_numpy())
    objects = kmeans(7, 10, 300, 0).fit(Z[train]).predict(Z)
    cats = pd.DataFrame({"interaction_id": df["interaction_id"], "effect_category": effects,
                         "object_category": objects})
    print(f"{int(train.sum())} train / {int((~train).sum())} test rows; svm config: "
          f"C={svm_cfg.C} gamma={svm_cfg.gamma} max_train_rows={svm_cfg.max_train_rows}")
    rows = {"subsample": svm_cfg.max_train_rows, "all rows": None}
    methods = ["subsample"] + ([] if args.skip_all_rows else ["all rows"])
    totals = dict.fromkeys(methods, 0.0)
    for name in BASELINES:
        X_tr, y_tr = baseline_xy(name, df[train], cats)
        X_te, y_te = baseline_xy(name, df[~train], cats)
        line = f"{name:28s}"
        for method in methods:
            model = svm_from_config({**svm_cfg, "max_train_rows": rows[method]})
            start = time.perf_counter()
            model.fit(X_tr, y_tr)
            elapsed = time.perf_counter() - start
            totals[method] += elapsed
            line += f" | {method}: fit {elapsed:6.1f} s acc {(model.predict(X_te) == y_te).mean():.4f}"
        print(line, flush=True)
    print("total fit time: " + ", ".join(f"{m} {t:.1f} s" for m, t in totals.items()))


if __name__ == "__main__":
    main()
