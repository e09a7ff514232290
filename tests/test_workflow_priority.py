"""The jobs the plan job waits for go first when more are ready than run at once (priority 1)."""

from __future__ import annotations

import pytest

from dry_run import dry_run_jobs


def _first(*config: str) -> set[tuple[str, tuple]]:
    """(rule, wildcards but the root) of the jobs with a priority above 0."""
    return {(job.rule, tuple(sorted((k, v) for k, v in job.wildcards.items() if k != "root")))
            for job in dry_run_jobs(*config) if job.priority > 0}


@pytest.mark.slow
@pytest.mark.parametrize(("k", "b"), [(7, 3), (5, 2)])
def test_exactly_the_plan_jobs_inputs_go_first(k, b):
    config = ["experiment=smoke", f'overrides=["plan.object_k={k}","plan.bottleneck={b}"]']
    assert _first(*config) == {
        ("learn_effects", ()), ("learn_svm", ()), ("plan", ()),
        ("learn_autoencoder", (("bottleneck", str(b)),)),
        ("learn_point", (("bottleneck", str(b)), ("object_k", str(k)))),
    }
