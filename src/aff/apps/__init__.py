"""The Hydra entry points, one per stage: ``python -m aff.apps.<stage> key=value ...``.

Each app is a function ``main(cfg, exp)`` of the validated config and the run's paths,
decorated with :func:`stage_app`, which composes the configuration with Hydra (``-m``
multirun included), checks it with ``aff.config.validate`` before any work starts, works
out where the run's stages write (``aff.variants``: the experiment folder, or a variant
folder for what the overrides change), claims the stage's variant folder, and gives torch
the job's thread count.
"""

from __future__ import annotations

import functools
import os
import sys
from typing import Callable

import hydra
from omegaconf import DictConfig

import aff.config
from aff import variants
from aff.paths import ExperimentPaths

# Set on the job's command line by the Snakefile (workflow/rules/common.smk, from the rule's
# `threads:`), together with OPENBLAS_NUM_THREADS and MKL_NUM_THREADS; unset by hand: every core.
THREADS_VAR = "OMP_NUM_THREADS"

Main = Callable[[DictConfig, ExperimentPaths], None]


def stage_app(main: Main | None = None, *, uses_torch: bool = False, fixed_hash_seed: bool = False):
    """``@stage_app`` (or ``@stage_app(uses_torch=True)``) over ``main(cfg, exp)``.

    ``uses_torch``: the stage computes with torch, which starts one inter-op and intra-op
    thread per core unless told; it is told ``$OMP_NUM_THREADS`` (imported only by the apps
    that need torch anyway, so the others start fast).

    ``fixed_hash_seed``: the stage's results follow the order of Python's sets of strings
    (pgmpy's hill climbing breaks ties between equally scored graphs in it), which follows the
    process's hash seed: the app runs itself again with ``PYTHONHASHSEED=0`` unless it has it,
    so a run by hand learns what the workflow's job does (``run_with_fixed_hash_seed``).
    """
    def decorate(fn: Main):
        @hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
        @functools.wraps(fn)  # Hydra names the job after the app's own module (it unwraps)
        def run(cfg: DictConfig) -> None:
            from hydra.core.hydra_config import HydraConfig

            aff.config.check_ablations(HydraConfig.get().overrides.task)
            aff.config.validate(cfg)
            exp = run_paths(aff.config.job_stage(_stage_of(fn), cfg), cfg)
            if uses_torch:
                set_torch_threads()
            fn(cfg, exp)

        if not fixed_hash_seed:
            return run

        @functools.wraps(run)
        def pinned() -> None:
            run_with_fixed_hash_seed("-m", _module_of(fn))
            run()

        return pinned

    return decorate if main is None else decorate(main)


HASH_SEED = "0"


def run_with_fixed_hash_seed(*program: str) -> None:
    """Replace this process by ``python <program>`` (``-m <module>``, or a script's path) with the
    same arguments and ``PYTHONHASHSEED=0``, unless it has that seed already (Python reads it
    only at start)."""
    if os.environ.get("PYTHONHASHSEED") != HASH_SEED:
        os.execve(sys.executable, [sys.executable, *program, *sys.argv[1:]],
                  {**os.environ, "PYTHONHASHSEED": HASH_SEED})


def _module_of(fn: Main) -> str:
    """The app's module (``aff.apps.learn_point``, also under ``python -m``, where it is ``__main__``)."""
    module = sys.modules[fn.__module__]
    return module.__spec__.name if module.__spec__ is not None else fn.__module__


def _stage_of(fn: Main) -> str:
    """The stage an app runs: its module's name."""
    return _module_of(fn).rsplit(".", 1)[-1]


def run_paths(stage: str, cfg: DictConfig) -> ExperimentPaths:
    """The paths of this job's run, from its experiment and overrides as Hydra received them
    (:func:`job_paths`)."""
    from hydra.core.hydra_config import HydraConfig

    hydra_cfg = HydraConfig.get()
    return job_paths(stage, hydra_cfg.runtime.choices["experiment"], list(hydra_cfg.overrides.task), cfg)


def job_paths(stage: str, experiment: str, overrides: list[str], cfg: DictConfig) -> ExperimentPaths:
    """The paths of a job of ``stage`` run with ``overrides`` on ``experiment``, whose config is
    ``cfg``; the stage's own variant folder is checked against its record, and claimed."""
    if not variants.split_overrides(overrides)[0]:
        # the experiment's own run, every stage in its folder: the job's config names it, and
        # resolving would compose the configuration once more (0.2 s of every job)
        return ExperimentPaths.from_config(cfg)
    run = variants.resolve(experiment, overrides)
    if run.is_variant(stage):
        variants.claim(run.root(stage), run.stage_overrides[stage])
    return ExperimentPaths.of_run(run)


def set_torch_threads() -> None:
    threads = os.environ.get(THREADS_VAR)
    if threads:
        import torch

        torch.set_num_threads(int(threads))
