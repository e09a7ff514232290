# Helpers shared by the rules: the composed Hydra config and the command lines of the
# stage apps. Rules stay thin: each calls one Hydra app of aff with explicit overrides.

import shlex

from snakemake.exceptions import WorkflowError

import aff.config


def _compose():
    try:
        cfg = aff.config.compose(config["experiment"], config["overrides"])
        return aff.config.validate(cfg)
    except Exception as exc:  # Hydra's and aff's config errors name the bad key
        raise WorkflowError(f"bad configuration (experiment={config['experiment']}, "
                            f"overrides={config['overrides']}): {exc}") from None


CFG = _compose()
EXP_DIR = CFG.paths.exp_dir
LOGS = f"{EXP_DIR}/logs"
SHARD_IDS = list(range(CFG.sim.n_shards))
_HYDRA_ARGS = [f"experiment={config['experiment']}", *config["overrides"]]


def app(stage, *overrides):
    """Shell command running the Hydra app of ``stage`` with this run's overrides."""
    args = [*_HYDRA_ARGS, *overrides]
    return f"python -m aff.apps.{stage} " + " ".join(shlex.quote(a) for a in args)


def section_hash(*sections):
    """Hash of the config sections a job depends on; a change reruns the job."""
    return aff.config.config_hash(CFG, sections)


def final_targets():
    return [
        f"{EXP_DIR}/features.parquet",
        f"{EXP_DIR}/figures/scene.png",
    ]
