"""A study's design: which runs (variant x learning seed) it is made of.

Light on purpose (the Snakefile imports it at parse time): it reads ``conf/study/<name>.yaml``
and checks it against ``aff.schema.Study``; nothing here computes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

import yaml
from pydantic import ValidationError

from aff import config as aff_config
from aff.config import override_key
from aff.paths import point_name
from aff.schema import Study
from aff.variants import FOLDER_KEYS, check_workflow_overrides, is_tracking

STUDY_DIR = aff_config.CONF_DIR / "study"
# A study run's label in its comparison: the variant's name where the study has one point,
# "<variant>@<point>" (``aff.paths.point_name``) where it has several; names cannot hold "@".
POINT_MARK = "@"


def member_label(variant: str, point: str | None) -> str:
    """The label of ``variant``'s runs at ``point`` (None: the study's only point)."""
    return variant if point is None else f"{variant}{POINT_MARK}{point}"


def member_points(variant: str, points: Sequence[Sequence[int]]) -> list[tuple[str, tuple[int, int]]]:
    """(label, (object_k, bottleneck)) of ``variant``'s runs at each of a study's ``points``."""
    several = len(points) > 1
    return [(member_label(variant, point_name(k, b) if several else None), (k, b)) for k, b in points]


def split_label(label: str) -> tuple[str, str | None]:
    """(variant, point or None) of a label made by :func:`member_label`."""
    variant, mark, point = label.partition(POINT_MARK)
    return variant, (point if mark else None)


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe loader, refusing a key given twice in one mapping: PyYAML keeps the last, so
    a variant named twice would silently be one variant."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(None, None, f"key {key!r} given twice", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


def load_study(name: str) -> Study:
    """The study ``conf/study/<name>.yaml``, checked; errors name the study, the key and the options."""
    path = STUDY_DIR / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in STUDY_DIR.glob("*.yaml"))
        raise aff_config.ConfigError("study", name, f"one of {known} (files conf/study/<name>.yaml)")
    try:
        with path.open() as stream:  # a stream, so that YAML's error names the file
            data = yaml.load(stream, Loader=_UniqueKeyLoader) or {}
    except yaml.YAMLError as exc:
        raise aff_config.ConfigError(f"study {name}", str(path), f"a YAML mapping of the study's keys ({exc})") from None
    try:
        study = Study.model_validate(data)
    except ValidationError as exc:
        error = aff_config.schema_error(exc.errors(), model=Study)
        raise aff_config.ConfigError(f"study {name}: {error.key}", error.value, error.expected) from None
    if study.reference not in study.variants:
        raise aff_config.ConfigError(f"study {name}: reference", study.reference,
                                     f"one of its variants {sorted(study.variants)}")
    for variant, extra in study.variants.items():
        try:
            check_workflow_overrides(extra)
        except ValueError as exc:
            raise aff_config.ConfigError(f"study {name}: variant {variant}", extra, str(exc)) from None
        # each run's learn_seed is the study's seed, given after the variant's overrides, so a
        # variant's own would be overwritten and the variant silently be another's run
        if any(override_key(o) == "learn_seed" for o in extra):
            raise aff_config.ConfigError(f"study {name}: variant {variant}", extra,
                                         f"no learn_seed: the study runs every variant with each of its seeds "
                                         f"{study.seeds}; expected the seeds in its seeds list")
        # every job is given the command line's experiment folder and tracking keys (the study's
        # MLflow run links every variant's point runs): a variant's own were silently ignored, or
        # its jobs wrote into the experiment's folder where Snakemake awaited another
        for kind, given in (("experiment folder keys", lambda o: override_key(o) in FOLDER_KEYS),
                            ("tracking keys", is_tracking)):
            if any(given(o) for o in extra):
                raise aff_config.ConfigError(f"study {name}: variant {variant}", extra,
                                             f"no {kind}: every variant of a study runs in the same experiment "
                                             "folder and logs where the whole study does; set them on the command "
                                             "line (--config overrides=[...])")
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
                cfg = aff_config.validate(aff_config.composed(experiment, tuple(run_overrides)))
            except Exception as exc:
                raise aff_config.ConfigError(f"study {name}: variant {variant}", list(extra), f"overrides that "
                                             f"compose and validate ({exc})") from None
            try:
                aff_config.check_points(cfg, study.points)
            except aff_config.ConfigError as exc:
                raise aff_config.ConfigError(f"study {name}: points", exc.value,
                                             f"{exc.expected} (variant {variant}, seed {seed})") from None
            runs.append((variant, seed, run_overrides))
    return runs


def check_distinct_members(name: str, members: Iterable[tuple[str, int, Path, Path | None]],
                           overrides: Sequence[str] = ()) -> None:
    """Refuse a study two of whose variants are the same runs: ``members`` are (label, seed,
    metrics.json, closed_loop.csv or None), the files its comparison reads. A variant whose
    overrides write a default another way (``perception.gaussian_sigma=1`` for 1.0) is the
    base run; its row in the comparison would be another variant's numbers under its name, as
    if its overrides had changed nothing. ``overrides`` are the command line's, which every
    variant has too (``overrides=[ablation=pca]`` makes the base run the pca variant's)."""
    read_by: dict[tuple, str] = {}
    for label, seed, *files in members:
        other = read_by.setdefault((seed, *files), label)
        if other != label:
            variant = split_label(label)[0]
            raise aff_config.ConfigError(
                f"study {name}: variant {variant}", list(load_study(name).variants[variant]),
                f"overrides that change what its runs learn or evaluate; these change nothing its comparison "
                f"reads, so its runs are those of variant {split_label(other)[0]!r} ({files[0]}, seed {seed})"
                + (f"; every variant has the command line's overrides {list(overrides)} too" if overrides else ""))


def study_dir(exp_dir: Path, name: str) -> Path:
    return Path(exp_dir) / "studies" / name
