# Helpers shared by the rules: the composed Hydra config and the command lines of the
# stage apps. Rules stay thin: each calls one Hydra app of aff with explicit overrides.

import itertools
import shlex

import pandas as pd
from snakemake.exceptions import WorkflowError
from snakemake.utils import Paramspace

import aff.config
from aff.evaluate import files as eval_files
from aff.learn import layout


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


def app(stage, *overrides, run_dir):
    """Shell command running the Hydra app of ``stage`` with this run's overrides.

    ``run_dir`` (Hydra's own output folder) is quoted for Hydra's override grammar, which
    reads the ``~`` of our ``name~value`` folders as an operator otherwise.
    """
    args = [*_HYDRA_ARGS, *overrides, f'hydra.run.dir="{EXP_DIR}/hydra/{run_dir}"']
    return f"python -m aff.apps.{stage} " + " ".join(shlex.quote(a) for a in args)


def section_hash(*sections, without=()):
    """Hash of the config sections a job depends on; a change reruns the job.

    ``without`` drops dotted keys a job reads from its wildcards instead (e.g.
    ``ae.bottleneck``), so changing their defaults does not rerun every job.
    """
    data = aff.config.to_container(CFG)
    for key in without:
        section, name = key.split(".")
        data[section].pop(name)
    return aff.config.config_hash(data, sections)


# The sweep grid as Snakemake wildcards: object_k~K/bottleneck~B, as aff.learn.layout names them.
SWEEP = Paramspace(
    pd.DataFrame(list(itertools.product(CFG.sweep.object_k, CFG.sweep.bottleneck)),
                 columns=["object_k", "bottleneck"]),
    filename_params=["bottleneck"],  # object_k~K/ is a folder, bottleneck~B its subfolder
)
POINT_DIR = f"{EXP_DIR}/sweep/{SWEEP.wildcard_pattern}"
POINT_DIRS = [f"{EXP_DIR}/sweep/{p}" for p in SWEEP.instance_patterns]
USES_AUTOENCODER = CFG.cluster.space == "ae"


def point_app(stage):
    """The app of a per-point stage, told its point through ordinary config keys."""
    return app(stage, "cluster.object_k={wildcards.object_k}", "ae.bottleneck={wildcards.bottleneck}",
               run_dir=f"{stage}/object_k~{{wildcards.object_k}}/bottleneck~{{wildcards.bottleneck}}")


def final_targets():
    return [
        f"{EXP_DIR}/figures/scene.png",
        f"{EXP_DIR}/figures/features_cylinder.png",
        f"{EXP_DIR}/{eval_files.REPORT_FILE}",
        f"{EXP_DIR}/planning/planning.md",
    ]
