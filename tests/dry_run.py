"""The jobs of a Snakemake dry run of this workflow, as Snakemake prints them."""

from __future__ import annotations

import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class DryJob:
    rule: str
    threads: int
    resources: dict[str, str]
    wildcards: dict[str, str]
    priority: int


def dry_run_jobs(*config: str) -> list[DryJob]:
    """Every job of ``snakemake -n --config <config>`` in the repository."""
    done = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--config", *config], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    jobs = []
    for rule, block in re.findall(r"^(?:local)?rule (\w+):\n((?:    .*\n)*)", done.stdout, re.M):
        def field(name: str) -> str | None:
            found = re.search(rf"^    {name}: (.*)$", block, re.M)
            return found.group(1) if found else None

        # Snakemake shows threads only above 1, wildcards only where the rule has them, priority only above 0
        jobs.append(DryJob(rule, int(field("threads") or 1),
                           dict(item.split("=", 1) for item in field("resources").split(", ")),
                           dict(item.split("=", 1) for item in field("wildcards").split(", ")) if field("wildcards") else {},
                           int(field("priority") or 0)))
    return jobs
