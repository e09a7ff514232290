"""The learned models of one sweep point, as one-step models for the planner.

Reads what the learning stages wrote (``aff.paths``): the effect categories, the
object categoriser (K-means on the object space: autoencoder latent, PCA or raw), the
network, and the SVM effect predictor of [29] (baseline ``effect_from_object_action``).
Each branch's effect vector (``aff.plan.model``) is a mean 43-d effect on the train split,
read through ``inputs.vanished_effect``. States stay 43-d: the object-space models apply
``inputs.object_set`` themselves, and ``svm_predict`` applies it to the SVM's inputs.
Models fitted on other ``inputs`` than the config's are refused (ConfigError). The models plan
with the robot's actions (``sim.actions``) alone. ``load_point`` reads all of it once;
``LearnedPoint.one_step`` builds each one-step model (``plan.models``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from aff.config import require
from aff.data.shards import ACTIONS
from aff.learn.bayesnet import AffordanceNetwork
from aff.learn.categories import load_model, load_space_model, nearest_centre
from aff.learn.inputs import action_index, effect_columns, object_columns, object_state_view, read_inputs, train_mask
from aff.learn.svm import load_baseline
from aff.paths import ExperimentPaths, required
from aff.plan.actions import repertoire
from aff.plan.goals import FeatureLayout
from aff.plan.model import (
    BoostedProba,
    DeterministicModel,
    InView,
    Local,
    Memoized,
    NearestEffects,
    NetworkModel,
    OneStepModel,
    Released,
    conditioned_effects,
    effect_prototypes,
    rest_ceiling,
    seen_extent,
)
from aff.schema import LOCAL_MODELS, PARTICLE_MODELS, PLAN_MODELS

SVM_BASELINE = "effect_from_object_action"


@dataclass
class LearnedModels:
    network: AffordanceNetwork
    network_model: OneStepModel
    svm_model: OneStepModel
    layout: FeatureLayout
    features: pd.DataFrame  # the learning columns of features.parquet


def object_categorizer(exp: ExperimentPaths, object_k: int, bottleneck: int, space: str, object_set: str = "all"):
    """states (n, 43) -> object categories (n,), as the sweep point assigned them (object
    features of ``object_set``, standardised first when the point's K-means is)."""
    point = exp.point(object_k, bottleneck)
    kmeans = load_model(required(point.object_model, f"learn_point (object_k={object_k}, "
                                                     f"bottleneck={bottleneck})"))
    if space == "ae":
        from aff.learn.autoencoder import AutoencoderEmbedding

        embed = AutoencoderEmbedding.load(required(exp.ae_model(bottleneck),
                                                   f"learn_autoencoder (bottleneck={bottleneck})"),
                                          object_set).transform
    else:
        embed = load_space_model(required(point.object_space, "learn_point"), object_set).transform
    nearest = nearest_centre(kmeans)

    def categorize(states: np.ndarray) -> np.ndarray:
        return nearest(embed(np.asarray(states, dtype=np.float64)))

    return categorize


@dataclass
class LearnedPoint:
    """What one sweep point learned, loaded once; ``one_step`` builds each one-step model of it."""

    network: AffordanceNetwork
    layout: FeatureLayout
    features: pd.DataFrame  # the learning columns of features.parquet
    effect_labels: np.ndarray  # effect category of every row of ``features``
    object_categories: Path  # the point's categories.parquet (read by the conditioned model)
    categorize: Callable[[np.ndarray], np.ndarray]
    svm_predict: Callable[[np.ndarray, np.ndarray], np.ndarray]  # (states, indices into ACTIONS)
    object_k: int
    actions: tuple[str, ...]  # what the robot can do, in ACTIONS order (aff.plan.actions.repertoire)

    def starts(self) -> np.ndarray:
        """Every row's start state (its init features in the layout's order), as the models see them."""
        return self.features[[f"init_{n}" for n in self.layout.names]].to_numpy(dtype=np.float64)

    def one_step(self, model: str = "paper", plan=None) -> LearnedModels:
        """The network and SVM one-step models of ``model`` (one of ``aff.schema.PLAN_MODELS``).
        The models beyond the paper's read the ``plan`` config section: ``conditioned`` its
        ``min_branch_count`` and ``visible_min`` (``aff.plan.model.InView``, over the train split's
        ``seen_extent``; a held object released first, ``aff.plan.model.Released``), ``local`` these and ``neighbours`` and ``prior_weight``
        (``aff.plan.model.Local``), ``particles`` all of these and ``particles``, ``boosted`` all of
        these and ``boosted_actions`` (``aff.plan.model.BoostedProba``, for the network: the SVM
        plans with its own single category, as under ``particles``)."""
        if model not in PLAN_MODELS:
            raise ValueError(f"plan model {model!r} unknown; expected one of {list(PLAN_MODELS)}")
        if model != "paper" and plan is None:
            raise ValueError(f"plan model {model!r} needs the plan config section (min_branch_count, visible_min, ...)")
        df, names = self.features, self.layout.names
        n_effects = self.network.cardinality["effect"]
        train = train_mask(df)
        train_effects = df.loc[train, effect_columns(df)].to_numpy(dtype=np.float64)
        train_labels = self.effect_labels[train]
        # the models' action axis is the robot's actions; the network's and the SVM's are ACTIONS
        action_states = np.array([ACTIONS.index(a) for a in self.actions])
        position = np.full(len(ACTIONS), -1)
        position[action_states] = np.arange(len(action_states))
        train_actions = position[action_index(df)[train]]
        if (train_actions < 0).any():
            raise ValueError(f"train interactions of actions outside sim.actions {list(self.actions)}: the features "
                             "are not of this configuration's simulation")
        if model == "paper":
            effects = effect_prototypes(train_effects, train_labels, n_effects)
        else:
            objects = (pd.read_parquet(required(self.object_categories, "learn_point"))
                       .set_index("interaction_id")["object_category"].reindex(df["interaction_id"]))
            if objects.isna().any():
                raise ValueError(f"{self.object_categories}: no object category for some interactions; "
                                 "rerun learn_point")
            train_objects = objects.to_numpy(dtype=np.int64)[train]
            effects = conditioned_effects(train_effects, train_labels, train_objects, train_actions, self.object_k,
                                          len(self.actions), n_effects, plan.min_branch_count)
        keep = model != "paper"
        network_model = NetworkModel.from_network(self.network, self.object_k, self.categorize, effects, self.actions,
                                                  keep, action_states)
        svm_model = DeterministicModel(lambda s, a: self.svm_predict(s, action_states[a]), effects, self.actions,
                                       self.categorize, keep)
        if model == "paper":
            return LearnedModels(network=self.network, network_model=Memoized(network_model),
                                 svm_model=Memoized(svm_model), layout=self.layout, features=df)
        # learning reads init and effect columns: final = init + effect (the vanished-effect
        # views change only the rows whose object vanished, which seen_extent leaves out)
        init = self.starts()[train]
        final = init + df.loc[train, [f"effect_{n}" for n in names]].to_numpy(dtype=np.float64)
        if model in LOCAL_MODELS:
            # on the data read; the workflow checks the simulation's plan at snakemake -n (check_planned_split)
            fewest = int(np.bincount(train_actions, minlength=len(self.actions)).min())
            require(plan.neighbours <= fewest, "plan.neighbours", plan.neighbours,
                    f"at most {fewest}, the train interactions of the action with the fewest (the {model} "
                    "model's nearest neighbours are of the same action)")
            near = NearestEffects.fit(init, train_effects, train_labels, train_actions, len(self.actions),
                                      n_effects, plan.neighbours)
            particles = plan.particles if model in PARTICLE_MODELS else 0
            boosted = (BoostedProba.fit(init, train_labels, train_actions,
                                        {self.actions.index(a): a for a in plan.boosted_actions}, n_effects)
                       if model == "boosted" else None)
            network_model = Local(network_model, near, plan.prior_weight, particles, boosted)
            svm_model = Local(svm_model, near, None, particles)
        extent = seen_extent(init, final, self.layout, plan.visible_min)
        ceiling = rest_ceiling(init, self.layout, plan.visible_min)
        network_model, svm_model = (InView(Released(Memoized(m), self.layout, ceiling), self.layout, extent,
                                           plan.visible_min)
                                    for m in (network_model, svm_model))
        return LearnedModels(network=self.network, network_model=network_model, svm_model=svm_model,
                             layout=self.layout, features=df)


def load_plan_point(exp: ExperimentPaths, cfg) -> LearnedPoint:
    """The sweep point the planner plans at (``plan.object_k``, ``plan.bottleneck``), in the config's space and inputs."""
    return load_point(exp, cfg.plan.object_k, cfg.plan.bottleneck, cfg.cluster.space, cfg.inputs,
                      repertoire(cfg.sim.actions))


def load_point(exp: ExperimentPaths, object_k: int, bottleneck: int, space: str, inputs,
               actions: tuple[str, ...]) -> LearnedPoint:
    """The sweep point's learned models for the planner; ``inputs`` is the config's inputs section,
    ``actions`` the robot's (``sim.actions``, in ``ACTIONS`` order)."""
    features = exp.features
    df = read_inputs(features, inputs)
    names = tuple(c.removeprefix("init_") for c in object_columns(df))
    effects_path = required(exp.effect_categories, "learn_effects")
    categories = pd.read_parquet(effects_path).set_index("interaction_id")["effect_category"]
    labels = categories.reindex(df["interaction_id"])
    if labels.isna().any():
        raise ValueError(f"{effects_path}: no effect category for some interactions of {features}; "
                         "rerun the effects stage")
    point = exp.point(object_k, bottleneck)
    network = AffordanceNetwork.load(required(point.network, "learn_point"))
    categorize = object_categorizer(exp, object_k, bottleneck, space, inputs["object_set"])
    svm = load_baseline(required(exp.shared_svm(SVM_BASELINE), "learn_svm"), inputs)
    one_hot = np.eye(len(ACTIONS))
    object_set = inputs["object_set"]

    def svm_predict(states: np.ndarray, actions: np.ndarray) -> np.ndarray:
        # the baseline's inputs: object features of inputs.object_set, then the one-hot action (aff.learn.svm)
        return svm.predict(np.hstack([object_state_view(states, object_set), one_hot[actions]]))

    return LearnedPoint(network=network, layout=FeatureLayout(names), features=df,
                        effect_labels=labels.to_numpy(dtype=np.int64), object_categories=point.categories,
                        categorize=categorize, svm_predict=svm_predict, object_k=object_k, actions=tuple(actions))
