"""The factored network's nodes: ``python -m aff.apps.factor_nodes experiment=smoke``.

Reads ``<exp_dir>/features.parquet``; writes ``<exp_dir>/structure/nodes.json`` (each node's
role and states) and ``nodes.parquet`` (one integer column per node, ``aff.learn.factored``).
"""

from omegaconf import DictConfig

import aff.config
from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.learn.factored import factor_nodes

    plain = aff.config.to_container(cfg)
    factor_nodes(exp.features, exp.nodes, exp.node_states, nodes=plain["bn"]["nodes"], cluster=plain["cluster"])


if __name__ == "__main__":
    main()
