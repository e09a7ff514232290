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
from aff.variants import FOLDER_KEYS, VARIANTS_DIR, check_workflow_overrides, folder_name, is_tracking, split_overrides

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

    A variant whose overrides do not compose (an unknown ablation, a bad key), set a key the
    command line's ``overrides`` set too, or make runs another variant or seed makes
    (:func:`_check_distinct`) is refused here, naming the variant."""
    study = load_study(name)
    given = {override_key(o) for o in overrides}
    runs, made_by = [], {}
    for variant, extra in study.variants.items():
        # every variant is given the command line's overrides first, so a key in both takes the
        # variant's value alone: overrides=[ablation=pca] would be lost in the no_shape variant
        clash = [o for o in extra if override_key(o) in given]
        if clash:
            raise aff_config.ConfigError(f"study {name}: variant {variant}", list(extra),
                                         f"no key that the command line's overrides {list(overrides)} set too: the "
                                         f"variant's {clash} would replace them, as the last value of a key does in "
                                         "Hydra; expected such a key in the study's variants (ablation=[pca,no_shape] "
                                         "combines two ablations)")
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
            _check_distinct(name, study, variant, seed, cfg, made_by, overrides)
            runs.append((variant, seed, run_overrides))
    return runs


def _check_distinct(name: str, study: Study, variant: str, seed: int, cfg, made_by: dict,
                    overrides: Sequence[str]) -> None:
    """Refuse a run whose configuration, as far as what its comparison reads depends on it
    (``aff.config.provenance``'s hash for evaluate_point, and for plan when the study plans), is that of
    a run already in ``made_by``: its row would be another's numbers under its name, as if its
    overrides had changed nothing. Such a variant writes a default another way
    (``perception.gaussian_sigma=1`` for 1.0), says what another says in other keys
    (``cluster.space=pca`` beside ``ablation=pca``), or meets an override of the command line's,
    which every variant has too; a variant that pins every seed ``learn_seed`` feeds
    (``cluster.seed``, ``ae.seed``, ``svm.seed``) makes one run of all its seeds."""
    identity = tuple(aff_config.provenance(cfg, stage)["config_hash"]
                     for stage in ("evaluate_point", *(("plan",) if study.plan else ())))
    other_variant, other_seed = made_by.setdefault(identity, (variant, seed))
    if (other_variant, other_seed) == (variant, seed):
        return
    extra = list(study.variants[variant])
    if other_variant == variant:
        raise aff_config.ConfigError(f"study {name}: variant {variant}", extra,
                                     f"overrides that leave its seeds apart; with these, its seeds {other_seed} and "
                                     f"{seed} are one run (the seed reaches learning as learn_seed, through keys such "
                                     "as cluster.seed, ae.seed and svm.seed)")
    raise aff_config.ConfigError(
        f"study {name}: variant {variant}", extra,
        f"overrides that change what its runs learn or evaluate; these change nothing its comparison reads, so its "
        f"runs are those of variant {other_variant!r} (seed {seed}"
        + (f" is its seed {other_seed}" if other_seed != seed else "") + ")"
        + (f"; every variant has the command line's overrides {list(overrides)} too" if overrides else ""))


def study_dir(exp_dir: Path, name: str, overrides: Iterable[str] = ()) -> Path:
    """Where study ``name`` writes its comparison: ``<exp>/studies/<name>``, or with command-line
    ``overrides`` below their variant folder, ``<exp>/variants/<overrides>/studies/<name>``, so
    that a study run with other overrides never overwrites it. A command line's ``learn_seed``
    names nothing: the study's seeds replace it."""
    variant = [o for o in split_overrides(overrides)[0] if override_key(o) != "learn_seed"]
    root = Path(exp_dir) / VARIANTS_DIR / folder_name(variant) if variant else Path(exp_dir)
    return root / "studies" / name
