"""The eval, sweep and tracking config groups: every experiment passes, bad values are named."""

import pytest

import aff.config
from aff.config import ConfigError
from aff.evaluate import config as evaluate_config


@pytest.mark.parametrize("experiment", ["paper", "smoke"])
def test_experiments_pass(experiment):
    cfg = evaluate_config.validate(aff.config.compose(experiment))
    assert (cfg.sweep.reference.object_k, cfg.sweep.reference.bottleneck) == (7, 3)


def test_paper_grid_is_at_least_the_issue_grid():
    cfg = aff.config.compose("paper")
    assert set(cfg.sweep.object_k) >= {5, 7, 9} and set(cfg.sweep.bottleneck) >= {2, 3, 4}
    assert list(cfg.eval.thresholds) == [0.33, 0.25, 0.15, 0.0]
    assert list(cfg.eval.tuple_thresholds) == [0.33, 0.25, 0.18]
    assert list(cfg.eval.missing_thresholds) == [0.3, 0.25]


@pytest.mark.parametrize("override, key", [
    ("eval.thresholds=[0.5,1.5]", "eval.thresholds"),
    ("eval.thresholds=[]", "eval.thresholds"),
    ("eval.tuple_thresholds=[0.2,0.2]", "eval.tuple_thresholds"),
    ("eval.missing_thresholds=0.3", "eval.missing_thresholds"),
    ("eval.curve_points=1", "eval.curve_points"),
    ("eval.calibration_bins=0", "eval.calibration_bins"),
    ("eval.log_loss_eps=0", "eval.log_loss_eps"),
    ("eval.latent_views=[[30]]", "eval.latent_views"),
    ("eval.max_plot_points=2", "eval.max_plot_points"),
    ("sweep.object_k=[5,1]", "sweep.object_k"),
    ("sweep.bottleneck=[3,3]", "sweep.bottleneck"),
    ("sweep.reference.object_k=8", "sweep.reference.object_k"),
    ("sweep.reference.bottleneck=5", "sweep.reference.bottleneck"),
    ("tracking.uri=mlflow.db", "tracking.uri"),
    ("tracking.artifact_root=mlartifacts", "tracking.artifact_root"),
    ("tracking.enabled=yes", "tracking.enabled"),
    ("tracking.ui_port=70000", "tracking.ui_port"),
])
def test_bad_values_are_named(override, key):
    cfg = aff.config.compose("smoke", [override])
    with pytest.raises(ConfigError) as error:
        evaluate_config.validate(cfg)
    assert error.value.key == key


def test_unknown_key_fails_in_hydra():
    with pytest.raises(Exception, match="eval.no_such_key"):
        aff.config.compose("smoke", ["eval.no_such_key=1"])


def test_validator_imports_nothing_heavy():
    import subprocess
    import sys

    code = ("import sys, aff.evaluate.config, aff.evaluate.files; "
            "print(sorted(m for m in ('mlflow', 'sklearn', 'torch', 'pgmpy', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
