"""The sweep summary and the report: ``python -m aff.apps.summarize experiment=smoke``.

Reads ``metrics.json`` and ``tables/*.csv`` of every point of the grid ``sweep.object_k``
x ``sweep.bottleneck``; writes ``<exp_dir>/sweep_summary.csv``, logs the sweep's parent
MLflow run grouping the points' runs (``tracking.enabled``), then writes
``<exp_dir>/report.md`` last.
"""

import tempfile
from pathlib import Path

import hydra
from omegaconf import DictConfig

import aff.config


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff.data.atomic import write_text
    from aff.evaluate.files import REPORT_FILE, SUMMARY_FILE
    from aff.evaluate.report import build_report
    from aff.evaluate.summary import grid, read_point_metrics, sweep_summary
    from aff.evaluate.tracking import point_name, track_sweep

    exp_dir = Path(cfg.paths.exp_dir)
    points = grid(cfg.sweep.object_k, cfg.sweep.bottleneck)
    reference = (cfg.sweep.reference.object_k, cfg.sweep.reference.bottleneck)
    summary = sweep_summary(exp_dir, points)
    write_text(summary.to_csv(index=False), exp_dir / SUMMARY_FILE)
    planning = exp_dir / "planning" / "planning.md"
    report = build_report(cfg.exp_name, exp_dir, reference, summary, aff.config.to_container(cfg)["svm"],
                          planning.read_text() if planning.is_file() else None)
    if cfg.tracking.enabled:
        # the report goes to MLflow before it is written in place: report.md means "all done"
        with tempfile.TemporaryDirectory() as tmp:
            draft = Path(tmp) / REPORT_FILE
            draft.write_text(report)
            track_sweep(cfg, [point_name(k, b) for k, b in points], read_point_metrics(exp_dir, *reference),
                        {"sweep_summary": summary}, [(exp_dir / SUMMARY_FILE, ""), (draft, "")])
    write_text(report, exp_dir / REPORT_FILE)


if __name__ == "__main__":
    main()
