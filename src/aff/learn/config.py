"""Checks of the ``ae``, ``cluster``, ``bn`` and ``svm`` config groups.

Imported by the Snakefile at parse time: nothing heavy here (no torch, sklearn, pgmpy).
Limits that depend on the data (K at most the number of training rows, bottleneck below
the number of input columns actually present) are checked again by the stages before
training, against the features file.
"""

from __future__ import annotations

from omegaconf import DictConfig, OmegaConf

from aff.config import require, require_choice, require_int, require_number
from aff.data.features import feature_names

ACTIVATIONS = ("relu", "tanh", "elu", "sigmoid")
OPTIMIZERS = ("adam", "sgd")
SPACES = ("ae", "pca", "raw")
ESTIMATORS = ("mle", "bayes")
PRIOR_TYPES = ("BDeu", "dirichlet", "K2")
KERNELS = ("rbf", "poly", "sigmoid", "linear")


def validate(cfg: DictConfig) -> None:
    _validate_ae(cfg)
    _validate_cluster(cfg)
    _validate_bn(cfg)
    _validate_svm(cfg)


def _validate_ae(cfg: DictConfig) -> None:
    bottleneck = require_int(cfg, "ae.bottleneck", minimum=1)
    n_bins = OmegaConf.select(cfg, "perception.n_bins")
    if isinstance(n_bins, int) and n_bins >= 1:
        n_inputs = len(feature_names(n_bins))
        require(bottleneck < n_inputs, "ae.bottleneck", bottleneck,
                f"an integer below the {n_inputs} object features (perception.n_bins={n_bins})")
    require_choice(cfg, "ae.activation", ACTIVATIONS)
    require_choice(cfg, "ae.optimizer", OPTIMIZERS)
    require_number(cfg, "ae.lr", low=0.0, low_open=True)
    require_number(cfg, "ae.weight_decay", low=0.0)
    require_int(cfg, "ae.batch_size", minimum=1)
    require_int(cfg, "ae.max_epochs", minimum=1)
    require_int(cfg, "ae.patience", minimum=1)
    require_number(cfg, "ae.min_delta", low=0.0)
    require_number(cfg, "ae.val_fraction", low=0.0, high=0.5, low_open=True)
    require_int(cfg, "ae.seed", minimum=0)
    require_int(cfg, "ae.num_threads", minimum=1)


def _validate_cluster(cfg: DictConfig) -> None:
    require_int(cfg, "cluster.object_k", minimum=2)
    require_int(cfg, "cluster.effect_k", minimum=2)
    require_choice(cfg, "cluster.space", SPACES)
    require_int(cfg, "cluster.n_init", minimum=1)
    require_int(cfg, "cluster.max_iter", minimum=1)
    require_int(cfg, "cluster.seed", minimum=0)


def _validate_bn(cfg: DictConfig) -> None:
    require_choice(cfg, "bn.estimator", ESTIMATORS)
    require_choice(cfg, "bn.prior_type", PRIOR_TYPES)
    require_number(cfg, "bn.equivalent_sample_size", low=0.0, low_open=True)
    require_number(cfg, "bn.pseudo_count", low=0.0, low_open=True)


def _validate_svm(cfg: DictConfig) -> None:
    require_choice(cfg, "svm.kernel", KERNELS)
    require_number(cfg, "svm.C", low=0.0, low_open=True)
    gamma = OmegaConf.select(cfg, "svm.gamma")
    if gamma != "scale":
        require(isinstance(gamma, (int, float)) and not isinstance(gamma, bool) and gamma > 0,
                "svm.gamma", gamma, "'scale' or a number > 0")
    rows = OmegaConf.select(cfg, "svm.max_train_rows")
    if rows is not None:
        require_int(cfg, "svm.max_train_rows", minimum=10)
    require_int(cfg, "svm.seed", minimum=0)
