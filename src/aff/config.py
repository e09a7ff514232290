"""Composing and checking the Hydra configuration, and what each stage's results depend on.

The schema (``aff.schema``) is the one place where a key is declared. Importing this module
registers the schema's defaults as Hydra's config groups, so ``compose`` and every stage's
Hydra app see the same tree. The Snakefile composes the configuration once and checks it
(``validate``) before any job starts, so a bad key or value fails at ``snakemake -n``.

``STAGES`` says which keys each stage reads; ``stage_hash`` hashes exactly those (less
the ``runtime`` keys), which is the rerun trigger of the stage's Snakemake rule and what a
stage records beside its outputs.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path
from typing import Annotated, Any, Callable, Iterable, Mapping, Sequence, get_args, get_origin

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf
from pydantic import ValidationError

from aff import schema
from aff.data.features import feature_names
from aff.learn.nodes import FACTORED_NODES
from aff.paths import structure_stage
from aff.perception.split import n_test_rows
from aff.plan.actions import MATCHING_ACTION

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"

# The keys of the network's parameter estimate (the paper's network and the factored one's
# CPTs); the rest of ``bn`` is the factored network's and no rerun trigger of the sweep.
NETWORK_KEYS = ("bn.estimator", "bn.prior_type", "bn.equivalent_sample_size", "bn.pseudo_count")
# The keys of a dataset's contract that say where its table is and what its columns are (the
# nodes' states, which each fold learns, are ``dataset.nodes``; the fold a job tests, ``dataset.fold``).
DATASET_TABLE_KEYS = ("dataset.dir", "dataset.trials", "dataset.group", "dataset.action", "dataset.descriptors",
                      "dataset.effects", "dataset.folds")

# The split is assigned over every row (aff.perception.split), by the gather of the shards'
# features; featurizing a range image (a shard's, or the closed loop's in the oracle and the
# planner) reads the rest of perception. So a test_fraction change reruns the gather and what
# learns from the features, any other perception key every shard's featurize job.
SPLIT_KEYS = ("perception.test_fraction",)
FEATURIZER_KEYS = tuple(key for key in (f"perception.{name}" for name in schema.Perception.model_fields)
                        if key not in SPLIT_KEYS)

# What one simulated scene depends on: all of sim but the data set's size (the closed loop's
# scenes have seeds of their own, aff.plan.scenes). A shard depends on its length too, but not on
# how many shards there are: shard i is the same data at every sim.n_shards, which only the gather
# reads, so more shards simulate only the new ones.
SCENE_KEYS = tuple(f"sim.{name}" for name in schema.Sim.model_fields if name not in ("n_shards", "interactions_per_shard"))
SHARD_KEYS = (*SCENE_KEYS, "sim.interactions_per_shard")

# What one structure's job reads of bn.search: every structure honours the knowledge (the white
# list, the black list and the order), and a search reads its own settings alone. So each
# structure is a stage of its own, ``learn_structure/<name>`` of the rule learn_structure: a
# change of the hill climber's score reruns hill_climb alone, and a variant of it learns
# hill_climb in its own folder and shares the fixed graph and pc with the experiment's run.
_KNOWLEDGE_KEYS = ("bn.search.white_list", "bn.search.black_list", "bn.search.order")
STRUCTURE_SEARCH_KEYS = {
    "fixed": _KNOWLEDGE_KEYS,
    "hill_climb": ("bn.search.score", "bn.search.max_indegree", *_KNOWLEDGE_KEYS),
    "pc": ("bn.search.significance", "bn.search.max_cond_vars", *_KNOWLEDGE_KEYS),
}


def rule_of(stage: str) -> str:
    """The rule, and app (``aff.apps.<rule>``), whose jobs ``stage`` names: ``learn_structure``
    for a structure's stage, else the stage itself."""
    return stage.split("/", 1)[0]


def job_stage(rule: str, cfg: DictConfig) -> str:
    """The stage of a job of ``rule`` run with ``cfg``: its structure's stage for learn_structure."""
    return structure_stage(cfg.bn.structure) if rule == "learn_structure" else rule


# Keys each stage reads from the configuration (a section or a dotted key; ``*`` stands for
# every entry of a mapping, as in ``dataset.nodes.*.method``). ``wildcards``
# are keys a Snakemake job gets from its output path instead (e.g. ``ae.bottleneck``): a
# change of their default must not rerun every job, so the rerun trigger leaves them out.
# ``upstream`` names the stages whose outputs a stage reads, so the keys its results
# depend on are its own reads and those of its upstream stages.
STAGES: dict[str, dict[str, tuple[str, ...]]] = {
    "simulate": {"reads": ("seed", *SHARD_KEYS), "wildcards": ("sim.shard",), "upstream": ()},
    "scene_figure": {"reads": ("seed", *SCENE_KEYS), "wildcards": (), "upstream": ()},
    "featurize": {"reads": FEATURIZER_KEYS, "wildcards": ("sim.shard",), "upstream": ("simulate",)},
    "gather_features": {"reads": ("seed", "sim.n_shards", *SPLIT_KEYS), "wildcards": (), "upstream": ("featurize",)},
    "feature_figures": {"reads": (), "wildcards": (), "upstream": ("gather_features",)},
    "learn_effects": {"reads": ("inputs.vanished_effect", "cluster.effect_k", "cluster.n_init", "cluster.max_iter",
                                "cluster.seed"),
                      "wildcards": (), "upstream": ("gather_features",)},
    "learn_autoencoder": {"reads": ("inputs.object_set", "ae"), "wildcards": ("ae.bottleneck",),
                          "upstream": ("gather_features",)},
    "learn_svm": {"reads": ("inputs", "svm"), "wildcards": (), "upstream": ("gather_features", "learn_effects")},
    "learn_point": {"reads": ("inputs", "cluster", *NETWORK_KEYS, "svm", "ae.bottleneck"),
                    "wildcards": ("cluster.object_k", "ae.bottleneck"),
                    "upstream": ("gather_features", "learn_effects", "learn_autoencoder")},
    "track_init": {"reads": ("exp_name", "tracking"), "wildcards": (), "upstream": ()},
    "evaluate_point": {"reads": ("seed", "inputs", "eval", "tracking"), "wildcards": (),
                       "upstream": ("learn_point", "learn_svm")},
    "oracle": {"reads": ("seed", *SCENE_KEYS, *FEATURIZER_KEYS, "plan.goals", "plan.distance_m", "plan.lift_m",
                         "plan.visible_min", "plan.depth", "plan.episodes"),
               "wildcards": (), "upstream": ()},
    "plan": {"reads": ("seed", "inputs", "plan", *SCENE_KEYS, *FEATURIZER_KEYS, "tracking"), "wildcards": (),
             "upstream": ("learn_point", "learn_svm", "oracle")},
    "summarize": {"reads": ("sweep", "eval", "svm", "bn.structures", "tracking"), "wildcards": (),
                  "upstream": ("evaluate_point", "plan", "compare_structures")},
    "factor_nodes": {"reads": ("bn.nodes", "cluster.n_init", "cluster.max_iter", "cluster.seed"), "wildcards": (),
                     "upstream": ("gather_features",)},
    # one stage per structure (``structure_stage``): each reads only its own search's keys
    **{structure_stage(name): {"reads": (*keys, *NETWORK_KEYS, "tracking"), "wildcards": ("bn.structure",),
                               "upstream": ("factor_nodes",)}
       for name, keys in STRUCTURE_SEARCH_KEYS.items()},
    "compare_structures": {"reads": ("bn.structures",), "wildcards": (),
                           "upstream": tuple(structure_stage(name) for name in STRUCTURE_SEARCH_KEYS)},
    # an imported dataset (aff.datasets): its canonical table with the folds (which reads each
    # node's method and columns too: a categorical node's columns are kept as text, every other
    # node's must be numbers; how the others are made discrete is the folds'), each fold's
    # networks and baselines, then the cross-validated summary
    "import_dataset": {"reads": ("seed", *DATASET_TABLE_KEYS, "dataset.nodes.*.method", "dataset.nodes.*.columns"),
                       "wildcards": (), "upstream": ()},
    "dataset_fold": {"reads": ("learn_seed", "dataset.nodes", "dataset.fold", "cluster.n_init", "cluster.max_iter",
                               *NETWORK_KEYS, "bn.structures", "bn.search", "svm", "eval"),
                     "wildcards": ("dataset.fold",), "upstream": ("import_dataset",)},
    "summarize_dataset": {"reads": ("tracking",), "wildcards": (), "upstream": ("dataset_fold",)},
}


# The stages of an imported dataset's run (the others are the simulated experiment's): a run has
# one kind or the other (``run_stages``), so an override never makes a variant of a stage it does not run.
DATASET_STAGES = ("import_dataset", "dataset_fold", "summarize_dataset")


def run_stages(cfg: DictConfig) -> tuple[str, ...]:
    """The stages of ``cfg``'s run: an imported dataset's when ``dataset`` is set, else the simulated experiment's."""
    has_dataset = cfg.get("dataset") is not None
    return tuple(s for s in STAGES if (s in DATASET_STAGES) == has_dataset)


class ConfigError(ValueError):
    """A configuration value that is missing, unknown or out of range; names the key."""

    def __init__(self, key: str, value: Any, expected: str):
        self.key, self.value, self.expected = key, value, expected
        super().__init__(f"config key {key!r} = {value!r}: expected {expected}")


def override_key(override: str) -> str:
    """The key an override sets (``+a.b=1``, ``~a.b``: ``a.b``)."""
    return override.split("=", 1)[0].lstrip("+~")


def require(ok: bool, key: str, value: Any, expected: str) -> None:
    if not ok:
        raise ConfigError(key, value, expected)


def _register_schema() -> None:
    """The schema's defaults as Hydra configs: ``aff_defaults`` (top-level keys) and ``<group>/default``."""
    store = ConfigStore.instance()
    store.store(name="aff_defaults", node=schema.root_defaults())
    for group in schema.GROUPS:
        store.store(group=group, name="default", node=schema.group_defaults(group))


_register_schema()


def compose(experiment: str = "paper", overrides: Iterable[str] = ()) -> DictConfig:
    """The configuration for ``experiment`` plus Hydra ``overrides`` (not yet checked).

    An unknown key raises a ConfigError naming the keys there are; malformed overrides raise
    Hydra's own errors, which name the key.
    """
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import ConfigCompositionException
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError

    check_ablations(overrides)
    overrides = [f"experiment={experiment}", *overrides]
    try:
        if GlobalHydra.instance().is_initialized():  # inside a Hydra app, on the same config tree
            return hydra_compose(config_name="config", overrides=overrides)
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            return hydra_compose(config_name="config", overrides=overrides)
    except ConfigCompositionException as exc:
        # a misspelt key: Hydra's "Could not override" names it but suggests +key=..., which the
        # schema refuses in turn; say which keys there are, as for an added key. Not in a dataset
        # contract, whose file sets only some of its keys: there +key=... is right
        cause = exc.__cause__
        key = getattr(cause, "full_key", None) if isinstance(cause, (ConfigAttributeError, ConfigKeyError)) else None
        if key and key.split(".")[0] != "dataset":
            raise _unknown_key(key, overrides) from None
        raise


def _unknown_key(key: str, overrides: list[str]) -> ConfigError:
    """A ConfigError for an override of ``key``, which no section of the schema has."""
    parent = _model_at(tuple(key.split(".")[:-1]), schema.Root)
    known = f"; known keys: {sorted(parent.model_fields)}" if parent is not None else ""
    for override in overrides:  # the key itself, or one below it
        named = override_key(override)
        if named == key or named.startswith(f"{key}."):
            return ConfigError(key, override.partition("=")[2] or None, f"no such key{known}")
    for override in overrides:  # a section above it, set as a whole (sim.camera={hieght:1})
        named = override_key(override)
        if key.startswith(f"{named}."):
            return ConfigError(named, override.partition("=")[2] or None,
                               f"only keys it has; it has no {key[len(named) + 1:]!r}{known}")
    return ConfigError(key, None, f"no such key{known}")


def check_ablations(overrides: Iterable[str]) -> None:
    """Refuse ablations chosen together (``ablation=[shape,no_shape]``) that choose the same
    config group: Hydra applies the last one's choice alone, and silently (conf/ablation/)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    chosen_ablations = [o for o in overrides if o.lstrip("+~").startswith("ablation=")]
    for override in OverridesParser.create().parse_overrides(chosen_ablations):
        names = override.value()
        if not isinstance(names, list):
            continue  # one name: Hydra's error for an unknown one lists the options
        known = sorted(p.stem for p in (CONF_DIR / "ablation").glob("*.yaml"))
        unknown = [n for n in names if n not in known]
        require(not unknown, "ablation", names, f"names of conf/ablation/: {known} (not {unknown})")
        chosen: dict[str, str] = {}
        for name in names:
            for group in _ablation_groups(name):
                if group in chosen:
                    raise ConfigError("ablation", names, f"ablations that choose different config groups; "
                                                         f"{chosen[group]} and {name} both choose {group}, and "
                                                         "only the last would count")
                chosen[group] = name


def _ablation_groups(name: str) -> list[str]:
    """The config groups that ``conf/ablation/<name>.yaml`` chooses (its ``override /<group>``
    defaults); none for an unknown name, which Hydra's composition names."""
    return _chosen_groups(_ablation_file(name) or {})


def _chosen_groups(ablation: dict) -> list[str]:
    """The config groups an ablation file, as read, chooses."""
    return [key.split()[-1].lstrip("/") for entry in ablation.get("defaults", []) if isinstance(entry, dict)
            for key in entry]


def _ablation_file(name: str) -> dict | None:
    """``conf/ablation/<name>.yaml`` as read; None for an unknown name."""
    import yaml

    path = CONF_DIR / "ablation" / f"{name}.yaml"
    return (yaml.safe_load(path.read_text()) or {}) if path.is_file() else None


def ablations_commute(names: Iterable[str]) -> bool:
    """Whether ``ablation=[...]`` composes the same configuration in any order of ``names``: each
    file only chooses config groups (a defaults list of ``override /<group>``, as every shipped
    one does), and no two choose the same one. A file that also sets keys of its own may set
    one that another sets too, and then the last one's value counts."""
    files = [_ablation_file(name) for name in names]
    if any(f is None or set(f) - {"defaults"} or not all(isinstance(entry, dict) for entry in f.get("defaults", []))
           for f in files):
        return False
    groups = [g for f in files for g in _chosen_groups(f)]
    return len(groups) == len(set(groups))


@functools.lru_cache(maxsize=256)
def composed(experiment: str, overrides: tuple[str, ...] = ()) -> DictConfig:
    """``compose``, once per (experiment, overrides) in a process: the Snakefile and
    ``aff.variants`` compose the same configurations many times while planning a study.
    The result is shared, so it is read-only: a change raises."""
    cfg = compose(experiment, list(overrides))
    OmegaConf.set_readonly(cfg, True)
    return cfg


def validate(cfg: DictConfig) -> DictConfig:
    """Check ``cfg`` against the schema and the cross-key rules; raise :class:`ConfigError`
    naming the first bad key, its value and what was expected."""
    model, canonical = _read_by_schema(cfg)
    absent = _absent(_plain(cfg), canonical)
    if absent:
        raise ConfigError(absent, None, "a value: the stages read every key of the schema from the "
                                        "configuration, so a key cannot be deleted (~key); set it instead")
    _check_across_keys(model)
    _check_tracking_env(model.tracking)
    return cfg


def _absent(data: dict, full: dict, prefix: str = "") -> str | None:
    """The first key of the schema's ``full`` dump that ``data`` lacks, dotted; the dataset
    contract's section holds only what its file sets, the rest is its defaults."""
    for key, value in full.items():
        if key not in data:
            return prefix + key
        if isinstance(value, dict) and isinstance(data[key], dict) and prefix + key != "dataset":
            inner = _absent(data[key], value, f"{prefix}{key}.")
            if inner:
                return inner
    return None


def _check_tracking_env(tracking: schema.Tracking) -> None:
    """The store ``MLFLOW_TRACKING_URI`` names, where a null ``tracking.uri`` defers to it, checked
    as the key is (at ``snakemake -n`` and an app's start, not after its work)."""
    env = os.environ.get("MLFLOW_TRACKING_URI")
    if tracking.enabled and tracking.uri is None and env:
        try:
            schema.absolute_store(env)
        except ValueError as exc:
            raise ConfigError("tracking.uri", None, f"MLFLOW_TRACKING_URI, which null defers to, to be {exc}; "
                                                    f"it is {env!r}") from None


def schema_error(errors: list[dict], model: type[schema.Section] = schema.Root) -> ConfigError:
    """Pydantic's first error as a ConfigError: dotted key (``a.b[2]``), value, what was
    expected. A key of several allowed types (``svm.gamma``) fails once per type: their
    expectations are joined with "or"."""
    key = _dotted(errors[0]["loc"], model)
    expected = [_expected(e, model) for e in errors if _dotted(e["loc"], model) == key]
    return ConfigError(key, errors[0].get("input"), " or ".join(dict.fromkeys(expected)))


def _dotted(loc: tuple, model: type[schema.Section]) -> str:
    """``("sim", "objects", 1)`` -> ``sim.objects[1]``, ``("variants", "pca")`` -> ``variants[pca]``,
    ``("dataset", "nodes", "hand", "kmeans", "k")`` -> ``dataset.nodes[hand].k``. Pydantic names
    the member of a union it tried (``kmeans``, ``literal['scale']``): that is no key and is dropped."""
    key, values, union = "", None, None  # values: the sections a mapping's values may be, after the mapping
    for part in loc:
        if isinstance(part, int) or values is not None:
            key += f"[{part}]"
            model, union = (None, values) if isinstance(values, list) else (values or None, None)
            values = None
        elif model is not None:  # a key of the section (an unknown one too: extra_forbidden names it)
            key += f".{part}" if key else part
            sub = model.model_fields[part].annotation if part in model.model_fields else None
            values = (_sections(get_args(sub)[1]) or False) if get_origin(sub) is dict else None
            model = schema.section_type(sub)
        elif union:  # the tag of a union of sections (dataset.nodes' method)
            model = next((m for m in union if part in get_args(m.model_fields["method"].annotation)), None)
            union = None
    return key


def _sections(annotation: Any) -> type[schema.Section] | list[type[schema.Section]] | None:
    """The section of a mapping's values, or the sections of a union of them (a list), or None."""
    single = schema.section_type(annotation)
    if single is not None:
        return single
    members = [schema.section_type(a) for a in get_args(get_args(annotation)[0] if get_origin(annotation) is Annotated
                                                        else annotation)]
    return [m for m in members if m is not None] or None


def _expected(error: dict, model: type[schema.Section]) -> str:
    ctx = error.get("ctx", {})
    kind = error["type"]
    expected = {
        "missing": "a value (key missing)",
        "extra_forbidden": "no such key",
        "int_type": "an integer",
        "float_type": "a number",
        "finite_number": "a finite number",
        "bool_type": "true or false",
        "string_type": "a string",
        "list_type": "a list",
        "model_type": "a mapping",
        "greater_than_equal": f"a value >= {ctx.get('ge')}",
        "greater_than": f"a value > {ctx.get('gt')}",
        "less_than_equal": f"a value <= {ctx.get('le')}",
        "less_than": f"a value < {ctx.get('lt')}",
        "too_short": f"at least {ctx.get('min_length')} item(s)",
        "too_long": f"at most {ctx.get('max_length')} item(s)",
        # pydantic's own list: "'ae', 'pca' or 'raw'", or the one value
        "literal_error": f"one of {ctx.get('expected')}" if " or " in str(ctx.get("expected")) else ctx.get("expected"),
        "string_too_short": f"a string of at least {ctx.get('min_length')} character(s)",
        "string_pattern_mismatch": f"a string matching {ctx.get('pattern')!r}",
        "value_error": str(ctx.get("error", error["msg"])),
    }.get(kind, error["msg"])
    if kind == "extra_forbidden":
        parent = _model_at(error["loc"][:-1], model)
        if parent is not None:
            expected += f"; known keys: {sorted(parent.model_fields)}"
    return expected


def _model_at(loc: tuple, model: Any) -> type[schema.Section] | None:
    """The schema model at ``loc`` (a path of section names) below ``model``, None if ``loc`` leads elsewhere."""
    for part in loc:
        field = model.model_fields.get(part) if isinstance(part, str) else None
        model = field.annotation if field is not None else None
        if not (isinstance(model, type) and issubclass(model, schema.Section)):
            return None
    return model


def _check_across_keys(c: schema.Root) -> None:
    """The rules that relate several keys (each key's own type and range is the schema's)."""
    sim = c.sim
    for box, name in ((sim.table, "sim.table"), (sim.workspace, "sim.workspace"),
                      (c.perception.workspace, "perception.workspace")):
        for axis in ("x", "y"):
            lo, hi = getattr(box, f"{axis}_min"), getattr(box, f"{axis}_max")
            require(hi > lo, f"{name}.{axis}_max", hi, f"a number above {name}.{axis}_min = {lo}")
    for axis in ("x", "y"):
        for end, inside in (("min", lambda v, t: v >= t), ("max", lambda v, t: v <= t)):
            key = f"{axis}_{end}"
            value, table = getattr(sim.workspace, key), getattr(sim.table, key)
            require(inside(value, table), f"sim.workspace.{key}", value,
                    f"a spawn area inside the table (sim.table.{key} = {table})")
    cam = sim.camera
    require(cam.far > cam.near, "sim.camera.far", cam.far, f"a number above sim.camera.near = {cam.near}")
    require(cam.position[:2] != cam.target[:2], "sim.camera.target", cam.target,
            "a point not straight below or above sim.camera.position (the image's up would be undefined)")
    require(c.perception.workspace.z_max > c.perception.table_margin, "perception.workspace.z_max",
            c.perception.workspace.z_max, f"a number above perception.table_margin = {c.perception.table_margin}")
    n_inputs = _object_inputs(c)
    require(c.ae.bottleneck < n_inputs, "ae.bottleneck", c.ae.bottleneck,
            f"an integer below the {n_inputs} object features (perception.n_bins = {c.perception.n_bins}, "
            f"inputs.object_set = {c.inputs.object_set!r})")
    sweep = c.sweep
    for key in ("object_k", "bottleneck"):
        grid = getattr(sweep, key)
        for where in ("sweep.reference", "plan"):
            value = getattr(sweep.reference if where == "sweep.reference" else c.plan, key)
            require(value in grid, f"{where}.{key}", value, f"one of sweep.{key} {grid} (a point of the sweep)")
    if set(schema.PARTICLE_MODELS) & set(c.plan.models):
        require(c.plan.particles <= c.plan.neighbours, "plan.particles", c.plan.particles,
                f"an integer up to plan.neighbours = {c.plan.neighbours} (the particles are the nearest of them)")
    if "boosted" in c.plan.models and c.dataset is None:  # the trees learn from the simulated actions' rows
        require(set(c.plan.boosted_actions) <= set(sim.actions), "plan.boosted_actions", c.plan.boosted_actions,
                f"actions the simulator performs (sim.actions = {sim.actions}), or plan.models without boosted")
    require(max(sweep.bottleneck) < n_inputs, "sweep.bottleneck", sweep.bottleneck,
            f"bottlenecks below the {n_inputs} object features")
    if c.dataset is None:
        _check_simulated_data(c)
        # the fixed policy repeats a goal's action (aff.plan.oracle), and the robot has only sim.actions
        lacking = [f"{goal} needs {action}" for goal, action in MATCHING_ACTION.items()
                   if goal in c.plan.goals and action not in sim.actions]
        require(not lacking, "plan.goals", c.plan.goals,
                f"goals whose action the robot has (sim.actions = {sim.actions}): {', '.join(lacking)}")
        check_structure_search(c.bn.search, FACTORED_NODES)
    else:
        check_dataset(c.dataset)
        check_structure_search(c.bn.search, dataset_roles(c.dataset.model_dump()))


def _object_inputs(c: schema.Root) -> int:
    """How many object features learning sees (aff.learn.inputs.object_view): all, or visibility
    (+ 3 sizes) and the histograms."""
    return len(feature_names(c.perception.n_bins)) - {"all": 0, "shape": 6, "no_position": 3}[c.inputs.object_set]


def _split_rows(c: schema.Root) -> tuple[int, int]:
    """The simulated experiment's interactions and how many of them the test split holds."""
    n = c.sim.n_shards * c.sim.interactions_per_shard
    return n, n_test_rows(c.perception.test_fraction, n)


def check_points(cfg: DictConfig, points: Iterable[Sequence[int]], key: str = "points") -> None:
    """[object_k, bottleneck] points (a study's) that ``cfg``, validated, can learn: a bottleneck
    below its object features and, for simulated data, no more object categories than train rows."""
    model, _ = _read_by_schema(cfg)
    n_inputs = _object_inputs(model)
    n_train = None
    if model.dataset is None:
        n, n_test = _split_rows(model)
        n_train = n - n_test
    for object_k, bottleneck in points:
        require(bottleneck < n_inputs, key, [object_k, bottleneck],
                f"a bottleneck below the {n_inputs} object features")
        require(n_train is None or object_k <= n_train, key, [object_k, bottleneck],
                f"at most the {n_train} train rows as object categories: K-means makes each from one or more")


def _check_simulated_data(c: schema.Root) -> None:
    """What the simulated data must hold for learning to start: two actions or more (the network
    and the SVM baselines predict the action), every object type and action in every shard
    (each shard draws them in turn, from the first), rows on both sides of the split, and no
    more object, effect or shape categories than train rows."""
    sim = c.sim
    require(len(sim.actions) >= 2, "sim.actions", sim.actions,
            "at least two actions: the network and the SVM baselines predict the action from the object and the effect")
    for key, drawn in (("objects", sim.objects), ("actions", sim.actions)):
        require(sim.interactions_per_shard >= len(drawn), "sim.interactions_per_shard", sim.interactions_per_shard,
                f"at least one interaction per entry of sim.{key} ({len(drawn)}): a shard draws them in turn from "
                f"the first, so {sim.interactions_per_shard} would never simulate {', '.join(drawn[sim.interactions_per_shard:])}")
    _check_scene_geometry(sim)
    n, n_test = _split_rows(c)
    require(0 < n_test < n, "perception.test_fraction", c.perception.test_fraction,
            f"a fraction that leaves rows on both sides of the split of the {n} interactions "
            f"(sim.n_shards x sim.interactions_per_shard); it makes {n - n_test} train and {n_test} test rows")
    nodes = c.bn.nodes
    for key, value, most in (("sweep.object_k", c.sweep.object_k, max(c.sweep.object_k)),
                             ("cluster.effect_k", c.cluster.effect_k, c.cluster.effect_k),
                             ("bn.nodes.shape_k", nodes.shape_k, nodes.shape_k),
                             ("bn.nodes.shape_change_k", nodes.shape_change_k, nodes.shape_change_k)):
        require(most <= n - n_test, key, value,
                f"at most the {n - n_test} train rows: K-means makes each category from one or more of them")


def check_planned_split(cfg: DictConfig) -> None:
    """``plan.neighbours`` no more than the train interactions of the action with the fewest, as
    the simulation will draw the actions (``aff.sim.dataset.shard_plan``; interaction ids
    ``shard * interactions_per_shard + index``) and the split will take them
    (``aff.perception.split``). The plan job checks the same on the data it reads; this tells at
    ``snakemake -n``, before the simulation. The workflow calls it, not every job: it imports the
    simulator's modules (0.2 s)."""
    model, _ = _read_by_schema(cfg)
    if model.dataset is not None or not set(schema.LOCAL_MODELS) & set(model.plan.models):
        return
    sim = model.sim
    fewest = _fewest_train_rows(model.seed, sim.n_shards, sim.interactions_per_shard, tuple(sim.actions),
                                tuple(sim.objects), model.perception.test_fraction)
    require(model.plan.neighbours <= fewest, "plan.neighbours", model.plan.neighbours,
            f"at most {fewest}, the train interactions of the action with the fewest (the models "
            f"{sorted(set(schema.LOCAL_MODELS) & set(model.plan.models))} take the nearest neighbours of the same action)")


@functools.lru_cache(maxsize=16)
def _fewest_train_rows(seed: int, n_shards: int, per_shard: int, actions: tuple[str, ...], objects: tuple[str, ...],
                       test_fraction: float) -> int:
    """The train interactions of the action with the fewest, from the simulation's plan; once per
    data set (a study's runs share it: 0.2 s each at paper scale)."""
    import numpy as np

    from aff.perception.split import split_labels
    from aff.sim.dataset import shard_plan

    drawn = [shard_plan(seed, shard, per_shard, list(actions), list(objects)) for shard in range(n_shards)]
    shard_actions = np.array([a for plan_actions, _ in drawn for a in plan_actions])
    shard_objects = np.array([o for _, plan_objects in drawn for o in plan_objects])
    ids = np.arange(n_shards * per_shard, dtype=np.int64)
    train = shard_actions[split_labels(ids, shard_actions, shard_objects, test_fraction, seed) == "train"]
    return min(int((train == a).sum()) for a in actions)


# Franka Emika's datasheet: the Panda reaches 855 mm from its base axis at full stretch; a spawn
# place beyond that no action can touch (with the hand pointing down, as the actions hold it,
# it reaches less far)
PANDA_REACH_M = 0.855


def _check_scene_geometry(sim: schema.Sim) -> None:
    """Every spawn place must be in the camera's image and range, the camera above the table
    top, and the robot's base outside the spawn area and within the Panda's reach of it: else
    the objects spawned there are never seen or never touched."""
    import numpy as np

    from aff.sim.camera import camera_model

    cam = sim.camera
    require(cam.position[2] > 0, "sim.camera.position", cam.position,
            "a camera above the table top (z > 0; below it, it sees the table's underside)")
    area = sim.workspace
    corners = np.array([[x, y, 0.0] for x in (area.x_min, area.x_max) for y in (area.y_min, area.y_max)])
    model = camera_model(cam.model_dump())
    rays = model.ray_directions().reshape(-1, 3)
    T = model.transform
    in_camera = (corners - T[:3, 3]) @ T[:3, :3]  # rows: each corner in the camera frame
    distance = np.linalg.norm(in_camera, axis=1)
    # a corner is in the image where some pixel's ray points within a pixel's angle of it
    nearest = np.degrees(np.arccos(np.clip((rays @ (in_camera / distance[:, None]).T).max(axis=0), -1, 1)))
    # the pinhole's depth buffer clips at the near and far planes (depth along the optical
    # axis); the equiangular camera casts each ray from its centre out to far
    pinhole = cam.model == "pinhole"
    sensed = in_camera[:, 2] if pinhole else distance
    for corner, r, angle in zip(corners, sensed, nearest):
        place = f"the spawn area's corner ({corner[0]:g}, {corner[1]:g})"
        require(angle <= cam.angular_resolution_deg, "sim.camera.target", cam.target,
                f"a view that holds {place} (sim.workspace): it lies {angle:.1f} deg outside the image")
        what = f"{place}, {r:.3f} m {'deep in the view' if pinhole else 'from the camera'}"
        require(r < cam.far, "sim.camera.far", cam.far, f"a range that holds {what}")
        if pinhole:
            require(r > cam.near, "sim.camera.near", cam.near, f"a near plane before {what}")
    base = np.array([sim.robot.base_x, sim.robot.base_y])
    require(not (area.x_min <= base[0] <= area.x_max and area.y_min <= base[1] <= area.y_max),
            "sim.robot.base_x", sim.robot.base_x, f"a base outside the spawn area (sim.workspace); "
                                                   f"({base[0]:g}, {base[1]:g}) is inside it")
    offsets = corners[:, :2] - base
    farthest = offsets[np.argmax(np.hypot(*offsets.T))]
    axis = "x" if abs(farthest[0]) >= abs(farthest[1]) else "y"
    require(np.hypot(*farthest) <= PANDA_REACH_M, f"sim.robot.base_{axis}", getattr(sim.robot, f"base_{axis}"),
            f"a base within the Panda's reach ({PANDA_REACH_M} m at full stretch, its datasheet's) of the spawn "
            f"area (sim.workspace): its corner ({farthest[0] + base[0]:g}, {farthest[1] + base[1]:g}) is "
            f"{np.hypot(*farthest):.3f} m from the base at ({base[0]:g}, {base[1]:g})")


def dataset_contract(cfg: DictConfig) -> dict:
    """The ``dataset`` section of ``cfg`` as a plain mapping with every default filled in (the
    config holds only what conf/dataset/<name>.yaml sets: its section has no defaults of Hydra's)."""
    data = to_container(cfg).get("dataset")
    if data is None:
        raise ConfigError("dataset", None, "a dataset contract: snakemake --config dataset=<name of conf/dataset/>")
    return _filled(data)


def _filled(dataset: dict) -> dict:
    try:
        return schema.Dataset.model_validate(dataset).model_dump(mode="python")
    except ValidationError as exc:
        raise schema_error(exc.errors(), schema.Dataset) from None


def dataset_roles(dataset: Mapping) -> dict[str, str]:
    """The network nodes of a dataset contract (a plain mapping, :func:`dataset_contract`) and their
    roles (``aff.learn.nodes.ROLES``): each descriptor group an object node, the action, then the
    effect nodes."""
    return {**{name: "object" for name in dataset["descriptors"]}, "action": "action",
            **{name: "effect" for name in dataset["nodes"] if name not in dataset["descriptors"]}}


def check_dataset(d: schema.Dataset) -> None:
    """The rules of a dataset contract that relate its keys (each key's own type is the schema's)."""
    for name in [*d.descriptors, *d.nodes, *d.effects]:
        require(name not in schema.RESERVED_NAMES, f"dataset: {name!r}", name,
                f"a name that is none of {list(schema.RESERVED_NAMES)} (the canonical table's own columns)")
    # a file is read once, so every key naming it must read it alike
    read_as = {d.trials.file: ("dataset.trials", d.trials)}
    for name, group in d.descriptors.items():
        if group.table is not None:
            first, spec = read_as.setdefault(group.table.file, (f"dataset.descriptors[{name}].table", group.table))
            for field in ("delimiter", "header"):
                require(getattr(group.table, field) == getattr(spec, field), f"dataset.descriptors[{name}].table.{field}",
                        getattr(group.table, field), f"{getattr(spec, field)!r}, as {first}.{field} reads the same "
                        f"file {group.table.file!r}")
    for name, group in d.descriptors.items():
        key = f"dataset.descriptors[{name}]"
        require((group.table is None) == (group.entity is None), f"{key}.entity", group.entity,
                "a trial column naming the entity exactly when a descriptor table is given")
        require(group.table is not None or group.views == "mean", f"{key}.views", group.views,
                "mean: a group of the trial table's own columns has one row per trial")
        require(name in d.nodes, "dataset.nodes", sorted(d.nodes), f"a node for the descriptor group {name!r}")
    for name, node in d.nodes.items():
        key = f"dataset.nodes[{name}]"
        require(name != "action", key, name, "another name: the action is a node of its own")
        if name in d.descriptors:
            require(node.columns is None, f"{key}.columns", node.columns,
                    f"null: a descriptor node is made of its group's columns {d.descriptors[name].columns}")
            n_columns = len(d.descriptors[name].columns)
        else:
            require(node.columns is not None, f"{key}.columns", None,
                    f"the effect columns the effect node is made of, some of {sorted(d.effects)}")
            for column in node.columns:
                require(column in d.effects, f"{key}.columns", node.columns,
                        f"effect columns of dataset.effects; {column!r} is none of {sorted(d.effects)}")
            n_columns = len(node.columns)
        if node.method == "categorical":
            require(n_columns == 1, f"{key}.method", node.method, "one column for a categorical node")
            group = d.descriptors.get(name)
            if group is not None and group.table is not None:  # its table's rows are the views of an entity
                require(group.views == "rows", f"dataset.descriptors[{name}].views", group.views,
                        "rows: a categorical descriptor cannot be averaged over views")
        if node.method == "pca_bins":
            require(node.components <= n_columns, f"{key}.components", node.components,
                    f"at most the node's {n_columns} columns")
    require(any(n not in d.descriptors for n in d.nodes), "dataset.nodes", sorted(d.nodes),
            "at least one effect node (a node that is no descriptor group)")
    # an effect column no node is made of is never learned from, and its cells would be refused
    # as numbers at the import while no node says they must be
    used = {c for name, node in d.nodes.items() if name not in d.descriptors for c in node.columns}
    for name, source in d.effects.items():
        require(name in used, f"dataset.effects[{name}]", source,
                "an effect column that an effect node is made of (its dataset.nodes[<node>].columns); "
                f"no node of {sorted(n for n in d.nodes if n not in d.descriptors)} names {name!r}")
    if d.fold is not None:
        require(d.fold < d.folds, "dataset.fold", d.fold, f"null or an integer below dataset.folds = {d.folds}")


def check_structure_search(search: schema.StructureSearch, nodes: Iterable[str], key: str = "bn.search") -> None:
    """The white list, black list and order of ``search`` against the network's ``nodes``
    (the factored network's at parse time; a table's columns for another dataset): every name
    known, the order naming every node once, the white list acyclic, within the order and
    disjoint from the black list."""
    nodes = list(nodes)
    known = set(nodes)
    for name in ("white_list", "black_list"):
        for i, edge in enumerate(getattr(search, name)):
            for node in edge:
                require(node in known, f"{key}.{name}[{i}]", edge, f"nodes of the network; {node!r} is none of {nodes}")
            require(edge[0] != edge[1], f"{key}.{name}[{i}]", edge, "an edge between two different nodes")
    if search.order:
        named = [n for tier in search.order for n in tier]
        for node in named:
            require(node in known, f"{key}.order", search.order, f"nodes of the network; {node!r} is none of {nodes}")
            require(named.count(node) == 1, f"{key}.order", search.order, f"each node once; {node!r} is named twice")
        for node in nodes:
            require(node in named, f"{key}.order", search.order, f"every node in a tier ([] = no order); {node!r} is missing")
        tier = {n: i for i, t in enumerate(search.order) for n in t}
        for i, (a, b) in enumerate(search.white_list):
            require(tier[a] <= tier[b], f"{key}.white_list[{i}]", [a, b],
                    f"an edge the order allows; {a!r} is in a later tier than {b!r}")
    black = {tuple(e) for e in search.black_list}
    for i, edge in enumerate(search.white_list):
        require(tuple(edge) not in black, f"{key}.white_list[{i}]", edge, "an edge that is not black-listed too")
    cycle = _cycle([tuple(e) for e in search.white_list])
    require(not cycle, f"{key}.white_list", search.white_list, f"acyclic edges; {' -> '.join(cycle)} is a cycle")


def _cycle(edges: list[tuple[str, str]]) -> list[str]:
    """A directed cycle of ``edges`` (its nodes, the first repeated at the end), [] if none."""
    children: dict[str, list[str]] = {}
    for a, b in edges:
        children.setdefault(a, []).append(b)
    state: dict[str, int] = {}  # 1: on the current path, 2: done

    def visit(node: str, path: list[str]) -> list[str]:
        state[node] = 1
        for child in children.get(node, []):
            if state.get(child) == 1:
                on_path = path + [node]
                return on_path[on_path.index(child):] + [child]
            if child not in state:
                found = visit(child, path + [node])
                if found:
                    return found
        state[node] = 2
        return []

    for start in list(children):
        if start not in state:
            found = visit(start, [])
            if found:
                return found
    return []


def to_container(cfg: DictConfig) -> dict:
    """Plain resolved dict without Hydra's own node."""
    data = OmegaConf.to_container(cfg, resolve=True, throw_on_missing=True)
    data.pop("hydra", None)
    return data


# id -> (config, its plain form) of read-only configs (``composed``): parsing the workflow
# hashes the same few configurations once per stage and per job, and resolving one takes
# about 30 ms. The config is held too, so that its id is never reused while cached.
_SHARED: dict[tuple[str, int], tuple[DictConfig, Any]] = {}


def _shared(what: str, cfg: DictConfig, compute: Callable[[], Any]) -> Any:
    """``compute()``, once per read-only ``cfg`` (kept beside it, so that its id is not reused):
    read the result, never change it. A config that can change is computed each time."""
    if not OmegaConf.is_readonly(cfg):
        return compute()
    if (what, id(cfg)) not in _SHARED:
        _SHARED[(what, id(cfg))] = (cfg, compute())
    return _SHARED[(what, id(cfg))][1]


def _plain(cfg: DictConfig) -> dict:
    """``to_container(cfg)``, shared for a read-only config."""
    return _shared("plain", cfg, lambda: to_container(cfg))


def _read_by_schema(cfg: DictConfig) -> tuple[schema.Root, dict]:
    """``cfg`` validated by the schema: the model and its JSON dump, shared for a read-only config."""
    def read() -> tuple[schema.Root, dict]:
        try:
            data = _plain(cfg)
        except Exception as exc:  # an interpolation to a missing key, or a ??? left unset
            raise ConfigError(getattr(exc, "full_key", "?") or "?", None, f"a value ({exc})") from None
        try:
            model = schema.Root.model_validate(data)
        except ValidationError as exc:
            raise schema_error(exc.errors()) from None
        return model, model.model_dump(mode="json")

    return _shared("schema", cfg, read)


def _canonical(cfg: DictConfig) -> dict:
    """``cfg`` as the schema reads it (``Root``'s JSON dump). The rerun triggers and the variants
    hash and compare this, not the values as written: ``sim.camera.far=3`` is the float default
    3.0, as the apps compute with it, and a dataset key set to its default is that default."""
    return _read_by_schema(cfg)[1]


def _select(data: dict, key: str) -> Any:
    """The value of a dotted key; None below a section that is null (``dataset`` of a simulated experiment)."""
    for part in key.split("."):
        if data is None:
            return None
        data = data[part]
    return data


def _expand(data: dict, key: str) -> list[str]:
    """The dotted keys ``key`` names in ``data``: itself, or one per entry where a part is ``*``
    (none below a section that is null)."""
    head, star, tail = key.partition(".*.")
    if not star:
        return [key]
    entries = _select(data, head) or {}
    return [k for name in sorted(entries) for k in _expand(data, f"{head}.{name}.{tail}")]


def _drop(data: dict, key: str) -> None:
    *parents, last = key.split(".")
    for part in parents:
        data = data.get(part) if isinstance(data, dict) else None
    if isinstance(data, dict):
        data.pop(last, None)


def covered(cfg: DictConfig, keys: Iterable[str], without: Iterable[str] = ()) -> dict:
    """The values of ``keys`` (sections or dotted keys) as the schema reads them, less the
    runtime keys and ``without``."""
    data = _canonical(cfg)
    out: dict = {}
    for key in (k for pattern in keys for k in _expand(data, pattern)):
        node = out
        *parents, last = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[last] = json.loads(json.dumps(_select(data, key), default=str))
    for key in (*schema.runtime_keys(), *without):
        _drop(out, key)
    return out


def config_hash(data: dict) -> str:
    """Stable short hash of a plain config mapping."""
    blob = json.dumps(data, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def depends_on(stage: str) -> tuple[str, ...]:
    """Every key the results of ``stage`` depend on: its own reads and its upstream stages',
    sorted, a dotted key left out where a section holding it is there (also a section read key
    by key, as featurize and the gather read perception). ``tracking`` is not one of them: it
    says where a stage logs its results, so the same point logged to two stores records the
    same keys and ``config_hash``."""
    keys = {key for key in STAGES[stage]["reads"] if key.split(".")[0] != "tracking"}
    for up in STAGES[stage]["upstream"]:
        keys.update(depends_on(up))
    keys.update(group for group, model in schema.GROUPS.items() if {f"{group}.{k}" for k in model.model_fields} <= keys)
    return tuple(sorted(k for k in keys if not any(section in keys for section in _enclosing(k))))


def _enclosing(key: str) -> list[str]:
    """The sections that hold a dotted key: ``a`` and ``a.b`` for ``a.b.c``."""
    parts = key.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def stage_hash(cfg: DictConfig, stage: str) -> str:
    """The rerun trigger of ``stage``: a hash of the keys it reads, less runtime and wildcard keys."""
    return config_hash(covered(cfg, STAGES[stage]["reads"], without=STAGES[stage]["wildcards"]))


def provenance(cfg: DictConfig, stage: str) -> dict:
    """What a stage records beside its results: every key they depend on (``depends_on``),
    with the job's own values, and the hash of exactly that."""
    values = covered(cfg, depends_on(stage))
    return {"config_hash": config_hash(values), "covers": list(depends_on(stage)), "config": values}
