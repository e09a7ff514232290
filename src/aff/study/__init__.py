"""Studies: variants (ablations) x learning seeds at chosen sweep points, compared side by side.

- ``aff.study.design``: which runs a study ``conf/study/<name>.yaml`` is made of (light: the
  Snakefile reads it at parse time)
- ``aff.study.compare``: reads each run's ``metrics.json`` (and ``planning/closed_loop.csv``
  where the study plans) and writes ``comparison.csv``, ``comparison.md`` and ``comparison.png``
- ``aff.study.tracking``: the study's parent MLflow run
"""
