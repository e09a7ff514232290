"""A study's comparison (the Snakefile's ``compare_study`` rule; by hand after a study ran):

    python -m aff.apps.compare_study --study default --out results/paper/studies/default \\
        --reference base --run base:0:results/paper/sweep/object_k~7/bottleneck~3/metrics.json ... \\
        -- experiment=paper

Each ``--run`` is ``variant:seed:metrics.json[:closed_loop.csv]``. Writes ``comparison.csv``,
``comparison.md`` and ``comparison.png`` into ``--out`` (``aff.study.compare``), and, when the
experiment tracks, a parent MLflow run for the study whose children are the runs' point runs.
The Hydra overrides after ``--`` say which experiment's tracking settings apply.
"""

from __future__ import annotations

import argparse

import aff.config


def _run(text: str):
    from aff.study.compare import StudyRun

    parts = text.split(":")
    if len(parts) not in (3, 4) or not parts[1].isdigit():
        raise argparse.ArgumentTypeError(f"{text!r}: expected variant:seed:metrics.json[:closed_loop.csv]")
    return StudyRun(parts[0], int(parts[1]), parts[2], parts[3] if len(parts) == 4 else None)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--reference", default="base")
    parser.add_argument("--run", nargs="+", type=_run, required=True, dest="runs")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides, experiment=<name> first")
    args = parser.parse_args(argv)
    experiment = next((o.split("=", 1)[1] for o in args.overrides if o.startswith("experiment=")), "paper")
    cfg = aff.config.validate(aff.config.compose(experiment, [o for o in args.overrides
                                                              if not o.startswith("experiment=")]))
    from aff.study.compare import compare
    from aff.study.design import load_study

    comparison = compare(args.runs, args.out, reference=args.reference,
                         overrides=load_study(args.study).variants)
    if cfg.tracking.enabled:
        from aff.study.tracking import track_study

        track_study(cfg, args.study, args.runs, comparison)


if __name__ == "__main__":
    main()
