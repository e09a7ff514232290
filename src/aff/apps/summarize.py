"""The sweep summary and the report: ``python -m aff.apps.summarize experiment=smoke``.

Reads ``metrics.json`` and ``tables/*.csv`` of every point of the grid ``sweep.object_k``
x ``sweep.bottleneck``; writes ``<exp_dir>/sweep_summary.csv`` and its heat maps
``<exp_dir>/sweep_figures/<metric>.png``, the software it ran with (``software.csv``), logs the sweep's parent
MLflow run grouping the points' runs (``tracking.enabled``), then writes
``<exp_dir>/report.md`` last.
"""

import tempfile
from pathlib import Path

from omegaconf import DictConfig

import aff.config
from aff.apps import stage_app
from aff.paths import REPORT, ExperimentPaths, point_name


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    import pandas as pd

    from aff.data.atomic import write_text
    from aff.evaluate.report import build_report
    from aff.evaluate.summary import grid, read_point_metrics, sweep_heatmaps, sweep_summary
    from aff.evaluate.tracking import track_sweep
    from aff.versions import environment

    points = grid(cfg.sweep.object_k, cfg.sweep.bottleneck)
    reference = (cfg.sweep.reference.object_k, cfg.sweep.reference.bottleneck)
    summary = sweep_summary(exp, points)
    write_text(summary.to_csv(index=False), exp.summary)
    heatmaps = sweep_heatmaps(summary, reference, exp)
    write_text(pd.DataFrame(environment(), columns=["software", "version"]).to_csv(index=False), exp.software)
    planning, structure = exp.planning_report, exp.structure_report
    report = build_report(cfg.exp_name, exp, reference, summary, aff.config.to_container(cfg)["svm"],
                          planning.read_text() if planning.is_file() else None,
                          structure.read_text() if structure.is_file() else None,
                          cfg.bn.structures if structure.is_file() else ())
    if cfg.tracking.enabled:
        # the report goes to MLflow before it is written in place: report.md means "all done"
        with tempfile.TemporaryDirectory() as tmp:
            draft = Path(tmp) / REPORT
            draft.write_text(report)
            files = [(exp.summary, ""), (draft, ""), *[(path, exp.sweep_figures_dir.name) for path in heatmaps]]
            track_sweep(cfg, exp, [point_name(k, b) for k, b in points], read_point_metrics(exp, *reference),
                        {"sweep_summary": summary}, files)
    write_text(report, exp.report)


if __name__ == "__main__":
    main()
