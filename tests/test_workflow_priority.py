"""The jobs the plan job waits for go first when more are ready than run at once (priority 1)."""

from __future__ import annotations

import pytest
import yaml

from dry_run import dry_run_jobs
from smoke_run import SLURM_PROFILE


def _chain(job) -> tuple:
    """A job's wildcards but the root: its shard or point, the same in every folder."""
    return tuple(sorted((k, v) for k, v in job.wildcards.items() if k != "root"))


def _first(*config: str) -> set[tuple[str, tuple]]:
    """(rule, wildcards but the root) of the jobs with a priority above 0."""
    return {(job.rule, _chain(job)) for job in dry_run_jobs(*config) if job.priority > 0}


@pytest.mark.slow
@pytest.mark.parametrize(("k", "b"), [(7, 3), (5, 2)])
def test_exactly_the_plan_jobs_inputs_go_first(k, b):
    config = ["experiment=smoke", f'overrides=["plan.object_k={k}","plan.bottleneck={b}"]']
    assert _first(*config) == {
        ("learn_effects", ()), ("learn_svm", ()), ("oracle", ()), ("plan", ()),
        ("learn_autoencoder", (("bottleneck", str(b)),)),
        ("learn_point", (("bottleneck", str(b)), ("object_k", str(k)))),
    }


def _nice(job) -> int:
    extra = job.resources["slurm_extra"]
    assert extra in ("--nice=0", "--nice=100"), job
    return int(extra.removeprefix("--nice="))


@pytest.mark.slow
def test_on_slurm_the_plan_jobs_inputs_and_their_group_jobs_go_first():
    """SLURM ignores ``priority:``; ``--nice`` orders its queue the same way. The members of each
    group job of the SLURM profile (its ``groups``: one shard's simulate and featurize, one
    point's learn_point and evaluate_point) ask for one nice, as Snakemake requires of a string
    resource: the plan's point is evaluated at nice 0 with it, every shard runs at 100."""
    k, b = 5, 2
    jobs = [job for job in dry_run_jobs("experiment=smoke", f'overrides=["plan.object_k={k}","plan.bottleneck={b}"]')
            if job.rule != "all"]
    point = (("bottleneck", str(b)), ("object_k", str(k)))
    assert {(job.rule, _chain(job)) for job in jobs if _nice(job) == 0} == {
        ("learn_effects", ()), ("learn_svm", ()), ("oracle", ()), ("plan", ()),
        ("learn_autoencoder", (("bottleneck", str(b)),)), ("learn_point", point), ("evaluate_point", point)}
    groups = dict(g.split("=") for g in yaml.safe_load((SLURM_PROFILE / "config.yaml").read_text())["groups"])
    nice_of_group_job: dict[tuple, set[int]] = {}
    for job in jobs:
        if job.rule in groups:
            nice_of_group_job.setdefault((groups[job.rule], _chain(job)), set()).add(_nice(job))
    assert {len(n) for n in nice_of_group_job.values()} == {1}
    assert {n for (group, _), (n,) in nice_of_group_job.items() if group == "shard"} == {100}
