"""The structures side by side: ``python -m aff.apps.compare_structures experiment=smoke``.

Reads ``<exp_dir>/structure/<name>/`` of every structure of ``bn.structures``; writes
``<exp_dir>/structure/comparison.csv``, then ``structure.md`` last.
"""

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.data.atomic import write_text
    from aff.evaluate.structure import compare_structures

    table, report = compare_structures({name: exp.structure_dir(name) for name in cfg.bn.structures}, exp.node_states)
    write_text(table.to_csv(index=False), exp.structure_comparison)
    write_text(report, exp.structure_report)


if __name__ == "__main__":
    main()
