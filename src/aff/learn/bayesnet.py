"""The affordance Bayesian network O -> E <- A (paper Fig. 2 and eqs. 3-10).

Variables (``VARIABLES``) and their integer states:

- ``object``: object category 0..K-1 (K-means on the latent codes),
- ``action``: 0..3 in the order of ``aff.data.shards.ACTIONS`` (names accepted in evidence),
- ``effect``: effect category 0..E-1 (K-means on the non-shape effect features).

Usage::

    net = AffordanceNetwork(object_k=7, effect_k=5, estimator="bayes").fit(df)
    net.cardinality                                  # {"object": 7, "action": 4, "effect": 5}
    net.query("effect", {"object": o, "action": a})  # p(e|o,a), shape (n, 5)
    net.query("action", {"object": o, "effect": e})  # p(a|o,e), shape (n, 4)
    net.query(("action", "object"), {"effect": e})   # p(a,o|e), shape (n, 4, 7)
    net.query("object")                              # p(o), shape (1, 7)
    net.save("network.json"); AffordanceNetwork.load("network.json")

``df`` has integer columns ``object``, ``action``, ``effect`` (the train split). Every
state is declared to pgmpy, so a state or (object, action) pair never seen in training
still gets a CPT column: with ``estimator="bayes"`` the pseudo-counts make it a proper
distribution; with ``"mle"`` pgmpy makes an unseen parent pair's p(e|o,a) uniform and an
unseen object or action has probability 0.

``query`` computes from the CPTs directly, vectorised over the batch: the network is tiny,
so the full joint p(o) p(a) p(e|o,a) is a K x 4 x E array, and a query is an index of its
evidence axes, a sum over the other non-target axes and a normalisation. Rows whose
evidence has probability 0 under the model (only possible with ``"mle"``) come back NaN.
``to_pgmpy`` rebuilds the same network as a pgmpy ``DiscreteBayesianNetwork`` (tests
check both agree to 1e-9). ``save`` writes JSON of the CPTs (portable, not a pickle).
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from aff.data.atomic import write_text
from aff.data.shards import ACTIONS
from aff.schema import ESTIMATORS, PRIOR_TYPES

VARIABLES = ("object", "action", "effect")
_FORMAT = "aff.AffordanceNetwork/1"
_AXIS = {v: i for i, v in enumerate(VARIABLES)}


@contextlib.contextmanager
def quiet_pgmpy():
    """pgmpy logging only warnings (it logs its data-type guess at INFO on every fit)."""
    logger = logging.getLogger("pgmpy")
    level = logger.level
    logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        logger.setLevel(level)


class AffordanceNetwork:
    """Discrete network O -> E <- A fitted with pgmpy; batched exact inference from its CPTs."""

    def __init__(self, object_k: int, effect_k: int, estimator: str = "bayes", prior_type: str = "BDeu",
                 equivalent_sample_size: float = 5.0, pseudo_count: float = 1.0):
        self.object_k = object_k
        self.effect_k = effect_k
        self.estimator = estimator
        self.prior_type = prior_type
        self.equivalent_sample_size = equivalent_sample_size
        self.pseudo_count = pseudo_count

    @property
    def cardinality(self) -> dict[str, int]:
        return {"object": self.object_k, "action": len(ACTIONS), "effect": self.effect_k}

    def state_names(self) -> dict[str, list[int]]:
        return {v: list(range(n)) for v, n in self.cardinality.items()}

    # ------------------------------------------------------------------ fitting
    def fit(self, df: pd.DataFrame) -> "AffordanceNetwork":
        """Fit the CPTs on ``df`` (integer columns object, action, effect) with pgmpy."""
        from pgmpy.models import DiscreteBayesianNetwork

        if self.estimator not in ESTIMATORS:
            raise ValueError(f"estimator {self.estimator!r} unknown; expected one of {list(ESTIMATORS)}")
        missing = [v for v in VARIABLES if v not in df.columns]
        if missing:
            raise ValueError(f"network training data lacks column(s) {missing}; expected {list(VARIABLES)}")
        if len(df) == 0:
            raise ValueError("network training data is empty")
        data = pd.DataFrame({v: self._states(v, df[v].to_numpy()) for v in VARIABLES})
        model = DiscreteBayesianNetwork([("object", "effect"), ("action", "effect")])
        with quiet_pgmpy():  # it logs its data-type guess at INFO on every fit
            model.fit(data, estimator=self._pgmpy_estimator())
        tables = {}
        for cpd in model.get_cpds():
            # pgmpy orders a CPD's axes as (variable, *evidence) in its own order: put them in ours
            values = np.asarray(cpd.values, dtype=float)
            tables[cpd.variable] = np.transpose(values, [cpd.variables.index(v) for v in VARIABLES
                                                         if v in cpd.variables])
        self.p_object_ = tables["object"]
        self.p_action_ = tables["action"]
        self.p_effect_ = np.ascontiguousarray(tables["effect"])  # axes (object, action, effect)
        return self

    def _pgmpy_estimator(self):
        return parameter_estimator(self.state_names(), self.estimator, self.prior_type, self.equivalent_sample_size,
                                   self.pseudo_count)

    # ---------------------------------------------------------------- inference
    def joint(self) -> np.ndarray:
        """p(o, a, e) as a K x 4 x E array (eq. 4)."""
        self._check_fitted()
        return self.p_object_[:, None, None] * self.p_action_[None, :, None] * self.p_effect_

    def query(self, target: str | Sequence[str], evidence: Mapping[str, object] | None = None) -> np.ndarray:
        """Distribution of ``target`` given ``evidence``, one row per evidence row.

        ``target``: a variable name or a tuple of names (their joint, axes in that order).
        ``evidence``: variable -> state id (int) or 1-D array of ids (a batch; scalars
        broadcast); actions may also be given by name. No evidence gives one row.
        Returns shape ``(n_rows, *cardinalities of target)``; each row sums to 1.
        """
        self._check_fitted()
        targets = (target,) if isinstance(target, str) else tuple(target)
        if not targets:
            raise ValueError("query target is empty; expected a variable name or a tuple of names")
        for t in targets:
            if t not in VARIABLES:
                raise ValueError(f"query target {t!r} unknown; expected one of {list(VARIABLES)}")
        if len(set(targets)) != len(targets):
            raise ValueError(f"query target {targets} names a variable twice")
        evidence = dict(evidence or {})
        for v in evidence:
            if v not in VARIABLES:
                raise ValueError(f"evidence variable {v!r} unknown; expected one of {list(VARIABLES)}")
            if v in targets:
                raise ValueError(f"variable {v!r} is both query target and evidence")
        ev_vars = list(evidence)
        ev_states = np.broadcast_arrays(*[self._states(v, evidence[v]) for v in ev_vars]) if ev_vars else []
        free = [v for v in VARIABLES if v not in evidence]
        joint = self.joint().transpose([_AXIS[v] for v in ev_vars] + [_AXIS[v] for v in free])
        rows = joint[tuple(ev_states)] if ev_vars else joint[None]
        summed = tuple(1 + i for i, v in enumerate(free) if v not in targets)
        rows = rows.sum(axis=summed) if summed else rows
        kept = [v for v in free if v in targets]
        rows = rows.transpose([0, *(1 + kept.index(t) for t in targets)])
        total = rows.reshape(len(rows), -1).sum(axis=1).reshape((-1,) + (1,) * len(targets))
        with np.errstate(invalid="ignore", divide="ignore"):
            return rows / total

    def _states(self, variable: str, value: object) -> np.ndarray:
        """Evidence or data values of ``variable`` as a 1-D int array, range-checked."""
        arr = np.atleast_1d(np.asarray(value))
        if arr.ndim != 1:
            raise ValueError(f"{variable} values must be a scalar or a 1-D array, got shape {arr.shape}")
        if variable == "action" and arr.dtype.kind in "USO":
            index = {name: i for i, name in enumerate(ACTIONS)}
            bad = [a for a in arr if a not in index]
            if bad:
                raise ValueError(f"action {str(bad[0])!r} unknown; expected one of {list(ACTIONS)} or 0..3")
            arr = np.array([index[a] for a in arr], dtype=np.int64)
        if arr.dtype.kind not in "iu":
            raise ValueError(f"{variable} state ids must be integers, got dtype {arr.dtype}")
        n = self.cardinality[variable]
        bad = arr[(arr < 0) | (arr >= n)]
        if bad.size:
            raise ValueError(f"{variable} state id {int(bad[0])} out of range; expected 0..{n - 1}")
        return arr.astype(np.int64)

    def _check_fitted(self) -> None:
        if not hasattr(self, "p_effect_"):
            raise RuntimeError("AffordanceNetwork is not fitted: call fit() or load()")

    # -------------------------------------------------------------- persistence
    def to_pgmpy(self):
        """The same network as a pgmpy ``DiscreteBayesianNetwork`` with integer states."""
        from pgmpy.factors.discrete import TabularCPD
        from pgmpy.models import DiscreteBayesianNetwork

        self._check_fitted()
        card, names = self.cardinality, self.state_names()
        model = DiscreteBayesianNetwork([("object", "effect"), ("action", "effect")])
        # TabularCPD columns: first evidence variable varies slowest
        effect_values = self.p_effect_.transpose(2, 0, 1).reshape(card["effect"], -1)
        model.add_cpds(
            TabularCPD("object", card["object"], self.p_object_[:, None], state_names={"object": names["object"]}),
            TabularCPD("action", card["action"], self.p_action_[:, None], state_names={"action": names["action"]}),
            TabularCPD("effect", card["effect"], effect_values, evidence=["object", "action"],
                       evidence_card=[card["object"], card["action"]],
                       state_names={v: names[v] for v in ("effect", "object", "action")}),
        )
        model.check_model()
        return model

    def to_dict(self) -> dict:
        self._check_fitted()
        return {
            "format": _FORMAT,
            "edges": [["object", "effect"], ["action", "effect"]],
            "cardinality": self.cardinality,
            "action_names": list(ACTIONS),
            "params": {"estimator": self.estimator, "prior_type": self.prior_type,
                       "equivalent_sample_size": self.equivalent_sample_size, "pseudo_count": self.pseudo_count},
            "cpt": {"object": self.p_object_.tolist(), "action": self.p_action_.tolist(),
                    "effect_given_object_action": self.p_effect_.tolist()},
        }

    def save(self, path: str | os.PathLike) -> None:
        """JSON of the CPTs (floats round-trip exactly), written atomically."""
        write_text(json.dumps(self.to_dict(), indent=1), path)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "AffordanceNetwork":
        with open(path) as fh:
            data = json.load(fh)
        if data.get("format") != _FORMAT:
            raise ValueError(f"{path}: not an AffordanceNetwork file (format {data.get('format')!r}, "
                             f"expected {_FORMAT!r})")
        if data["action_names"] != list(ACTIONS):
            raise ValueError(f"{path}: action order {data['action_names']} differs from {list(ACTIONS)}")
        card = data["cardinality"]
        net = cls(object_k=card["object"], effect_k=card["effect"], **data["params"])
        net.p_object_ = np.asarray(data["cpt"]["object"], dtype=float)
        net.p_action_ = np.asarray(data["cpt"]["action"], dtype=float)
        net.p_effect_ = np.asarray(data["cpt"]["effect_given_object_action"], dtype=float)
        expected = (card["object"], card["action"], card["effect"])
        if net.p_effect_.shape != expected:
            raise ValueError(f"{path}: p(effect|object,action) has shape {net.p_effect_.shape}, expected {expected}")
        return net


def parameter_estimator(state_names: Mapping[str, list], estimator: str = "bayes", prior_type: str = "BDeu",
                        equivalent_sample_size: float = 5.0, pseudo_count: float = 1.0):
    """The pgmpy parameter estimator of the ``bn`` keys, every state of ``state_names`` declared."""
    from pgmpy.parameter_estimator import DiscreteBayesianEstimator, DiscreteMLE

    state_names = dict(state_names)
    if estimator == "mle":
        return DiscreteMLE(state_names=state_names)
    if prior_type not in PRIOR_TYPES:
        raise ValueError(f"prior_type {prior_type!r} unknown; expected one of {list(PRIOR_TYPES)}")
    if prior_type == "dirichlet":
        return DiscreteBayesianEstimator(state_names=state_names, prior_type="dirichlet", pseudo_counts=pseudo_count)
    return DiscreteBayesianEstimator(state_names=state_names, prior_type=prior_type,
                                     equivalent_sample_size=equivalent_sample_size)


def effect_table(network, n_objects: int, n_actions: int) -> np.ndarray:
    """p(e | o, a) for every object and action, shape (n_objects, n_actions, n_effects), from
    any network with :meth:`AffordanceNetwork.query`'s interface (one batched query)."""
    objects, actions = np.meshgrid(np.arange(n_objects), np.arange(n_actions), indexing="ij")
    proba = network.query("effect", {"object": objects.ravel(), "action": actions.ravel()})
    return np.asarray(proba, dtype=float).reshape(n_objects, n_actions, -1)
