"""The SLURM workflow profile and what every rule asks a cluster for (no SLURM needed)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from dry_run import dry_run_jobs

ROOT = Path(__file__).resolve().parents[1]
PROFILES = ROOT / "workflow" / "profiles"


def _profile(name: str) -> dict:
    return yaml.safe_load((PROFILES / name / "config.yaml").read_text())


def test_slurm_profile_keeps_every_setting_of_the_default_profile():
    """Snakemake reads one workflow profile: the SLURM one replaces the default, so it must
    repeat its settings (all but the number of jobs at once)."""
    default, slurm = _profile("default"), _profile("slurm")
    assert {k: v for k, v in default.items() if k != "jobs"} == {k: slurm.get(k) for k in default if k != "jobs"}


def test_slurm_profile_never_asks_sacct():
    """Without accounting, sacct never answers and the workflow hangs (../shared/SCALE-OUT.md)."""
    slurm = _profile("slurm")
    assert slurm["executor"] == "slurm" and slurm["slurm-status-command"] == "squeue"


@pytest.mark.slow
def test_every_rule_declares_memory_runtime_and_cpus_equal_to_its_threads(tmp_path):
    from synthetic_datasets import write_icub

    data = write_icub(tmp_path / "icub")
    jobs = (dry_run_jobs("experiment=smoke") + dry_run_jobs("experiment=smoke", "study=smoke")
            + dry_run_jobs("dataset=icub_hand_posture", f'overrides=["dataset.dir={data}"]'))
    rules = {m for f in (ROOT / "workflow" / "rules").glob("*.smk")
             for m in re.findall(r"^rule (\w+):", f.read_text(), re.M)}
    assert {job.rule for job in jobs} == rules | {"all"}  # every rule of the workflow was seen
    for job in jobs:
        if job.rule == "all":  # runs nothing
            continue
        assert int(job.resources["mem_mb"]) > 0 and int(job.resources["runtime"]) >= 10, job
        assert int(job.resources["cpus_per_task"]) == job.threads, job
