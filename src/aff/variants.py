"""Variant folders: where each stage of a run with Hydra overrides writes.

A run is an experiment plus overrides (an ablation, a learning seed, any key). A stage
whose results do not depend on what the overrides change (``aff.config.depends_on``)
writes where the experiment's own run writes, so it is shared, never recomputed or
copied; every other stage writes below ``<exp>/variants/<name>/``, where ``<name>`` joins
the overrides that change that stage's results (in the spirit of Hydra's
``override_dirname``). So ``cluster.space=pca`` shares the shards, features, effects and
shared SVMs of the base run and gets its own sweep points, and a seed replicate of a pca
run shares nothing with the pca run it does not have to. The experiment's run, without
overrides, keeps the folders it always had.

Overrides that only say where or how to run (``hydra.*``, ``tracking`` and ``tracking.*`` (where
runs are logged), runtime keys such as ``sim.compression_level``, and the keys a job takes from its
output path such as ``ae.bottleneck``) name no variant. ``exp_name``, ``paths.results`` and ``dataset``
name another experiment folder rather than a variant, and ``dataset.dir`` where its data are read.
The workflow's own overrides (``--config overrides=[...]``, a study's variants) may not name
``experiment``, ``dataset``, ``hydra.*``, runtime keys or the keys a job takes from its path: no job would
see them (``check_workflow_overrides``). Where a key is given twice the last one wins, as in
Hydra (``effective``).

Every variant folder holds ``variant.yaml`` with the overrides it was made for; a folder
whose record disagrees with its name is refused before anything is written into it.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

from aff import config as aff_config
from aff.config import override_key
from aff.schema import present_keys, runtime_keys

VARIANTS_DIR = "variants"
RECORD = "variant.yaml"
BASE = "base"  # the variant name of the experiment's own run
# keys that pick the experiment folder itself (or where its data are read), not a variant within it;
# dataset=<name> is conf/dataset/<name>.yaml, whose exp_name is the folder
FOLDER_KEYS = ("exp_name", "paths.results", "dataset", "dataset.dir")
_UNSAFE = re.compile(r"[^A-Za-z0-9_.=,+~\-\[\]]")


# what the workflow takes from its own --config, never from the Hydra overrides: the experiment
# file and the dataset pick the targets and the folders before any override is read
_WORKFLOW_KEYS = {"experiment": "--config experiment=<name>", "dataset": "--config dataset=<name>"}


class VariantError(ValueError):
    """A variant folder that cannot be used as asked; names the folder and what disagrees."""


def effective(overrides: Iterable[str]) -> list[str]:
    """The overrides as Hydra applies them, in one order and one spelling: where a key is given
    twice the last one wins, as in Hydra; each value is written one way (:func:`canonical`); then
    sorted, since the order of distinct keys changes nothing. The same overrides typed in another
    order or spelling must make the same jobs, folders and rerun triggers."""
    last = {override_key(o): canonical(o) for o in overrides}
    return sorted(last.values())


# Hydra's override prefixes (change, +add, ++force-add) by the type its parser gives them
_PREFIX = {"CHANGE": "", "ADD": "+", "FORCE_ADD": "++"}


def canonical(override: str) -> str:
    """``override`` with its value written one way, so that ``plan.threshold=0.20`` and ``=2e-1``
    are ``plan.threshold=0.2``, ``sim.camera.far=4.0`` is ``=4`` (the schema makes either the
    number 4.0), ``[ a, b ]`` is ``[a,b]``, ``++plan.episodes=10`` is ``plan.episodes=10`` and
    ``ablation=[pca,no_shape]`` is ``ablation=[no_shape,pca]`` where their order changes nothing
    (``aff.config.ablations_commute``).
    The value is Hydra's parse of the text; where the text written back would not parse to the
    same value (a string that reads as a number, a sweep, a package, a deletion, text Hydra
    cannot parse), the override is kept as typed."""
    from hydra.errors import HydraException

    try:
        parsed = _parser().parse_override(override)
    except HydraException:
        return override  # the composition names what is wrong with it
    prefix = _PREFIX.get(parsed.type.name)
    if prefix is None or parsed.package is not None or parsed.is_sweep_override():
        return override
    if prefix == "++" and parsed.key_or_group in present_keys():
        prefix = ""  # force-adding a key that every composition holds sets it, as its plain override does
    value = parsed.value()
    if parsed.key_or_group == "ablation" and isinstance(value, list) and aff_config.ablations_commute(value):
        value = sorted(value)  # [pca,no_shape] composes what [no_shape,pca] does
    text = _written(value)
    if text is None:
        return override
    written = f"{prefix}{parsed.key_or_group}={text}"
    try:
        reparsed = _parser().parse_override(written)
    except HydraException:
        return override
    return written if not reparsed.is_sweep_override() and _same(reparsed.value(), value) else override


@functools.lru_cache(maxsize=1)
def _parser():
    from hydra.core.override_parser.overrides_parser import OverridesParser

    return OverridesParser.create()


def _written(value: Any) -> str | None:
    """A parsed override value as Hydra's override grammar writes it; None for a dict (kept as typed)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))  # a whole number: 4 for 4.0, as an int key or a float key reads it alike
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return value
    if isinstance(value, list):
        items = [_written(v) for v in value]
        return None if None in items else f"[{','.join(items)}]"
    return None


def _same(a: Any, b: Any) -> bool:
    """Equal values of the same kind: a number is not a bool or a string, 4 is 4.0."""
    def kind(v: Any) -> str:
        return "bool" if isinstance(v, bool) else "number" if isinstance(v, (int, float)) else type(v).__name__

    if kind(a) != kind(b):
        return False
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


def _wildcard_keys() -> set[str]:
    return {k for stage in aff_config.STAGES.values() for k in stage["wildcards"]}


def check_workflow_overrides(overrides: Iterable[str]) -> None:
    """Refuse the overrides that would reach no job of the workflow: what it takes from its own
    ``--config`` (``_WORKFLOW_KEYS``), the keys each job takes from its output path, Hydra's own
    keys, and runtime keys, which on a job's command line would enter its rerun trigger."""
    wildcards = _wildcard_keys()
    runtime = set(runtime_keys()) - wildcards
    for o in overrides:
        key = override_key(o)
        if key in _WORKFLOW_KEYS:
            where = _WORKFLOW_KEYS[key]
            raise ValueError(f"override {o!r}: the workflow takes {key} from {where}, not from overrides; "
                             f"expected {where.replace('<name>', o.split('=', 1)[-1])}")
        if key in wildcards:
            raise ValueError(f"override {o!r}: each job takes {key} from its output path, so no job would see it; "
                             "expected a change of the list the jobs come from (sim.n_shards, sweep.object_k, "
                             "sweep.bottleneck, bn.structures, dataset.folds)")
        if key.startswith("hydra."):
            raise ValueError(f"override {o!r}: the workflow gives each job its Hydra settings (hydra.run.dir) "
                             "itself, so no job would see it; expected it on a stage's own command line "
                             "(python -m aff.apps.<stage> ...)")
        if key in runtime:
            raise ValueError(f"override {o!r}: {key} is a runtime key (how a job runs, not what it writes), and "
                             "an override reaches a job only through its rerun trigger; expected it in the "
                             "experiment's file, conf/experiment/<name>.yaml, where it reruns nothing")


def split_overrides(overrides: Iterable[str]) -> tuple[list[str], list[str]]:
    """(overrides that make a variant, the others: experiment folder, runtime, wildcards, hydra)."""
    ignored = set(runtime_keys()) | _wildcard_keys()
    variant, other = [], []
    for o in effective(overrides):
        key = override_key(o)
        is_other = (key in ignored or key.startswith("hydra.") or is_tracking(o) or key in FOLDER_KEYS
                    or key == "experiment")
        (other if is_other else variant).append(o)
    return variant, other


def is_tracking(override: str) -> bool:
    """An override of where runs are logged: the ``tracking`` group's option (``tracking=server``)
    or one of its keys."""
    key = override_key(override)
    return key == "tracking" or key.startswith("tracking.")


def tracking_overrides(overrides: Iterable[str]) -> list[str]:
    """The overrides that say where runs are logged, less runtime keys such as
    ``tracking.ui_port``: they name no folder, yet a job that logs must be given them."""
    runtime = set(runtime_keys())
    return [o for o in effective(overrides) if is_tracking(o) and override_key(o) not in runtime]


def folder_overrides(overrides: Iterable[str]) -> list[str]:
    """The overrides that pick the experiment folder itself (``exp_name``, ``paths.results``,
    ``dataset``) or where its data are read (``dataset.dir``)."""
    return [o for o in effective(overrides) if override_key(o) in FOLDER_KEYS]


def folder_name(overrides: Iterable[str]) -> str:
    """The variant folder of ``overrides``: sorted, joined by commas, unsafe characters as ``_``."""
    name = ",".join(sorted(overrides))
    return _UNSAFE.sub("_", name) or BASE


@dataclass(frozen=True)
class Run:
    """Where each stage of one run (experiment + overrides) writes."""

    experiment: str
    overrides: tuple[str, ...]            # the variant's own overrides (split_overrides)
    exp_dir: Path
    stage_overrides: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # stage -> what names its folder

    @property
    def name(self) -> str:
        """The variant's name: its folder name, ``base`` for the experiment's own run."""
        return folder_name(self.overrides) if self.overrides else BASE

    def root(self, stage: str) -> Path:
        """The folder below which ``stage`` writes (``<exp>`` or ``<exp>/variants/<name>``)."""
        overrides = self.stage_overrides.get(stage, ())
        return self.exp_dir / VARIANTS_DIR / folder_name(overrides) if overrides else self.exp_dir

    def is_variant(self, stage: str) -> bool:
        return bool(self.stage_overrides.get(stage))


def resolve(experiment: str, overrides: Iterable[str]) -> Run:
    """The run of ``experiment`` with ``overrides``: which overrides change each stage's results.

    An override counts for a stage when leaving it out changes a key the stage's results
    depend on, or leaves no valid configuration (``+dataset.nodes.x.k=3`` beside
    ``dataset.nodes.x.method=kmeans``); if the overrides interact so that the ones that count
    alone do not give the same keys, the stage keeps them all.
    """
    compose = aff_config.composed
    variant, other = split_overrides(overrides)
    folder_keys = tuple(folder_overrides(other))
    cfg = compose(experiment, (*folder_keys, *variant))
    base = compose(experiment, folder_keys)
    exp_dir = Path(cfg.paths.results) / cfg.exp_name
    stage_overrides: dict[str, tuple[str, ...]] = {}

    def covered_with(some: Iterable[str], keys) -> dict | None:
        """The stage's keys under only ``some`` of the overrides; None where those alone are no
        valid configuration, by the schema or a rule across keys (a job given only ``some`` would
        fail its own validation: ``sim.actions`` without ``lift`` needs ``plan.goals`` without
        ``lifted``, so the simulation's jobs are given both)."""
        try:
            return aff_config.covered(aff_config.validate(compose(experiment, (*folder_keys, *some))), keys)
        except aff_config.ConfigError:
            return None

    for stage in aff_config.run_stages(cfg):
        keys = aff_config.depends_on(stage)
        wanted = aff_config.covered(cfg, keys)
        if wanted == aff_config.covered(base, keys):
            continue
        counts = tuple(o for o in variant if covered_with([x for x in variant if x != o], keys) != wanted)
        if covered_with(counts, keys) != wanted:
            counts = tuple(variant)
        stage_overrides[stage] = counts
    return Run(experiment, tuple(variant), exp_dir, stage_overrides)


def check_record(root: Path, overrides: Iterable[str]) -> None:
    """Refuse a variant folder whose ``variant.yaml`` names other overrides than ``overrides``."""
    import yaml

    path = Path(root) / RECORD
    if path.is_file():
        recorded = (yaml.safe_load(path.read_text()) or {}).get("overrides")
        if sorted(recorded or []) != sorted(overrides):
            raise VariantError(f"{root}: variant.yaml records the overrides {recorded}, but this run's "
                               f"overrides for it are {sorted(overrides)}; the folder belongs to another "
                               "variant (move it away, or give this run another exp_name); nothing was written")


def claim(root: Path, overrides: Iterable[str]) -> None:
    """Check the folder's record (:func:`check_record`) and write it if missing."""
    import yaml

    from aff.data.atomic import write_text

    overrides = sorted(overrides)
    check_record(root, overrides)
    path = Path(root) / RECORD
    if not path.is_file():
        write_text(yaml.safe_dump({"overrides": overrides}), path)
