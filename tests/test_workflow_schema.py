"""The workflow's own --config schema (workflow/schemas/config.schema.yaml) lets through every
form of Hydra override and nothing that is none."""

from pathlib import Path

import jsonschema
import pytest
import yaml

SCHEMA = yaml.safe_load((Path(__file__).parents[1] / "workflow/schemas/config.schema.yaml").read_text())


@pytest.mark.parametrize("override", ["seed=3", "sim.n_shards=8", "+dataset.nodes.hand.k=3", "++plan.depth=2",
                                      "~dataset.nodes.effect_x.edges", "~dataset.nodes.effect_x.edges=[-0.1,0.1]",
                                      "ablation=pca", "bn.search.score=k2"])
def test_every_form_of_hydra_override_passes(override):
    jsonschema.validate({"overrides": [override]}, SCHEMA)


@pytest.mark.parametrize("override", ["seed", "=3", "+++seed=3", "~+seed", "sim n_shards=8", "3seed=1", "~"])
def test_what_is_no_override_is_refused(override):
    with pytest.raises(jsonschema.ValidationError, match="does not match"):
        jsonschema.validate({"overrides": [override]}, SCHEMA)
