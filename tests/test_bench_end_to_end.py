"""``benchmarks/bench_end_to_end.py``: the ratio on the stages both trees ran, and, on two
stand-in trees, that under ``--side-by-side`` a run that fails stops the other at once, its jobs
with it, instead of being reported only after the other tree's run (half an hour for the paper
experiment) has ended."""

import sys
from pathlib import Path

import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "benchmarks"))
from bench_end_to_end import shared_stages, side_by_side  # noqa: E402


def test_the_shared_stages_ratio_leaves_out_the_stages_one_tree_alone_ran():
    old = {"stages_s": pd.Series({"simulate": 100.0, "plan": 50.0, "featurize": 10.0})}
    new = {"stages_s": pd.Series({"simulate": 60.0, "oracle": 30.0, "plan": 40.0, "featurize": 20.0})}
    assert shared_stages(old, new) == ("on the stages both trees ran: jobs 0.750 "  # 120 of 160 s
                                       "(only the new tree ran: oracle; only the old: none)")


def _tree(root: Path, rule: str) -> Path:
    (root / "workflow").mkdir(parents=True)
    (root / "workflow" / "Snakefile").write_text(rule)
    return root


def _alive(pid: int) -> bool:
    stat = Path(f"/proc/{pid}/stat")
    return stat.exists() and stat.read_text().rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has ended


@pytest.mark.slow  # two Snakemake starts, about 10 s
def test_a_failed_run_stops_the_other_tree_and_its_jobs(tmp_path):
    scratch = tmp_path / "scratch"
    running = scratch / "side-old" / "sleep.pid"
    # the old tree's job runs a minute; the new tree's fails once that job is under way
    old = _tree(tmp_path / "old", 'rule slow:\n    output: "slow.done"\n'
                                  '    shell: "sleep 60 & echo $! > sleep.pid; wait; touch {output}"\n')
    new = _tree(tmp_path / "new", f'rule fails:\n    output: "never"\n'
                                  f'    shell: "while [ ! -s {running} ]; do sleep 0.1; done; '
                                  f'echo the new tree broke >&2; exit 3"\n')
    with pytest.raises(SystemExit, match="the new tree's run failed") as failed:
        side_by_side({"old": old, "new": new}, scratch, "paper", poll_s=0.2)
    assert "the new tree broke" in str(failed.value)  # Snakemake's stderr, kept in side-new.stderr
    assert not _alive(int(running.read_text()))
    assert not (scratch / "side-old" / "slow.done").exists()
