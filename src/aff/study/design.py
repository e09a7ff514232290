"""A study's design: which runs (variant x learning seed) it is made of.

Light on purpose (the Snakefile imports it at parse time): it reads ``conf/study/<name>.yaml``
and checks it against ``aff.schema.Study``; nothing here computes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable

import yaml
from pydantic import ValidationError

from aff import config as aff_config
from aff.schema import Study

STUDY_DIR = aff_config.CONF_DIR / "study"


def load_study(name: str) -> Study:
    """The study ``conf/study/<name>.yaml``, checked; errors name the study, the key and the options."""
    path = STUDY_DIR / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in STUDY_DIR.glob("*.yaml"))
        raise aff_config.ConfigError("study", name, f"one of {known} (files conf/study/<name>.yaml)")
    data = yaml.safe_load(path.read_text()) or {}
    try:
        study = Study.model_validate(data)
    except ValidationError as exc:
        error = aff_config.schema_error(exc.errors(), model=Study)
        raise aff_config.ConfigError(f"study {name}: {error.key}", error.value, error.expected) from None
    if study.reference not in study.variants:
        raise aff_config.ConfigError(f"study {name}: reference", study.reference,
                                     f"one of its variants {sorted(study.variants)}")
    return study


def study_runs(experiment: str, name: str, overrides: Iterable[str] = ()) -> list[tuple[str, int, list[str]]]:
    """(variant, seed, Hydra overrides) of every run of study ``name`` on ``experiment``.

    A variant whose overrides do not compose (an unknown ablation, a bad key) is refused
    here, naming the variant."""
    study = load_study(name)
    runs = []
    for variant, extra in study.variants.items():
        for seed in study.seeds:
            run_overrides = [*overrides, *extra, f"learn_seed={seed}"]
            try:
                aff_config.validate(aff_config.composed(experiment, tuple(run_overrides)))
            except Exception as exc:
                raise aff_config.ConfigError(f"study {name}: variant {variant}", list(extra), f"overrides that "
                                             f"compose and validate ({exc})") from None
            runs.append((variant, seed, run_overrides))
    return runs


def study_dir(exp_dir: Path, name: str) -> Path:
    return Path(exp_dir) / "studies" / name
