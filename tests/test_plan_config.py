"""The plan config group: every key checked, bad values named."""

import pytest

from aff.config import ConfigError, compose
from aff.plan.config import validate


@pytest.mark.parametrize("experiment", ["smoke", "paper"])
def test_experiments_validate_and_use_the_papers_point(experiment):
    cfg = compose(experiment)
    validate(cfg)
    assert (cfg.plan.object_k, cfg.plan.bottleneck) == (7, 3)


@pytest.mark.parametrize("override, key, expected", [
    ("plan.threshold=1.5", "plan.threshold", r"\[0.0, 1.0\]"),
    ("plan.threshold=-0.1", "plan.threshold", r"\[0.0, 1.0\]"),
    ("plan.thresholds=[0.2,2.0]", "plan.thresholds[1]", r"\[0.0, 1.0\]"),
    ("plan.thresholds=[]", "plan.thresholds", "non-empty list"),
    ("plan.goals=[left,upside_down]", "plan.goals[1]", "one of"),
    ("plan.goals=[left,left]", "plan.goals", "each goal at most once"),
    ("plan.depth=0", "plan.depth", ">= 1"),
    ("plan.episodes=many", "plan.episodes", "an integer"),
    ("plan.distance_m=0", "plan.distance_m", r"\(0.0, inf\]"),
    ("plan.replan=sometimes", "plan.replan", "true or false"),
    ("plan.object_k=1", "plan.object_k", ">= 2"),
])
def test_bad_value_names_its_key(override, key, expected):
    with pytest.raises(ConfigError, match=expected) as err:
        validate(compose("smoke", [override]))
    assert err.value.key == key
