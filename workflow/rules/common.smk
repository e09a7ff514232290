# Helpers shared by the rules: the runs this invocation builds, where each of their stages
# writes, and the command lines of the stage apps. Rules stay thin: each calls one Hydra
# app of aff with exactly the overrides that name its output folder.
#
# A run is the experiment plus overrides (`--config overrides=[...]`), or each variant x
# seed of a study (`--config study=<name>`). aff.variants decides, per stage, whether a
# run's stage writes into the experiment folder (shared with the plain run) or into a
# variant folder `<exp>/variants/<overrides>/`; every rule's outputs therefore start with
# the wildcard {root}, and its inputs come from the run that owns that root.

import math
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

from snakemake.exceptions import WorkflowError

import aff.code
import aff.config
import aff.preflight
from aff import paths, schema, variants
from aff.study.design import load_study, member_points, study_dir, study_runs

EXPERIMENT = config["experiment"]
# `--config dataset=<name>` is the Hydra override dataset=<name>: it picks the results folder
# results/<name>/ (aff.variants: no variant), as exp_name does
OVERRIDES = [*([f"dataset={config['dataset']}"] if config.get("dataset") else []), *config["overrides"]]


@dataclass(frozen=True)
class Owner:
    """A run that writes into a stage's root: its config, its paths, its overrides."""

    run: variants.Run
    cfg: object
    paths: paths.ExperimentPaths


def _runs():
    """The runs of this invocation, each with its checked config."""
    try:
        variants.check_workflow_overrides(config["overrides"])
        overrides = list(OVERRIDES)
        study = config.get("study")
        if study and config.get("dataset"):
            raise ValueError("a study runs on the simulated experiment; compare a dataset's variants with "
                             "--config dataset=<name> overrides=[...] instead")
        members = study_runs(EXPERIMENT, study, overrides) if study else [(variants.BASE, None, overrides)]
        out = []
        for label, seed, run_overrides in members:
            # every override, wildcards too (a study's runs were checked already: the cache answers)
            full = aff.config.validate(aff.config.composed(EXPERIMENT, tuple(run_overrides)))
            aff.config.check_planned_split(full)  # the plan job's neighbours, before the simulation
            run = variants.resolve(EXPERIMENT, run_overrides)
            # the keys that name its folders, and where it logs: its inputs depend on tracking.enabled
            cfg = aff.config.validate(aff.config.composed(EXPERIMENT, (*variants.folder_overrides(run_overrides),
                                                                       *variants.tracking_overrides(run_overrides),
                                                                       *run.overrides)))
            out.append((label, seed, Owner(run, cfg, paths.ExperimentPaths.of_run(run))))
        return out
    except Exception as exc:  # Hydra's, aff's and the study's errors name the bad key or name
        raise WorkflowError(f"bad configuration (experiment={EXPERIMENT}, overrides={OVERRIDES}, "
                            f"study={config.get('study')}): {exc}") from None


RUNS = _runs()
FOLDER_KEYS = variants.folder_overrides(OVERRIDES)
TRACKING_KEYS = variants.tracking_overrides(OVERRIDES)
PLAIN = RUNS[0][2]  # the run of a plain invocation (a study's first member otherwise)


def _owners():
    """stage -> root -> the first run that writes there; the variant folders' records checked."""
    owners = {stage: {} for stage in aff.config.STAGES}
    for _, _, owner in RUNS:
        for stage in aff.config.STAGES:
            root = str(owner.paths.root(stage))
            if root not in owners[stage]:
                owners[stage][root] = owner
                if owner.run.is_variant(stage):
                    try:
                        variants.check_record(owner.run.root(stage), owner.run.stage_overrides[stage])
                    except variants.VariantError as exc:
                        raise WorkflowError(str(exc)) from None
    return owners


OWNERS = _owners()
# Every path a rule names comes from aff.paths, with {root} for the stage's folder.
PAT = paths.ExperimentPaths(Path("{root}"))
_SHELL = paths.ExperimentPaths(Path("{wildcards.root}"))

# Peak memory of each rule's job (MB), for the scheduler (`--resources mem_mb=...`): the
# largest max_rss of the rule's jobs in the paper run (Snakemake's benchmark files;
# `.venv/bin/python benchmarks/bench_pipeline.py` prints it per rule) plus about 15 %.
# Re-measure at paper scale after changing a stage and update the figures here.
MEM_MB = {  # measured peak (MB) in brackets, paper scale, 2026-12-13
    "simulate": 640,           # 560
    "scene_figure": 260,       # 208
    "featurize": 670,          # 580  (one shard)
    "gather_features": 320,    # 272
    "feature_figures": 360,    # 305
    "learn_effects": 600,      # 513
    "learn_autoencoder": 720,  # 620
    "learn_svm": 780,          # 672
    "learn_point": 860,        # 748
    "track_init": 290,         # 245
    "evaluate_point": 430,     # 366
    "summarize": 290,          # 248
    "oracle": 300,             # 259
    "plan": 840,               # 730  (plan.models paper and boosted, 2026-12-22; 692 for paper and particles, each search memoized)
    "factor_nodes": 420,       # 363
    "learn_structure": 670,    # 583
    "compare_structures": 270,  # 234
    # an imported dataset: the 43,906-row case of benchmarks/bench_dataset.py, 2026-12-14
    "import_dataset": 190,     # 162
    "dataset_fold": 590,       # 510
    "summarize_dataset": 450,  # 389
}
# Longest job of each rule (seconds) in the same run, from the same benchmark files
# (`longest_s` of bench_pipeline.py), for a cluster's wall-time limit (`runtime`, below).
LONGEST_S = {  # paper scale: the longest job of each rule in the fresh-clone run of 2026-12-14, unless noted
    "simulate": 51,
    "scene_figure": 3,
    "featurize": 14,           # one shard of 1,000 interactions (13.5 s at load 5, bench_growth's run)
    "gather_features": 4,
    "feature_figures": 4,
    "learn_effects": 5,
    "learn_autoencoder": 78,
    "learn_svm": 41,           # 31 s in that run, plus about 10 s for its test-row predictions (once, not per point)
    "learn_point": 12,
    "track_init": 5,
    "evaluate_point": 24,
    "summarize": 6,
    "oracle": 113,
    "plan": 179,               # plan.models paper and boosted, 2026-12-22, alone
    "factor_nodes": 5,
    "learn_structure": 11,
    "compare_structures": 3,
    # an imported dataset: the 43,906-row case of benchmarks/bench_dataset.py, 2026-12-14, at load 6
    "import_dataset": 7,
    "dataset_fold": 64,
    "summarize_dataset": 27,
}


def job_resources(stage):
    """A rule's ``resources:`` for the scheduler and a cluster (``resources: **job_resources(...)``):
    ``mem_mb`` (MEM_MB), ``runtime`` in minutes and ``cpus_per_task`` equal to the rule's
    ``threads:``. The wall-time limit is 4x the longest job measured, and at least 10
    minutes: a cluster node may be slower than this machine, a job killed at its limit is
    lost work, and a limit too close to the run time gains nothing (a short job starts as
    soon as it fits either way). A larger data set needs more: ``--set-resources
    <rule>:runtime=<minutes>`` (README, "On a SLURM cluster")."""
    return {"mem_mb": MEM_MB[stage], "runtime": max(10, math.ceil(4 * LONGEST_S[stage] / 60)),
            "cpus_per_task": lambda wildcards, threads: threads, "slurm_extra": slurm_nice(stage)}


# BLAS, OpenMP (scikit-learn's K-means) and torch (aff.apps.stage_app) each start one
# thread per core unless told; a job gets exactly the `threads:` its rule declares.
_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def preflight():
    """Before any job starts (the Snakefile's ``onstart``, in the main process only): a SLURM
    controller that answers when the jobs go to SLURM, and the tracking server when the runs
    are logged to one. Raises a WorkflowError naming the service and its address."""
    from aff.track import tracking_uri  # here: every job parses this file, and only the main process checks

    try:
        if workflow.executor_plugin is not None and workflow.executor_plugin.name == "slurm":
            aff.preflight.check_slurm()
        tracking = PLAIN.cfg.tracking  # every run of an invocation logs where its tracking overrides say
        uri = tracking_uri(tracking.uri)
        if tracking.enabled and aff.preflight.is_server(uri):
            aff.preflight.check_tracking_server(uri)
    except aff.preflight.PreflightError as exc:
        raise WorkflowError(f"not started: {exc}") from None


def roots(*stages):
    """The {root} wildcard of a rule: exactly the folders this invocation's runs write ``stages`` into
    (the rule's stage, or each of its jobs' own: ``structure_job``)."""
    return "|".join(sorted({re.escape(r) for stage in stages for r in OWNERS[stage]}))


def stage_for(stage, wildcards):
    """The stage of one job of a rule: ``stage``, or ``stage(wildcards)`` where each job is a stage of its own."""
    return stage(wildcards) if callable(stage) else stage


def structure_job(wildcards):
    """The stage of a learn_structure job: its structure's (aff.config.STAGES), which reads that search's keys alone."""
    return paths.structure_stage(wildcards.structure)


def owner(stage, wildcards):
    return OWNERS[stage_for(stage, wildcards)][wildcards.root]


def from_owner(stage, pick):
    """An input function: ``pick(owner)`` for the run that owns the job's root."""
    return lambda wildcards: pick(owner(stage, wildcards))


def trigger(stage):
    """The rerun trigger of ``stage``'s jobs: a hash of exactly the config keys the stage
    reads (aff.config.STAGES), less runtime knobs and the keys its wildcards carry, and one of
    the code its app runs (aff.code: Snakemake's own code trigger sees only the command). A stage
    that logs adds the store it logs to (``logged_to``)."""
    def value(wildcards):
        this = stage_for(stage, wildcards)
        cfg = owner(this, wildcards).cfg
        logs = "tracking" in aff.config.STAGES[this]["reads"]
        store = [logged_to(cfg)] if logs and cfg.tracking.enabled else []
        return "-".join([aff.config.stage_hash(cfg, this), aff.code.code_hash(aff.config.rule_of(this)), *store])

    return value


def logged_to(cfg):
    """The store ``cfg``'s runs go to, as a rerun trigger counts it. Where tracking.uri is null,
    MLFLOW_TRACKING_URI or the working directory's SQLite file says, which no key holds, and a run logged
    to another store is not in this one (the summary and a study's comparison read the points'
    runs back). A SQLite file inside the working directory counts by its path there, so that a
    copied or moved folder keeps its store."""
    from aff.track import sqlite_path, tracking_uri

    uri = tracking_uri(cfg.tracking.uri)
    db = sqlite_path(uri)
    here = Path.cwd().resolve()
    if db is not None and db.resolve().is_relative_to(here):
        return f"sqlite:<working directory>/{db.resolve().relative_to(here)}"
    return uri


def overrides(stage):
    """The job's Hydra overrides: the experiment, the overrides that name its folder and, for a
    stage that logs to MLflow, those that say where (``tracking=server``, ``tracking.uri=...``:
    they name no folder, and its job must log where this invocation's rerun trigger says)."""
    def args(wildcards):
        this = stage_for(stage, wildcards)
        run = owner(this, wildcards).run
        logs = "tracking" in aff.config.STAGES[this]["reads"]
        return " ".join(shlex.quote(a) for a in [f"experiment={EXPERIMENT}", *FOLDER_KEYS,
                                                 *(TRACKING_KEYS if logs else ()),
                                                 *run.stage_overrides.get(this, ())])
    return args


def app(stage, *extra, job=None):
    """Shell command running the Hydra app of ``stage`` on ``{threads}`` threads with the
    job's overrides (the rule's ``params.overrides``) and ``extra``; ``job`` names its Hydra
    folder below ``hydra/<stage>/``.

    Hydra's run dir is quoted for Hydra's override grammar, which reads the ``~`` of our
    ``name~value`` folders as an operator otherwise.
    """
    args = [*extra, f'hydra.run.dir="{_SHELL.hydra_dir(stage, job)}"']
    threads = " ".join(f"{var}={{threads}}" for var in _THREAD_VARS)
    return (f"{threads} python -m aff.apps.{stage} {{params.overrides}} "
            + " ".join(shlex.quote(a) for a in args) + " > {log} 2>&1")


POINT_JOB = paths.point_name("{object_k}", "{bottleneck}")
POINT = PAT.point("{object_k}", "{bottleneck}")


def point_app(stage):
    """The app of a per-point stage, told its point through ordinary config keys."""
    return app(stage, "cluster.object_k={wildcards.object_k}", "ae.bottleneck={wildcards.bottleneck}",
               job=paths.point_name("{wildcards.object_k}", "{wildcards.bottleneck}"))


def uses_autoencoder(o):
    return o.cfg.cluster.space == "ae"


def grid(o):
    return [(k, b) for k in o.cfg.sweep.object_k for b in o.cfg.sweep.bottleneck]


# --- the HTML report: `snakemake --report results/<exp>/report.html` ---------------------
# Outputs a reader needs are marked with report(): a caption in workflow/report/<caption>.rst
# (relative to the rule files, as Snakemake resolves it), a category and subcategory for the
# report's index, and labels that line up the entries of one subcategory.

def for_report(files, entries, labels=None):
    """``files`` with those whose name is in ``entries`` (name -> (caption, category,
    subcategory)) marked for the report, the others unmarked."""
    marked = []
    for f in map(str, files):
        entry = entries.get(Path(f).name)
        marked.append(f if entry is None else report(f, caption=f"../report/{entry[0]}.rst", category=entry[1],
                                                       subcategory=entry[2], labels=labels))
    return marked


def point_labels(stage):
    """A sweep point's labels: object K and bottleneck, which group the sweep in the report's
    index; in a study also the variant, whose runs share the points."""
    def labels(wildcards):
        point = {"object K": wildcards.object_k, "bottleneck": wildcards.bottleneck}
        return {"variant": owner(stage, wildcards).paths.variant(stage), **point} if config.get("study") else point
    return labels


POINT_REPORT = {  # what a reader sees of every sweep point
    "table1_argmax.csv": ("table1", "Tables 1-5", "Table 1: argmax"),
    "table2_threshold_sets.csv": ("table2", "Tables 1-5", "Table 2: threshold sets"),
    "table3_action_object_tuples.csv": ("table3", "Tables 1-5", "Table 3: (action, object) given the effect"),
    "table4_missing_argmax.csv": ("table4", "Tables 1-5", "Table 4: missing information, argmax"),
    "table5_missing_threshold_sets.csv": ("table5", "Tables 1-5", "Table 5: missing information, threshold sets"),
    "cluster_quality.csv": ("cluster_quality", "Tables 1-5", "Cluster quality against the true types"),
    "latent_space.png": ("latent_space", "Figures", "Fig. 5: object categories in the latent space"),
    "threshold_curves.png": ("threshold_curves", "Figures", "Threshold curves"),
    "confusion_matrices.png": ("confusion_matrices", "Figures", "Confusion matrices"),
    "p_effect_given_object_action.png": ("p_effect", "Figures", "p(e | o, a)"),
    "effect_prototypes.png": ("effect_prototypes", "Figures", "Effect prototypes"),
    paths.CONFIG: ("point_config", "Configuration", "Every key a sweep point depends on"),
}


STRUCTURE_REPORT = {  # what a reader sees of every structure
    "edges.csv": ("structure_edges", "Structure learning", "Edge lists"),
    "dag.png": ("structure_dag", "Structure learning", "DAGs"),
}


# --- what the rules read: input functions of the job's wildcards ---------------------

def learn_point_inputs(wildcards):
    o = owner("learn_point", wildcards)
    latent = [o.paths.latent(wildcards.bottleneck)] if uses_autoencoder(o) else []
    return [o.paths.features, o.paths.effect_model, o.paths.effect_categories, *latent]


def evaluate_point_inputs(wildcards):
    o = owner("evaluate_point", wildcards)
    k, b = wildcards.object_k, wildcards.bottleneck
    return [o.paths.features, o.paths.effect_model, *o.paths.point(k, b).learned(),
            *[o.paths.shared_svm(name) for name in paths.SHARED_BASELINES], o.paths.svm_predictions,
            *([o.paths.latent(b)] if uses_autoencoder(o) else []),
            *([o.paths.store] if o.cfg.tracking.enabled else [])]


def plan_inputs(wildcards):
    o = owner("plan", wildcards)
    point = o.paths.point(o.cfg.plan.object_k, o.cfg.plan.bottleneck)
    return [o.paths.features, o.paths.effect_categories, o.paths.shared_svm("effect_from_object_action"),
            point.network, point.object_model, point.categories, o.paths.oracle,
            *([o.paths.ae_model(o.cfg.plan.bottleneck)] if uses_autoencoder(o) else []),
            *([o.paths.store] if o.cfg.tracking.enabled else [])]




# Which jobs of each stage the plan job waits for (plan_inputs reads their outputs).
_PLAN_WAITS_FOR = {
    "learn_autoencoder": lambda o, w: uses_autoencoder(o) and int(w.bottleneck) == o.cfg.plan.bottleneck,
    "learn_point": lambda o, w: (int(w.object_k), int(w.bottleneck)) == (o.cfg.plan.object_k, o.cfg.plan.bottleneck),
    "learn_effects": lambda o, w: True,
    "learn_svm": lambda o, w: True,
    "oracle": lambda o, w: True,
    "plan": lambda o, w: True,
}


def plan_first(stage):
    """``priority:`` of ``stage``'s jobs: 1 for those the plan job waits for, else 0, so that when
    more jobs are ready than run at once these go first. At about 2 minutes the plan job is
    the longest after the simulation: started behind most of the sweep, it ran its last 40 s
    alone, one core idle (docs/simulation-speed.md, "End to end against the issue's code, back
    to back"). Snakemake's own ``--prioritize plan`` does the same, but in a profile it breaks
    every other workflow run with that profile, which has no rule plan. In a study a folder's
    jobs follow the plan of the run that owns the folder (``owner``)."""
    return lambda wildcards: int(_PLAN_WAITS_FOR[stage](owner(stage, wildcards), wildcards))


# SLURM never sees `priority:`. It starts what it queues first in, first out (priority/basic)
# or by its own factors, and Snakemake queues every ready job at once: the 42 shard jobs went
# ahead of the oracle, and the plan's sweep point behind the others, so the plan job ran last,
# alone (README, "On a SLURM cluster"). `sbatch --nice=<n>` lowers a job's priority by n under
# either, and needs no privilege for n >= 0.
SLURM_NICE_LATER = 100  # SLURM's own default adjustment for `--nice` without a value
# A group job (the SLURM profile's `groups`) is one sbatch call: Snakemake refuses a string
# resource that differs between its members, so a member takes the nice of the job it rides in.
_RIDES_IN = {"featurize": "simulate", "evaluate_point": "learn_point"}


def slurm_nice(stage):
    """``slurm_extra`` of ``stage``'s jobs: ``--nice=0`` for the jobs the plan job waits for, the
    plan job and what rides in their group job, ``--nice=100`` for the rest. Unlike ``plan_first``
    it follows the plan of the invocation's first run (``PLAIN``) in every folder, so that the
    members of a group job agree also in a study whose runs share a sweep point but not its
    evaluation. Ignored by every executor but SLURM's."""
    waits = _PLAN_WAITS_FOR.get(_RIDES_IN.get(stage, stage))
    return lambda wildcards: f"--nice={0 if waits and waits(PLAIN, wildcards) else SLURM_NICE_LATER}"


def structure_inputs(wildcards):
    o = owner(structure_job, wildcards)
    return [o.paths.nodes, o.paths.node_states, *([o.paths.store] if o.cfg.tracking.enabled else [])]


DATASET_REPORT = {  # what a reader sees of a dataset's cross-validation
    "cv_scores.csv": ("dataset_scores", "Dataset", "Accuracy over the folds"),
    "cv_threshold_sets.csv": ("dataset_threshold_sets", "Dataset", "Threshold sets"),
    "cv_structures.csv": ("dataset_structures", "Dataset", "Structures"),
    "cv_edges.csv": ("dataset_edges", "Dataset", "Structures"),
    "cv_accuracy.png": ("dataset_accuracy", "Dataset", "Accuracy over the folds"),
    "cv_dags.png": ("dataset_dag", "Dataset", "Structures"),
}


def dataset_files(o):
    """The files an imported dataset is read from (its rule's inputs: a newer file reruns the import)."""
    from aff.datasets.files import specs, table_path

    contract = aff.config.dataset_contract(o.cfg)
    return [table_path(contract["dir"], spec) for spec in specs(contract).values()]


def dataset_sources(o):
    """The sha256 of each of those files (a rerun trigger of the import: a file replaced by
    another with an older date, as ``cp -p``, ``tar x`` or ``rsync -a`` leave it, is new data too)."""
    from aff.datasets.files import source_digests

    return source_digests(aff.config.dataset_contract(o.cfg))


def folds(o):
    return range(aff.config.dataset_contract(o.cfg)["folds"])


def check_dataset_files():
    """Before any job: the dataset's files exist and their headers have the contract's columns."""
    from aff.datasets.files import DatasetError, check_headers

    try:
        check_headers(aff.config.dataset_contract(PLAIN.cfg))
    except DatasetError as exc:
        raise WorkflowError(f"dataset {config['dataset']}: {exc}") from None


def study_members():
    """(variant, seed, metrics.json, closed_loop.csv or None) of every run at every point."""
    rows = []
    for variant, seed, o in RUNS:
        for label, (k, b) in member_points(variant, STUDY.points):
            rows.append((label, seed, o.paths.point(k, b).metrics, o.paths.closed_loop if STUDY.plan else None))
    return rows


def study_targets():
    return [STUDY_DIR / name for name in ("comparison.csv", "comparison.md", "comparison.png")]


def shared_files(o, bottlenecks):
    """What every sweep point of run ``o`` reads: the features, the effects, the shared SVMs and
    the autoencoders of ``bottlenecks``."""
    p = o.paths
    autoencoders = [f for b in bottlenecks for f in p.ae_files(b)] if uses_autoencoder(o) else []
    return [p.features, p.effect_model, p.effect_categories, *(p.shared_svm(name) for name in paths.SHARED_BASELINES),
            p.svm_predictions, *autoencoders]


def point_files(o, points):
    """What run ``o`` learns and evaluates at each of ``points``, (object_k, bottleneck) pairs."""
    return [f for k, b in points for f in (*o.paths.point(k, b).learned(), *o.paths.point(k, b).evaluated())]


def study_run_files():
    """Every file the study's runs make at its points (and for its planning), which the
    comparison is made from."""
    files = []
    for variant, _, o in RUNS:
        points = [point for _, point in member_points(variant, STUDY.points)]
        plan = o.cfg.plan
        bottlenecks = {b for _, b in points} | ({plan.bottleneck} if STUDY.plan else set())
        files += [*shared_files(o, sorted(bottlenecks)), *point_files(o, points)]
        if STUDY.plan:
            files += [*o.paths.point(plan.object_k, plan.bottleneck).learned(), o.paths.oracle, *o.paths.planning_files]
        if o.cfg.tracking.enabled:
            files.append(o.paths.store)
    return list(dict.fromkeys(files))


def final_targets():
    """What a plain run makes: the reports, and by name every file they link or are made from
    but the per-shard data (README, "Two cases are Snakemake's own"). Snakemake makes a
    missing file again only when something asks for it, and it removes a failed job's outputs:
    after a ``--forcerun`` that failed or was killed (which it does not remember), the points'
    files, the structures, the planning and the store's record were gone while the report
    (or a study's comparison) that is made from them stayed, and a plain run had nothing to do."""
    if config.get("study"):
        return [*study_targets(), *study_run_files()]
    p = PLAIN.paths
    store = [p.store] if PLAIN.cfg.tracking.enabled else []
    if config.get("dataset"):
        return [*(f for fold in folds(PLAIN) for f in p.fold_files(fold)), *p.cv_files, p.dataset_report, *store]
    cfg = PLAIN.cfg
    structures = [p.nodes, p.node_states, *(f for name in cfg.bn.structures for f in p.structure_files(name))]
    # summarize's outputs by name, not only report.md: a results folder from before an output
    # was added gets it on a plain rerun (Snakemake reruns a job for a missing output it is asked for)
    return [*shared_files(PLAIN, cfg.sweep.bottleneck), *point_files(PLAIN, grid(PLAIN)), *structures, p.oracle,
            *p.planning_files, *store, p.scene_figure, *p.feature_figures, p.summary, *p.sweep_heatmaps, p.software,
            p.report, p.planning_report, p.structure_report]
