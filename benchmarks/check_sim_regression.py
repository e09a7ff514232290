"""Does the simulator still measure what it measured? New shards against a reference run's.

Simulates shards of the reference run with this tree's simulator (the same experiment,
seed and shard indices: the same objects, placements, actions and camera noise), then
featurizes the reference shards and the new ones with the same perception code, assigns
every effect to the reference run's effect K-means (``<reference>/effects/``), and
compares, cell by cell:

* the distribution of effect categories per (object type, action), as in the report's
  "Effect categories per (object type, action)" table: at most 2 points apart;
* the mean displacement (ground truth, object centre, 3-d) per (object type, action) of
  the objects that stay on the table: at most 5 mm apart (an object that falls travels
  about 0.6 m, so it would swamp the mean; falls are the next item);
* the share of objects out of view after the action (the camera no longer sees the
  object) per object type: at most 2 points apart.

It prints the tables of differences (new - reference) and exits with status 1 beyond a
tolerance. Rolling objects amplify a solver's last-bit differences into centimetres, so
beside the displacements it prints the standard error of the paired per-interaction
difference: how far apart two runs of equal meaning fall by chance. The paper run's shards hold 1,000 interactions each, so 12 shards put about
430 interactions in each (object type, action) cell.

    .venv/bin/python benchmarks/check_sim_regression.py /work/main/results/paper \
        [--shards 12] [--jobs 2] [--work /tmp/aff-sim-regression]
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from aff.config import compose, stage_hash
from aff.data.shards import META_CONFIG_HASH
from aff.learn.categories import labels, load_model
from aff.learn.inputs import effect_category_columns, effect_view, vanished
from aff.paths import EFFECT_MODEL

CATEGORY_POINTS = 2.0
DISPLACEMENT_MM = 5.0
OUT_OF_VIEW_POINTS = 2.0


def _simulate(args) -> Path:
    from aff.sim.dataset import simulate_shard

    cfg, shard, out = args
    return simulate_shard(cfg, shard, out)


def featurize(cfg, shard_paths: list[Path], out: Path) -> pd.DataFrame:
    from aff.perception.featurize_shards import featurize_shards
    from aff.perception.params import PerceptionParams

    params = PerceptionParams.from_config(cfg.perception)
    featurize_shards(shard_paths, out, params, float(cfg.perception.test_fraction), int(cfg.seed))
    return pd.read_parquet(out)


def displacement_mm(df: pd.DataFrame) -> pd.Series:
    before = df[[f"pose_before_{a}" for a in "xyz"]].to_numpy()
    after = df[[f"pose_after_{a}" for a in "xyz"]].to_numpy()
    return pd.Series(np.linalg.norm(after - before, axis=1) * 1000, index=df.index)


def on_table(df: pd.DataFrame, table_thickness: float) -> pd.Series:
    return df["pose_after_z"] > -table_thickness


def paired_standard_error(old: pd.DataFrame, new: pd.DataFrame, table_thickness: float) -> pd.DataFrame:
    """Standard error of the mean per-interaction displacement difference, per (object type,
    action), over the interactions that stay on the table in both runs."""
    keys = ["interaction_id", "object_type", "action"]
    both = old[keys].assign(old=displacement_mm(old), kept=on_table(old, table_thickness)).merge(
        new[["interaction_id"]].assign(new=displacement_mm(new), kept_new=on_table(new, table_thickness)),
        on="interaction_id")
    both = both[both.kept & both.kept_new]
    return (both.new - both.old).groupby([both.object_type, both.action]).sem().unstack()


def summarise(df: pd.DataFrame, effect_model, vanished_effect: str, table_thickness: float) -> dict[str, pd.DataFrame]:
    X = effect_view(df, vanished_effect)[effect_category_columns()].to_numpy(dtype=np.float64)
    df = df.assign(effect_category=labels(effect_model, X), out_of_view=vanished(df))
    cell = ["object_type", "action"]
    categories = pd.crosstab([df.object_type, df.action], df.effect_category, normalize="index") * 100
    df["displacement_mm"] = displacement_mm(df)
    displacement = df[on_table(df, table_thickness)].groupby(cell)["displacement_mm"].mean().unstack()
    out_of_view = df.groupby("object_type")["out_of_view"].mean().to_frame("out of view %") * 100
    return {"categories": categories, "displacement": displacement, "out_of_view": out_of_view}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference", type=Path, help="a results/<experiment> folder (shards/, effects/)")
    ap.add_argument("--experiment", default="paper")
    ap.add_argument("--shards", type=int, default=12, help="how many of its shards (0, 1, ...)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", type=Path, default=Path("/tmp/aff-sim-regression"))
    a = ap.parse_args()
    cfg = compose(a.experiment)
    old_shards = [a.reference / "shards" / f"{i}.parquet" for i in range(a.shards)]
    missing = [p for p in old_shards if not p.exists()]
    if missing:
        raise SystemExit(f"{missing[0]}: no such reference shard ({len(missing)} of {a.shards} missing)")
    old_hash = pq.read_schema(old_shards[0]).metadata[META_CONFIG_HASH].decode()
    if old_hash != stage_hash(cfg, "simulate"):
        print(f"note: the reference shards' simulate config hash {old_hash} is not this tree's "
              f"{stage_hash(cfg, 'simulate')}: a simulate key or its default changed", file=sys.stderr)
    new_dir = a.work / "shards"
    new_dir.mkdir(parents=True, exist_ok=True)
    todo = [i for i in range(a.shards) if not (new_dir / f"{i}.parquet").exists()]
    with ProcessPoolExecutor(a.jobs) as pool:
        list(pool.map(_simulate, [(cfg, i, new_dir) for i in todo]))
    new_shards = [new_dir / f"{i}.parquet" for i in range(a.shards)]
    effect_model = load_model(a.reference / "effects" / EFFECT_MODEL)
    thickness = float(cfg.sim.table.thickness)
    frames = {name: featurize(cfg, shards, a.work / f"features_{name}.parquet")
              for name, shards in (("reference", old_shards), ("new", new_shards))}
    runs = {name: summarise(df, effect_model, cfg.inputs.vanished_effect, thickness) for name, df in frames.items()}
    failed = False
    for key, what, unit, tol in (("categories", "effect category share per (object type, action)", "points",
                                  CATEGORY_POINTS),
                                 ("displacement", "mean displacement of objects that stay on the table", "mm",
                                  DISPLACEMENT_MM),
                                 ("out_of_view", "share of objects out of view after the action", "points",
                                  OUT_OF_VIEW_POINTS)):
        old, new = runs["reference"][key], runs["new"][key]
        delta = new.reindex_like(old).fillna(0.0) - old.fillna(0.0)
        worst = float(np.nanmax(np.abs(delta.to_numpy())))
        verdict = "ok" if worst <= tol else "FAILED"
        failed |= worst > tol
        print(f"\n## {what}: new - reference ({unit}); largest |delta| {worst:.2f} (tolerance {tol}): {verdict}\n")
        print(delta.round(2).to_string())
        if key == "displacement":
            print("\nstandard error of the paired difference (mm):\n")
            print(paired_standard_error(frames["reference"], frames["new"], thickness).round(2).to_string())
    n = sum(pq.read_metadata(p).num_rows for p in new_shards)
    print(f"\n{a.shards} shards, {n} interactions per run: {'FAILED' if failed else 'passed'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
