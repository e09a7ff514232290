"""Evaluate one sweep point on the test split: read what learning wrote, ask the network
and the SVMs every question, write the tables, ``metrics.json`` and the figures.

Layout of the point folder ``<exp>/sweep/object_k~K/bottleneck~B/`` after this stage::

    tables/<name>.csv   Tables 1-5, network scores, calibration, confusion matrices,
                        cluster quality and contingency, effects per (object type, action)
    figures/<name>.png  latent space (Fig. 5), effect prototypes, threshold curves,
                        confusion matrices, p(e | o, a)
    metrics.json        flat numbers (written last: its presence means the point is done)
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
from tqdm import tqdm

from aff.data.atomic import write_text
from aff.data.shards import ACTIONS
from aff.evaluate import figures, metrics, queries, tables
from aff.learn.bayesnet import AffordanceNetwork, effect_table
from aff.learn.categories import kmeans_space, load_model, load_space_model
from aff.learn.inputs import action_index, effect_category_columns, object_columns, read_inputs
from aff.learn.svm import baseline_xy, load_baseline
from aff.paths import SHARED_BASELINES, ExperimentPaths, PointPaths, point_name

PathLike = str | os.PathLike

# question of the network -> the SVM baseline that answers it
SVM_FOR = {
    "effect": "effect_from_object_action",
    "object": "object_from_effect_action",
    "action": "action_from_object_effect",
    "effect_from_action": "effect_from_action",
    "effect_from_object": "effect_from_object",
}


@dataclass(frozen=True)
class EvalSettings:
    thresholds: tables.Thresholds
    curve_points: int
    calibration_bins: int
    log_loss_eps: float
    latent_views: Sequence[Sequence[float]]
    max_plot_points: int
    seed: int

    @classmethod
    def from_config(cls, eval_cfg: Mapping, seed: int) -> "EvalSettings":
        return cls(tables.Thresholds(list(eval_cfg["thresholds"]), list(eval_cfg["tuple_thresholds"]),
                                     list(eval_cfg["missing_thresholds"])),
                   eval_cfg["curve_points"], eval_cfg["calibration_bins"], eval_cfg["log_loss_eps"],
                   [list(v) for v in eval_cfg["latent_views"]], eval_cfg["max_plot_points"], seed)


@dataclass(frozen=True)
class PointInputs:
    """Where learning left what one point needs."""

    exp: ExperimentPaths
    object_k: int
    bottleneck: int
    space: str  # cluster.space: ae | pca | raw
    learn_inputs: Mapping  # the config's inputs section (object_set, vanished_effect), as learning read it

    @property
    def features(self) -> Path:
        return self.exp.features

    @property
    def point(self) -> PointPaths:
        return self.exp.point(self.object_k, self.bottleneck)

    @property
    def latent(self) -> Path:
        return self.exp.latent(self.bottleneck)

    def svm_path(self, name: str) -> Path:
        """The shared baselines are in the experiment's ``svm/``, the one that needs object categories in the point."""
        return self.exp.shared_svm(name) if name in SHARED_BASELINES else self.point.svm

    def required(self) -> list[Path]:
        paths = [self.features, self.point.categories, self.point.object_model, self.point.network]
        paths += [self.svm_path(name) for name in SVM_FOR.values()] + [self.exp.svm_predictions]
        paths.append(self.latent if self.space == "ae" else self.point.object_space)
        return paths

    def check(self) -> None:
        missing = [str(p) for p in self.required() if not p.is_file()]
        if missing:
            raise FileNotFoundError(f"evaluation inputs missing (run the learning stages first): {missing}")


def _rows(inputs: PointInputs) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """All rows of the features (learning columns), their categories and their ground
    truth, aligned row by row."""
    features = read_inputs(inputs.features, inputs.learn_inputs)
    truth = pd.read_parquet(inputs.features, columns=["interaction_id", "object_type"])
    categories = pd.read_parquet(inputs.point.categories)
    ids = features["interaction_id"]
    if not ids.isin(categories["interaction_id"]).all():
        raise ValueError(f"{inputs.point.categories}: lacks rows of {inputs.features}; "
                         "rerun the learning stage of this point")
    if not (features["split"] == "test").any():
        raise ValueError(f"{inputs.features}: no rows with split == 'test'; the tables need a test split")
    categories = categories.drop(columns=["split"]).set_index("interaction_id").reindex(ids).reset_index()
    truth = truth.set_index("interaction_id").reindex(ids).reset_index()
    return features, categories, truth


def _shared_predictions(inputs: PointInputs, test_features: pd.DataFrame) -> pd.DataFrame:
    """learn_svm's predictions of the shared baselines for the test rows, in their order."""
    path = inputs.exp.svm_predictions
    predictions = pd.read_parquet(path)
    if predictions["interaction_id"].tolist() != test_features["interaction_id"].tolist():
        raise ValueError(f"{path}: not the test rows of {inputs.features}; rerun learn_svm")
    for name in SHARED_BASELINES:
        load_baseline(inputs.svm_path(name), inputs.learn_inputs)   # a ConfigError if trained with other inputs
    return predictions[list(SHARED_BASELINES)]


def _latent(inputs: PointInputs, features: pd.DataFrame) -> tuple[np.ndarray, str]:
    """The object space as the point's K-means saw it (standardised when ``cluster.standardize``)."""
    if inputs.space == "ae":
        latent = pd.read_parquet(inputs.latent).set_index("interaction_id")
        z_cols = [c for c in latent.columns if c.startswith("z_")]
        z, name = latent.reindex(features["interaction_id"])[z_cols].to_numpy(dtype=float), "autoencoder latent space"
    else:
        model = load_space_model(inputs.point.object_space, inputs.learn_inputs["object_set"])
        z, name = model.transform(features[object_columns(features)].to_numpy(dtype=float)), f"{inputs.space} object space"
    kmeans = load_model(inputs.point.object_model)
    scaled = kmeans_space(kmeans, z)
    return scaled, (f"{name}, standardised" if scaled is not z else name)


def ground_truth_tables(categories: pd.DataFrame, truth: pd.DataFrame, actions: np.ndarray) -> dict[str, pd.DataFrame]:
    """What the paper could not measure: categories against the simulator's object types.

    On every row, train and test: the categories never saw the types, so the train rows
    are as fair a check as the test rows, and there are more of them.
    """
    quality = metrics.cluster_quality(categories["object_category"].to_numpy(), truth["object_type"].to_numpy())
    quality["n_rows"] = float(len(categories))
    contingency = pd.crosstab(categories["object_category"].rename("object_category"),
                              truth["object_type"].rename("object_type"))
    effects = pd.crosstab([truth["object_type"].rename("object_type"),
                           pd.Series(np.asarray(ACTIONS)[actions], name="action")],
                          categories["effect_category"].rename("effect_category"))
    return {
        "cluster_quality": pd.DataFrame([{"metric": k, "value": v} for k, v in quality.items()]),
        "object_contingency": contingency.reset_index(),
        "effects_by_type_action": effects.reset_index(),
    }


def evaluate_point(inputs: PointInputs, out_dir: PathLike, settings: EvalSettings) -> tuple[dict[str, float],
                                                                                         dict[str, pd.DataFrame]]:
    """Compute and write the point's tables and figures; return (metrics, tables).

    ``metrics.json`` is *not* written here: the caller writes it (``write_metrics``) once
    everything else, tracking included, has succeeded.
    """
    inputs.check()
    out = PointPaths(Path(out_dir))
    progress = tqdm(total=4, desc=f"evaluate {point_name(inputs.object_k, inputs.bottleneck)}", file=sys.stderr)
    all_features, all_categories, all_truth = _rows(inputs)
    all_actions = action_index(all_features)
    test = (all_features["split"] == "test").to_numpy()
    features, categories = all_features[test].reset_index(drop=True), all_categories[test].reset_index(drop=True)
    rows = {"object": categories["object_category"].to_numpy(np.int64), "action": all_actions[test],
            "effect": categories["effect_category"].to_numpy(np.int64)}
    network = AffordanceNetwork.load(inputs.point.network)
    answers = queries.ask(network, rows)
    tuples = queries.ask_tuples(network, rows)
    progress.update()

    shared = _shared_predictions(inputs, features)
    svm = {}
    for question, name in SVM_FOR.items():
        X, y = baseline_xy(name, features, categories, object_set=inputs.learn_inputs["object_set"])
        predicted = shared[name] if name in shared else load_baseline(inputs.svm_path(name), inputs.learn_inputs).predict(X)
        svm[question] = (y, np.asarray(predicted, dtype=np.int64))
    progress.update()

    point_tables = tables.point_tables(answers, tuples, svm, settings.thresholds, settings.calibration_bins,
                                       settings.log_loss_eps)
    point_tables.update(ground_truth_tables(all_categories, all_truth, all_actions))
    for name, table in point_tables.items():
        keep_index = name.startswith("confusion_")
        write_text(table.to_csv(index=keep_index), out.table(name))
    flat = tables.flat_metrics(point_tables)
    quality = point_tables["cluster_quality"].set_index("metric")["value"]
    flat.update({f"object_{k}": float(v) for k, v in quality.items() if k != "n_rows"})
    flat["n_test"] = float(len(features))
    progress.update()

    fig_dir = out.figures_dir
    # the figures describe the categories, so they show every row (subsampled), not only the test split
    latent, space_name = _latent(inputs, all_features)
    figures.latent_space(latent, all_categories["object_category"].to_numpy(), all_truth["object_type"].to_numpy(),
                         settings.latent_views, fig_dir / "latent_space.png", settings.max_plot_points, settings.seed,
                         space_name)
    figures.effect_prototypes(all_features[effect_category_columns()], all_categories["effect_category"].to_numpy(),
                              fig_dir / "effect_prototypes.png")
    svm_accuracy = {q: metrics.accuracy(*svm[q]) for q in queries.FULL_QUESTIONS}
    curve = np.linspace(0.0, 1.0, settings.curve_points, endpoint=False)
    figures.threshold_curves(answers, svm_accuracy, curve, settings.thresholds.sets, fig_dir / "threshold_curves.png")
    figures.confusion_matrices(point_tables, queries.FULL_QUESTIONS, fig_dir / "confusion_matrices.png", ACTIONS)
    table = effect_table(network, network.cardinality["object"], network.cardinality["action"])
    figures.effect_heatmap(table, ACTIONS, fig_dir / "p_effect_given_object_action.png")
    progress.update()
    progress.close()
    return flat, point_tables


def write_metrics(values: Mapping[str, float], out_dir: PathLike) -> Path:
    path = PointPaths(Path(out_dir)).metrics
    write_text(json.dumps(dict(sorted(values.items())), indent=1, allow_nan=True), path)
    return path


def model_artifacts(inputs: PointInputs) -> list[tuple[Path, str]]:
    """(local path, MLflow artifact folder) of every model the point's numbers came from."""
    point, exp = inputs.point, inputs.exp
    files = [(path, "models/point") for path in
             (point.network, point.object_model, point.categories, point.config, point.object_space, point.svm)]
    files += [(inputs.svm_path(name), "models/svm") for name in SHARED_BASELINES]
    files += [(exp.effect_model, "models/effects")]
    if inputs.space == "ae":
        files += [(path, "models/autoencoder") for path in (exp.ae_model(inputs.bottleneck), exp.ae_loss(inputs.bottleneck))]
    return [(p, a) for p, a in files if p.is_file()]
