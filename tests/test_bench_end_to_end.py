"""``benchmarks/bench_end_to_end.py --side-by-side`` on two stand-in trees: a run that fails
stops the other at once, its jobs with it, instead of being reported only after the other
tree's run (half an hour for the paper experiment) has ended."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "benchmarks"))
from bench_end_to_end import side_by_side  # noqa: E402

pytestmark = pytest.mark.slow  # two Snakemake starts, about 10 s


def _tree(root: Path, rule: str) -> Path:
    (root / "workflow").mkdir(parents=True)
    (root / "workflow" / "Snakefile").write_text(rule)
    return root


def _alive(pid: int) -> bool:
    stat = Path(f"/proc/{pid}/stat")
    return stat.exists() and stat.read_text().rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has ended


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
