"""Every file the pipeline reads or writes, in one place (the Snakefile's rules and every app).

Light on purpose: the Snakefile imports it at parse time, so nothing here imports numpy,
torch, scikit-learn or pgmpy. The inputs are ``paths.results`` and ``exp_name`` of the
config; everything else is derived here:

``<results>/<exp_name>/``  (:class:`ExperimentPaths`)

- ``shards/<i>.parquet``, ``features/<i>.parquet`` (one shard's features, no split yet),
  ``features.parquet`` (all of them, with the split), ``figures/``: the data, shared by every
  learning run of the experiment
- ``effects/``, ``ae/bottleneck~B/``, ``svm/``, ``sweep/object_k~K/bottleneck~B/``
  (:class:`PointPaths`), ``sweep_summary.csv``, ``sweep_figures/``, ``report.md``, ``planning/``: what
  learning, evaluation and planning make of the data
- ``structure/``: the factored network's nodes, one folder per structure, their comparison
- an imported dataset's ``trials.parquet``, ``folds/fold~F/``, ``cv_*`` and ``cv_report.md``
- ``tracking/store.json``, ``logs/``, ``benchmarks/``, ``hydra/``: bookkeeping
- ``variants/<name>/``: the same layout for the stages that a variant of the run changes
  (``aff.variants``); ``ExperimentPaths.roots`` says which
- ``studies/<study>/``: a study's comparison of variants and seeds

Directory arguments may be Snakemake wildcards (``point("{object_k}", "{bottleneck}")``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

# --- file names ---------------------------------------------------------------------
FEATURES = "features.parquet"
SHARD_FEATURES_DIR = "features"
EFFECT_MODEL = "effect_kmeans.joblib"
EFFECT_CATEGORIES = "effect_categories.parquet"
SVM_PREDICTIONS = "test_predictions.parquet"
AE_MODEL = "autoencoder.pt"
AE_LOSS = "loss.csv"
LATENT = "latent.parquet"
CATEGORIES = "categories.parquet"
OBJECT_MODEL = "object_kmeans.joblib"
OBJECT_SPACE = "object_space.joblib"  # pca/raw spaces only
NETWORK = "network.json"
CONFIG = "config.yaml"
METRICS = "metrics.json"
TABLES_DIR = "tables"
FIGURES_DIR = "figures"
SUMMARY = "sweep_summary.csv"
REPORT = "report.md"
STORE = "tracking/store.json"
CLOSED_LOOP = "closed_loop.csv"  # success per goal and policy
PLANNING_FILES = ("search.csv", "episodes.csv", CLOSED_LOOP)
PLANNING_REPORT = "planning.md"  # written last by the planning stage
ORACLE = "oracle.csv"  # the oracle and the fixed policy per closed-loop scene (the oracle stage)
SOFTWARE = "software.csv"  # the environment summarize ran in (aff.versions.environment)
SWEEP_FIGURES_DIR = "sweep_figures"
# The sweep's heat maps over object K x bottleneck (summary column -> what it measures), drawn by
# summarize; here so the Snakefile names their files without importing matplotlib.
SWEEP_HEATMAPS = {
    "bn_effect_acc": "network effect accuracy (Table 1)",
    "bn_object_acc": "network object accuracy (Table 1)",
    "bn_action_acc": "network action accuracy (Table 1)",
    "object_nmi": "object categories against the true types (NMI)",
    "tuple_acc_p0.25": "true (action, object) tuple in the set at p > 0.25 (Table 3)",
}
# The structure stages (aff.learn.structure): the factored network's node table once, then one
# folder per structure, then the comparison.
STRUCTURE_DIR = "structure"
NODES = "nodes.parquet"  # interaction_id, split and one integer column per node
NODE_STATES = "nodes.json"  # per node: its role and what each state means
STRUCTURE_DAG = "dag.png"
STRUCTURE_FILES = {  # file -> what it holds (the report's captions say more)
    "edges.csv": "the DAG's edges (source, target)",
    STRUCTURE_DAG: "the DAG",
    "metrics.json": "parameters, test log-likelihood, accuracies, search time",
}
STRUCTURE_COMPARISON = "comparison.csv"
STRUCTURE_REPORT = "structure.md"  # written last by compare_structures


def structure_stage(name: Any) -> str:
    """The stage of structure ``name``'s job (of the rule ``learn_structure``; ``aff.config.STAGES``):
    each structure reads its own keys, and so has its own folder in a variant."""
    return f"learn_structure/{name}"


# An imported dataset (aff.datasets): its canonical table, one folder per cross-validation fold,
# the summary over the folds.
TRIALS = "trials.parquet"
FOLDS_DIR = "folds"
FOLD_TABLES = ("scores", "threshold_sets", "calibration", "structures", "edges")  # <name>.csv in a fold's folder
FOLD_NODES = "nodes.json"  # per node: its role and what each of its states means
CV_REPORT = "cv_report.md"  # written last by summarize_dataset
CV_FILES = {  # the summary's files (file -> what it holds; the report's captions say more)
    "cv_scores.csv": "accuracy of every question, target and method: mean and sd over the folds, each fold",
    "cv_threshold_sets.csv": "the network's threshold sets: hit rate and set size, mean and sd over the folds",
    "cv_structures.csv": "each structure's edges, parameters and test log-likelihood, mean and sd over the folds",
    "cv_edges.csv": "every edge of each structure's networks and in how many folds it was found",
    "cv_accuracy.png": "accuracy per question and method, mean and sd over the folds",
    "cv_dags.png": "each structure's edges found in at least half of the folds",
}
SCENE_FIGURE = "scene.png"
FEATURE_FIGURES = ("features_cylinder.png", "features_by_object.png")

# The SVM baselines that never see object categories, so are fitted once per experiment
# (aff.learn.svm.BASELINES defines all five); here so the Snakefile names their files
# without importing scikit-learn.
SHARED_BASELINES = ("effect_from_object_action", "action_from_object_effect", "effect_from_action",
                    "effect_from_object")
POINT_BASELINE = "object_from_effect_action"

# What evaluate_point writes into a point's tables/ and figures/ (figure -> its caption in the report).
_QUESTIONS = ("effect", "object", "action", "effect_from_action", "effect_from_object")
POINT_TABLES = (
    "table1_argmax", "table2_threshold_sets", "table3_action_object_tuples", "table4_missing_argmax",
    "table5_missing_threshold_sets", "network_scores", "calibration",
    *(f"confusion_{method}_{q}" for q in _QUESTIONS for method in ("bn", "svm")),
    "cluster_quality", "object_contingency", "effects_by_type_action",
)
POINT_FIGURES = {
    "latent_space.png": "Fig. 5: object categories in the latent space, several views; bottom row by true object type",
    "effect_prototypes.png": "effect category prototypes (mean non-shape effect per category)",
    "threshold_curves.png": "threshold sets: hit rate and set size against the threshold, SVM as a point",
    "confusion_matrices.png": "confusion matrices, network and SVM",
    "p_effect_given_object_action.png": "p(e | o, a) of the network",
}


def required(path: Any, stage: str) -> Path:
    """``path``, a file that ``stage`` writes; FileNotFoundError naming the stage to run first
    where it is missing."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: missing; run the {stage} stage first")
    return path


def svm_file(name: str) -> str:
    return f"svm_{name}.joblib"


def point_name(object_k: Any, bottleneck: Any) -> str:
    """A sweep point's folder below ``sweep/`` (also its MLflow run name and Hydra/log subfolder)."""
    return f"object_k~{object_k}/bottleneck~{bottleneck}"


def _job(name: str, sub: Any) -> str:
    return name if sub is None else f"{name}/{sub}"


def _below(root: str, *parts: str, doc: str | None = None) -> property:
    """A path property: ``parts`` below the instance's path attribute ``root``."""
    return property(lambda self: Path(getattr(self, root), *parts), doc=doc)


def _in(stage: str, *parts: str, doc: str | None = None) -> property:
    """A path property: ``parts`` below the folder that ``stage`` writes into."""
    return property(lambda self: Path(self.root(stage), *parts), doc=doc)


@dataclass(frozen=True)
class PointPaths:
    """The files of one sweep point ``sweep/object_k~K/bottleneck~B/``: what learn_point
    writes below ``dir``, what evaluate_point writes below ``eval_dir`` (the same folder
    unless only the evaluation is a variant)."""

    dir: Path
    eval_dir: Path | None = None

    categories = _below("dir", CATEGORIES)
    object_model = _below("dir", OBJECT_MODEL)
    object_space = _below("dir", OBJECT_SPACE)
    network = _below("dir", NETWORK)
    svm = _below("dir", svm_file(POINT_BASELINE), doc="SVM (b), the one baseline that needs the point's categories.")
    config = _below("dir", CONFIG)

    @property
    def evaluated_dir(self) -> Path:
        return self.eval_dir if self.eval_dir is not None else self.dir

    tables_dir = _below("evaluated_dir", TABLES_DIR)
    figures_dir = _below("evaluated_dir", FIGURES_DIR)
    metrics = _below("evaluated_dir", METRICS,
                     doc="Written last by evaluate_point: its presence says the point is evaluated.")

    def table(self, name: str) -> Path:
        return self.tables_dir / f"{name}.csv"

    def learned(self) -> list[Path]:
        """Every file learn_point writes (``object_space`` only for pca/raw spaces, so not here)."""
        return [self.categories, self.object_model, self.network, self.svm, self.config]

    def evaluated(self) -> list[Path]:
        """Every file evaluate_point writes, ``metrics.json`` last."""
        return ([self.table(name) for name in POINT_TABLES] + [self.figures_dir / name for name in POINT_FIGURES]
                + [self.metrics])


@dataclass(frozen=True)
class ExperimentPaths:
    """Every path of one run of an experiment ``<results>/<exp_name>/``.

    ``roots`` maps a stage (``aff.config.STAGES``) to the folder it writes into when that is
    not the experiment folder: a variant folder (``aff.variants``). Each path below belongs
    to the stage that writes it, so a variant changes nothing but ``roots``.
    """

    exp_dir: Path
    roots: Mapping[str, Path] = field(default_factory=dict)

    @classmethod
    def from_config(cls, cfg) -> "ExperimentPaths":
        """The experiment's own run (no variant)."""
        return cls(Path(cfg.paths.results) / cfg.exp_name)

    @classmethod
    def of_run(cls, run) -> "ExperimentPaths":
        """The paths of an ``aff.variants.Run``: its stages in their own folders."""
        return cls(run.exp_dir, {stage: run.root(stage) for stage in run.stage_overrides})

    def root(self, stage: str) -> Path:
        return Path(self.roots.get(stage, self.exp_dir))

    def variant(self, stage: str) -> str:
        """The variant ``stage`` writes for: its folder's name below ``variants/``, ``base`` when
        it writes into the experiment folder (also the variant's MLflow param and tag)."""
        from aff.variants import BASE

        root = self.root(stage)
        return BASE if root == Path(self.exp_dir) else root.name

    # --- the data -------------------------------------------------------------------
    shards_dir = _in("simulate", "shards")
    shard_features_dir = _in("featurize", SHARD_FEATURES_DIR)
    features = _in("gather_features", FEATURES)
    scene_figure = _in("scene_figure", FIGURES_DIR, SCENE_FIGURE)

    def shard(self, i: Any) -> Path:
        return self.shards_dir / f"{i}.parquet"

    def shard_features(self, i: Any) -> Path:
        """Shard ``i``'s rows of the features table, without the split (the featurize stage)."""
        return self.shard_features_dir / f"{i}.parquet"

    feature_figures_dir = _in("feature_figures", FIGURES_DIR)

    @property
    def feature_figures(self) -> list[Path]:
        return [self.feature_figures_dir / name for name in FEATURE_FIGURES]

    # --- what learning, evaluation and planning make of the data ----------------------
    effects_dir = _in("learn_effects", "effects")
    effect_model = _in("learn_effects", "effects", EFFECT_MODEL)
    effect_categories = _in("learn_effects", "effects", EFFECT_CATEGORIES)
    svm_dir = _in("learn_svm", "svm")
    svm_predictions = _in("learn_svm", "svm", SVM_PREDICTIONS,
                          doc="The shared baselines' predictions for the test rows, one column each: the same "
                              "at every sweep point, so evaluate_point reads them instead of predicting.")
    summary = _in("summarize", SUMMARY)
    sweep_figures_dir = _in("summarize", SWEEP_FIGURES_DIR)
    software = _in("summarize", SOFTWARE)
    report = _in("summarize", REPORT, doc="Written last by summarize: its presence says the sweep is summarised.")
    planning_dir = _in("plan", "planning")
    planning_report = _in("plan", "planning", PLANNING_REPORT)
    closed_loop = _in("plan", "planning", CLOSED_LOOP)
    oracle = _in("oracle", "planning", ORACLE)

    nodes = _in("factor_nodes", STRUCTURE_DIR, NODES)
    node_states = _in("factor_nodes", STRUCTURE_DIR, NODE_STATES)
    structure_comparison = _in("compare_structures", STRUCTURE_DIR, STRUCTURE_COMPARISON)
    structure_report = _in("compare_structures", STRUCTURE_DIR, STRUCTURE_REPORT)

    def structure_dir(self, name: Any) -> Path:
        """One structure's folder (``bn.structure``): STRUCTURE_FILES."""
        return self.root(structure_stage(name)) / STRUCTURE_DIR / str(name)

    def structure_files(self, name: Any) -> list[Path]:
        return [self.structure_dir(name) / f for f in STRUCTURE_FILES]

    def ae_dir(self, bottleneck: Any) -> Path:
        return self.root("learn_autoencoder") / "ae" / f"bottleneck~{bottleneck}"

    def ae_model(self, bottleneck: Any) -> Path:
        return self.ae_dir(bottleneck) / AE_MODEL

    def ae_loss(self, bottleneck: Any) -> Path:
        return self.ae_dir(bottleneck) / AE_LOSS

    def latent(self, bottleneck: Any) -> Path:
        return self.ae_dir(bottleneck) / LATENT

    def ae_files(self, bottleneck: Any) -> list[Path]:
        """Every file learn_autoencoder writes for one bottleneck."""
        return [self.ae_model(bottleneck), self.ae_loss(bottleneck), self.latent(bottleneck)]

    def shared_svm(self, name: str) -> Path:
        """One of the SHARED_BASELINES."""
        return self.svm_dir / svm_file(name)

    def point(self, object_k: Any, bottleneck: Any) -> PointPaths:
        name = point_name(object_k, bottleneck)
        return PointPaths(self.root("learn_point") / "sweep" / name, self.root("evaluate_point") / "sweep" / name)

    def sweep_heatmap(self, metric: str) -> Path:
        """One of the SWEEP_HEATMAPS."""
        return self.sweep_figures_dir / f"{metric}.png"

    @property
    def sweep_heatmaps(self) -> list[Path]:
        return [self.sweep_heatmap(metric) for metric in SWEEP_HEATMAPS]

    @property
    def planning_files(self) -> list[Path]:
        return [self.planning_dir / name for name in PLANNING_FILES]

    # --- an imported dataset -----------------------------------------------------------
    trials = _in("import_dataset", TRIALS, doc="The canonical table, with each row's fold.")

    def fold_dir(self, fold: Any) -> Path:
        return self.root("dataset_fold") / FOLDS_DIR / f"fold~{fold}"

    def fold_files(self, fold: Any) -> list[Path]:
        """Every file of one fold, ``metrics.json`` (written last) at the end."""
        folder = self.fold_dir(fold)
        return [*(folder / f"{name}.csv" for name in FOLD_TABLES), folder / FOLD_NODES, folder / METRICS]

    @property
    def cv_files(self) -> list[Path]:
        return [self.root("summarize_dataset") / name for name in CV_FILES]

    dataset_report = _in("summarize_dataset", CV_REPORT, doc="Written last by summarize_dataset.")

    # --- bookkeeping ------------------------------------------------------------------
    store = _in("track_init", STORE, doc="The MLflow store's uri and experiment id, written once by track_init.")

    def log(self, job: str, sub: Any = None) -> Path:
        return self.root(job) / "logs" / f"{_job(job, sub)}.log"

    benchmarks_dir = _below("exp_dir", "benchmarks", doc="The experiment's own run's job benchmarks.")

    def benchmark(self, job: str, sub: Any = None) -> Path:
        """Snakemake's time and memory of a job (benchmarks/bench_pipeline.py reads them)."""
        return self.root(job) / "benchmarks" / f"{_job(job, sub)}.tsv"

    def hydra_dir(self, job: str, sub: Any = None) -> Path:
        """Hydra's own output folder of a job (its resolved config and log)."""
        return self.root(job) / "hydra" / _job(job, sub)
