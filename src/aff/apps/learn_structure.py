"""One structure of the factored network: ``python -m aff.apps.learn_structure experiment=smoke bn.structure=hill_climb``.

Reads ``<exp_dir>/structure/nodes.parquet`` and ``nodes.json``; writes
``<exp_dir>/structure/<bn.structure>/`` (edges.csv, dag.png), logs the structure's MLflow run
(``tracking.enabled``), then writes ``metrics.json`` last.
"""

from omegaconf import DictConfig

import aff.config
from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app(fixed_hash_seed=True)
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.evaluate.structure import learn_structure, write_metrics
    from aff.evaluate.tracking import track_structure

    bn = aff.config.to_container(cfg)["bn"]
    out_dir = exp.structure_dir(bn["structure"])
    metrics, edges = learn_structure(exp.nodes, exp.node_states, out_dir, structure=bn["structure"],
                                     search=bn["search"], bn=bn)
    if cfg.tracking.enabled:
        track_structure(cfg, exp, bn["structure"], metrics, edges)
    write_metrics(metrics, out_dir)


if __name__ == "__main__":
    main()
