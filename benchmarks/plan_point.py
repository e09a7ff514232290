"""The plan point that an analysis of the planner's models reads, from its command line.

    python benchmarks/<script>.py experiment=paper [key=value ...]

``experiment=<name>`` (default ``paper``, or the script's own) and Hydra overrides, as a stage's
app takes them; the outputs are those of the run they name (``aff.variants``), so an override
that changes the learning reads its variant's point.
"""

from __future__ import annotations

from aff import variants
from aff.config import compose, validate
from aff.paths import ExperimentPaths
from aff.plan.learned import LearnedPoint, load_plan_point


def from_argv(argv: list[str], default_experiment: str = "paper") -> tuple[object, ExperimentPaths, LearnedPoint]:
    """(the validated config, the run's paths, its plan point's learned models)."""
    experiment = next((a.split("=", 1)[1] for a in argv if a.startswith("experiment=")), default_experiment)
    overrides = [a for a in argv if not a.startswith("experiment=")]
    cfg = validate(compose(experiment, overrides))
    exp = ExperimentPaths.of_run(variants.resolve(experiment, overrides))
    return cfg, exp, load_plan_point(exp, cfg)
