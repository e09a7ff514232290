"""One cross-validation fold of a dataset: ``python -m aff.apps.dataset_fold dataset=icub_hand_posture ++dataset.fold=0``
(``++``: a contract file sets no fold, so the key is added).

Reads ``<results>/<dataset>/trials.parquet``; learns the nodes' states and the network of every
structure of ``bn.structures`` on the rows of the other folds, asks every question of the
networks and the baselines on the fold's rows (``aff.datasets.crossval``), and writes
``folds/fold~F/``, its ``metrics.json`` last.
"""

from omegaconf import DictConfig

import aff.config
from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app(fixed_hash_seed=True)
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    import pandas as pd

    from aff.datasets.crossval import evaluate_fold, write_fold, write_metrics

    dataset, plain = aff.config.dataset_contract(cfg), aff.config.to_container(cfg)
    fold = dataset["fold"]
    if fold is None:
        raise aff.config.ConfigError("dataset.fold", None, f"the fold to test on, 0..{dataset['folds'] - 1}")
    values, tables, states = evaluate_fold(
        pd.read_parquet(exp.trials), dataset, aff.config.dataset_roles(dataset), fold, bn=plain["bn"],
        svm=plain["svm"], eval_cfg=plain["eval"], n_init=cfg.cluster.n_init, max_iter=cfg.cluster.max_iter,
        seed=cfg.learn_seed)
    write_fold(exp.fold_dir(fold), tables, states)
    write_metrics(values, exp.fold_dir(fold))


if __name__ == "__main__":
    main()
