"""An imported dataset through Snakemake as the README runs it: `snakemake -j2 --config
dataset=icub_hand_posture`, on a table in the set's shape; reruns, a variant, the HTML report,
MLflow, and a bad file refused at `snakemake -n`."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from synthetic_datasets import write_icub

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "workflow" / "Snakefile")]
pytestmark = pytest.mark.slow


def snakemake(work: Path, data: Path, *args: str, overrides: tuple[str, ...] = ()) -> subprocess.CompletedProcess:
    listed = ",".join(f'"{o}"' for o in (f"dataset.dir={data}", *overrides))
    env = {**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{work / 'mlflow.db'}", "MPLBACKEND": "Agg"}
    return subprocess.run([*SNAKEMAKE, "--directory", str(work), *args, "--config", "dataset=icub_hand_posture",
                           f"overrides=[{listed}]"], env=env, capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    work = tmp_path_factory.mktemp("dataset")
    data = write_icub(work / "data")
    done = snakemake(work, data, "-j2")
    assert done.returncode == 0, done.stderr[-4000:]
    return work, data


def test_the_run_writes_the_cross_validated_report(run):
    work, _ = run
    out = work / "results" / "icub_hand_posture"
    scores = pd.read_csv(out / "cv_scores.csv")
    joint = scores[scores.target == "all"]
    assert set(joint.question) == {"effect", "hand", "object", "action", "effect_from_action",
                                   "effect_from_descriptors"}
    assert set(joint.method) == {"bn_fixed", "bn_hill_climb", "bn_pc", "svm", "lookup", "majority"}
    assert (joint.folds == 5).all()
    assert set(scores[scores.target != "all"].target) == {"effect_x", "effect_y"}
    report = (out / "cv_report.md").read_text()
    assert "grouped 5-fold cross-validation" in report and "| effect |" in report
    assert len(list((out / "folds").glob("fold~*/metrics.json"))) == 5


def test_a_plain_rerun_has_nothing_to_do(run):
    work, data = run
    again = snakemake(work, data, "-n")
    assert again.returncode == 0 and "Nothing to be done" in again.stdout + again.stderr, again.stdout[-3000:]


def test_a_file_replaced_by_one_with_an_older_date_reruns_the_import(run):
    """Before, a table copied in by cp -p, tar x or rsync -a, older than trials.parquet, reran
    nothing, and the report went on citing the old file's sha256."""
    work, data = run
    effs = data / "all_effs.txt"
    original, stat = effs.read_bytes(), effs.stat()
    changed = original.replace(b",draw,", b",push,", 1)
    assert changed != original
    try:
        effs.write_bytes(changed)
        os.utime(effs, ns=(stat.st_atime_ns, stat.st_mtime_ns - 10**12))  # older than the import's output
        planned = snakemake(work, data, "-n")
        assert planned.returncode == 0, planned.stdout[-3000:]
        assert "rule import_dataset:" in planned.stdout, planned.stdout[-3000:]
    finally:  # the same bytes and date again, for the module's other tests
        effs.write_bytes(original)
        os.utime(effs, ns=(stat.st_atime_ns, stat.st_mtime_ns))


def test_a_variant_reruns_the_folds_only_and_keeps_the_base(run):
    work, data = run
    out = work / "results" / "icub_hand_posture"
    base = (out / "cv_report.md").read_bytes()
    planned = snakemake(work, data, "-n", overrides=("bn.estimator=mle",))
    assert "import_dataset" not in planned.stdout and "dataset_fold" in planned.stdout, planned.stdout[-3000:]
    variant = snakemake(work, data, "-j2", overrides=("bn.estimator=mle",))
    assert variant.returncode == 0, variant.stderr[-3000:]
    folder = out / "variants" / "bn.estimator=mle"
    assert (folder / "cv_report.md").read_text() != base.decode()
    assert not (folder / "trials.parquet").exists()  # the table is shared
    assert (out / "cv_report.md").read_bytes() == base

    from mlflow import MlflowClient

    client = MlflowClient(f"sqlite:///{work / 'mlflow.db'}")
    experiment = client.get_experiment_by_name("icub_hand_posture")
    runs = client.search_runs([experiment.experiment_id], "tags.`aff.role` = 'dataset'")
    assert sorted(r.data.tags["aff.variant"] for r in runs) == ["base", "bn.estimator=mle"]
    assert all("bn_hill_climb_effect_acc_mean" in r.data.metrics for r in runs)


def test_the_html_report_holds_the_dataset(run):
    work, data = run
    built = snakemake(work, data, "--report", str(work / "report.html"))
    assert built.returncode == 0, built.stderr[-3000:]
    html = (work / "report.html").read_text(errors="replace")
    assert "cv_accuracy.png" in html and "Accuracy over the folds" in html


def test_a_missing_column_is_refused_at_the_dry_run(tmp_path):
    data = write_icub(tmp_path / "data")
    effs = data / "all_effs.txt"
    effs.write_text(effs.read_text().replace("objectName", "object", 1))
    planned = snakemake(tmp_path, data, "-n")
    assert planned.returncode != 0
    expected = "all_effs.txt, column 'objectName': missing; dataset.descriptors[object].entity needs it"
    assert expected in planned.stdout + planned.stderr, planned.stdout[-3000:]
    assert not (tmp_path / "results").exists()
