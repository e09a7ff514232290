"""The configuration: one schema (aff.schema) for every key; experiments compose and pass;
every kind of bad value is refused with its key, its value and what was expected; the
rerun hashes cover exactly what a stage reads."""

import copy
import subprocess
import sys
from pathlib import Path

import pytest
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf, open_dict

import aff.config
from aff import schema
from aff.config import CONF_DIR, ConfigError, compose, composed, stage_hash, validate

EXPERIMENTS = sorted(p.stem for p in (CONF_DIR / "experiment").glob("*.yaml"))


def test_there_are_the_paper_and_smoke_experiments():
    assert {"paper", "smoke"} <= set(EXPERIMENTS)


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_every_experiment_composes_and_validates(experiment):
    cfg = validate(compose(experiment))
    assert cfg.exp_name == experiment
    assert (cfg.sweep.reference.object_k, cfg.sweep.reference.bottleneck) == (7, 3)
    assert (cfg.plan.object_k, cfg.plan.bottleneck) == (7, 3)  # interpolated from the reference


def test_paper_experiment_is_the_papers_scale_and_grid():
    cfg = compose("paper")
    assert 40_000 <= cfg.sim.n_shards * cfg.sim.interactions_per_shard <= 44_000
    assert set(cfg.sweep.object_k) >= {5, 7, 9} and set(cfg.sweep.bottleneck) >= {2, 3, 4}
    assert list(cfg.eval.thresholds) == [0.33, 0.25, 0.15, 0.0]
    assert list(cfg.eval.tuple_thresholds) == [0.33, 0.25, 0.18]
    assert list(cfg.eval.missing_thresholds) == [0.3, 0.25]


def test_the_groups_defaults_are_the_schemas():
    cfg = aff.config.to_container(compose("paper"))
    for group, model in schema.GROUPS.items():
        model.model_validate(cfg[group])  # the composed defaults pass their own schema
        assert set(cfg[group]) == set(model.model_fields), group
    assert cfg["ae"]["bottleneck"] == schema.Autoencoder.model_fields["bottleneck"].default


def test_the_perception_workspace_follows_the_table():
    cfg = compose("smoke", ["sim.table.x_max=0.35", "sim.workspace.x_max=0.2"])
    assert cfg.perception.workspace.x_max == 0.35
    validate(cfg)


def test_every_key_is_documented():
    def undocumented(model, prefix=""):
        for name, field in model.model_fields.items():
            sub = field.annotation
            if isinstance(sub, type) and issubclass(sub, schema.Section):
                yield from undocumented(sub, f"{prefix}{name}.")
            elif not field.description and not model.__doc__:
                yield prefix + name
    assert list(undocumented(schema.Root)) == []


def smoke_with(override: str):
    """The smoke config with one command-line override, applied as Hydra applies overrides: parsed
    by its grammar, then set on the composed defaults. A composition per case would take 0.2 s;
    that the command line reaches the same check is the next test's."""
    parsed = OverridesParser.create().parse_override(override)
    cfg = copy.deepcopy(composed("smoke"))
    OmegaConf.set_readonly(cfg, False)
    if parsed.is_delete():
        parent, _, last = parsed.key_or_group.rpartition(".")
        with open_dict(cfg):
            del OmegaConf.select(cfg, parent)[last]
    else:
        OmegaConf.update(cfg, parsed.key_or_group, parsed.value(), merge=True, force_add=parsed.is_add())
    return cfg


BAD_VALUES = [
    # types: no coercion, 1.5 is no integer and "yes" no boolean
    ("sim.n_shards=many", "sim.n_shards", "an integer"),
    ("sim.camera.height=1.5", "sim.camera.height", "an integer"),
    ("perception.test_fraction='a tenth'", "perception.test_fraction", "a number"),
    ("tracking.enabled=yes", "tracking.enabled", "true or false"),
    ("plan.replan=sometimes", "plan.replan", "true or false"),
    ("eval.missing_thresholds=0.3", "eval.missing_thresholds", "a list"),
    # ranges
    ("seed=-1", "seed", ">= 0"),
    ("sim.n_shards=0", "sim.n_shards", ">= 1"),
    ("sim.interactions_per_shard=-3", "sim.interactions_per_shard", ">= 1"),
    ("sim.camera.width=0", "sim.camera.width", ">= 1"),
    ("sim.camera.noise_variance_cm2=-0.1", "sim.camera.noise_variance_cm2", ">= 0"),
    ("sim.physics.time_step=0", "sim.physics.time_step", "> 0"),
    ("sim.compression_level=30", "sim.compression_level", "<= 22"),
    ("perception.n_bins=0", "perception.n_bins", ">= 1"),
    ("perception.test_fraction=1.0", "perception.test_fraction", "< 1"),
    ("perception.test_fraction=0", "perception.test_fraction", "> 0"),  # no test split
    # a bound that every range check lets through, then a failed job: ae.lr=inf trained 15 epochs first
    ("ae.lr=inf", "ae.lr", "a finite number"),
    ("svm.C=inf", "svm.C", "a finite number"),
    ("plan.distance_m=nan", "plan.distance_m", "a finite number"),
    ("perception.table_margin=-0.01", "perception.table_margin", ">= 0"),
    ("perception.batch_size=0", "perception.batch_size", ">= 1"),
    ("cluster.object_k=1", "cluster.object_k", ">= 2"),
    ("ae.val_fraction=0", "ae.val_fraction", "> 0"),
    ("ae.lr=0", "ae.lr", "> 0"),
    ("svm.max_train_rows=1", "svm.max_train_rows", ">= 10"),
    ("svm.C=-1", "svm.C", "> 0"),
    ("eval.thresholds=[0.5,1.5]", "eval.thresholds[1]", "< 1"),
    ("eval.curve_points=1", "eval.curve_points", ">= 2"),
    ("eval.log_loss_eps=0", "eval.log_loss_eps", "> 0"),
    ("plan.thresholds=[0.2,2.0]", "plan.thresholds[1]", "<= 1"),
    ("plan.depth=0", "plan.depth", ">= 1"),
    ("tracking.ui_port=70000", "tracking.ui_port", "<= 65535"),
    # choices, lists and patterns
    ("sim.objects=[ball_small,teapot]", "sim.objects[1]", "one of"),
    ("sim.actions=[lift,lift]", "sim.actions", "each item at most once"),
    ("sim.objects=[]", "sim.objects", "at least 1 item"),
    ("sim.camera.model=fisheye", "sim.camera.model", "'pinhole'"),
    ("sim.camera.position=[0,0]", "sim.camera.position", "at least 3 item"),
    ("sim.robot.retract_joints=[0,0,0]", "sim.robot.retract_joints", "at least 7 item"),
    ("ae.activation=swish", "ae.activation", "'elu'"),
    ("cluster.space=tsne", "cluster.space", "one of 'ae', 'pca' or 'raw'$"),
    ("bn.estimator=em", "bn.estimator", "'bayes'"),
    ("svm.gamma=auto", "svm.gamma", "'scale'"),
    ("svm.gamma=-1", "svm.gamma", r"'scale' or a value > 0"),
    ("perception.median_size=4", "perception.median_size", "odd"),
    ("eval.latent_views=[[30]]", "eval.latent_views[0]", "at least 2 item"),
    ("sweep.bottleneck=[3,3]", "sweep.bottleneck", "each item at most once"),
    ("plan.thresholds=[0.15,0.15]", "plan.thresholds", "each item at most once"),
    ("plan.goals=[left,upside_down]", "plan.goals[1]", "one of"),
    ("tracking.uri=mlflow.db", "tracking.uri", "://"),
    ("tracking.uri=sqlite:///mlflow.db", "tracking.uri", "an absolute SQLite path"),  # the working directory's
    ("tracking.ui_host=''", "tracking.ui_host", "a string of at least 1 character"),
    ("exp_name=a-b", "exp_name", "matching"),
    ("+sim.camera.fov=40", "sim.camera.fov", "no such key; known keys: .*'near'"),
    ("~sim.camera.near", "sim.camera.near", r"cannot be deleted \(~key\); set it instead"),  # the schema would fill it
    ("sim.shard=-1", "sim.shard", ">= 0"),  # any other index: shard i is the same at every sim.n_shards
    # across keys
    ("sim.camera.far=0.05", "sim.camera.far", "above sim.camera.near"),
    ("sim.camera.target=[-0.73,-0.77,0.0]", "sim.camera.target", "straight below or above"),
    ("sim.workspace.x_max=5.0", "sim.workspace.x_max", "inside the table"),
    # a scene whose objects no image shows or no action touches (they passed -n, then learning failed on them)
    ("sim.camera.far=0.5", "sim.camera.far", r"a range that holds the spawn area's corner \(-0.1, -0.14\), 1.083 m deep"),
    ("sim.camera.near=1.085", "sim.camera.near", r"a near plane before the spawn area's corner \(-0.1, -0.14\), 1.083 m"),
    ("sim.camera.position=[0.0,0.0,-0.2]", "sim.camera.position", "above the table top"),
    ("sim.camera.target=[2.0,2.0,0.0]", "sim.camera.target", r"corner \(-0.1, -0.14\).*deg outside the image"),
    ("sim.robot.base_x=5.0", "sim.robot.base_x", r"within the Panda's reach \(0.855 m.*5.102 m from the base at \(5, 0\)"),
    ("sim.robot.base_y=0.6", "sim.robot.base_y", r"corner \(0.1, -0.14\) is 0.965 m from the base at \(-0.52, 0.6\)"),
    ("sim.robot.base_x=0.0", "sim.robot.base_x", r"a base outside the spawn area .*\(0, 0\) is inside it"),
    ("perception.workspace.x_max=-0.7", "perception.workspace.x_max", "above perception.workspace.x_min"),
    ("perception.workspace.z_max=0.0", "perception.workspace.z_max", "above perception.table_margin"),
    ("ae.bottleneck=43", "ae.bottleneck", "below the 43 object features"),
    ("sim.actions=[lift]", "sim.actions", "at least two actions"),  # else learn_svm failed, after the simulation
    ("sim.interactions_per_shard=5", "sim.interactions_per_shard", "would never simulate box_large, pitcher$"),
    ("perception.test_fraction=0.001", "perception.test_fraction", r"of the 48 interactions .* 48 train and 0 test"),
    # K-means needs a row per category: the smoke run has 48 interactions, 5 of them the test split's
    ("cluster.effect_k=44", "cluster.effect_k", "at most the 43 train rows"),
    ("sweep.object_k=[5,7,44]", "sweep.object_k", "at most the 43 train rows"),
    ("bn.nodes.shape_k=100", "bn.nodes.shape_k", "at most the 43 train rows"),  # else factor_nodes failed
    ("bn.nodes.shape_change_k=44", "bn.nodes.shape_change_k", "at most the 43 train rows"),
    ("sweep.reference.object_k=8", "sweep.reference.object_k", r"one of sweep.object_k \[5, 7\]"),
    ("plan.bottleneck=4", "plan.bottleneck", "a point of the sweep"),
    # the default plan.models has boosted, whose trees learn the lift from its rows
    ("sim.actions=[push_left,push_right]", "plan.boosted_actions", r"actions the simulator performs \(sim.actions"),
    # the fixed policy of "farther" is push_forward, and the robot acts only as sim.actions say
    ("sim.actions=[push_left,push_right,lift]", "plan.goals", r"goals whose action the robot has .*: farther needs "
                                                              "push_forward$"),
]


@pytest.mark.parametrize("override, key, expected", BAD_VALUES)
def test_bad_values_name_key_value_and_expectation(override, key, expected):
    with pytest.raises(ConfigError, match=expected) as err:
        validate(smoke_with(override))
    assert err.value.key == key
    assert f"config key {key!r} = " in str(err.value)


def test_more_neighbours_than_an_action_will_have_train_rows_fail_the_dry_run():
    """The smoke run's 48 interactions leave the action with the fewest 10 train rows (the
    pipeline test checks the figure against the data); before, plan.neighbours=500 passed
    snakemake -n and failed in the plan job, after the simulation and all learning."""
    from aff.config import check_planned_split

    check_planned_split(validate(smoke_with("plan.neighbours=10")))
    with pytest.raises(ConfigError, match=r"'plan.neighbours' = 11: expected at most 10, the train interactions of the "
                                          r"action with the fewest \(the models \['boosted'\]"):
        check_planned_split(validate(smoke_with("plan.neighbours=11")))
    check_planned_split(validate(compose("smoke", ["plan.neighbours=500", "plan.particles=5", "plan.models=[paper]"])))


@pytest.mark.parametrize("overrides", [
    # the equiangular camera casts its rays from its centre: it has no near plane
    ["sim.camera.model=equiangular", "sim.camera.near=1.2"],
    # the pinhole clips on depth along its axis: low over the spawn area, its farthest corner is
    # 0.406 m away but 0.368 m deep
    ["sim.camera.position=[-0.05,0.0,0.35]", "sim.camera.target=[0.0,0.0,0.0]",
     "sim.camera.angular_resolution_deg=0.5", "sim.camera.far=0.37"],
    ["sim.camera.position=[0.05,0.0,1.2]", "sim.camera.target=[0.0,0.0,0.0]"],  # nearly straight down
    ["sim.camera.position=[0.9,0.3,0.6]", "sim.camera.target=[-0.2,0.0,0.05]"],  # in front, looking back
])
def test_cameras_that_see_every_spawn_place_pass(overrides):
    validate(compose("smoke", overrides))


def test_a_relative_store_from_the_environment_is_refused_as_the_key_would_be(monkeypatch):
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "sqlite:///mlflow.db")
    with pytest.raises(ConfigError, match=r"'tracking.uri' = None: expected MLFLOW_TRACKING_URI, which null defers "
                                          r"to, to be an absolute SQLite path.*; it is 'sqlite:///mlflow.db'"):
        validate(composed("smoke"))
    validate(smoke_with("tracking.uri=sqlite:////tmp/mlflow.db"))  # a uri given overrides it
    validate(smoke_with("tracking.enabled=false"))  # nothing is logged


THROUGH_HYDRA = ("sim.camera.height=1.5", "tracking.enabled=yes", "ae.lr=0", "+sim.camera.fov=40", "~sim.camera.near",
                 "sim.camera.far=0.05")


@pytest.mark.parametrize("override, key, expected", [case for case in BAD_VALUES if case[0] in THROUGH_HYDRA])
def test_bad_values_on_the_command_line_are_refused_the_same_way(override, key, expected):
    # two types, a range, an added key, a deleted one and a check across keys, each through a whole composition
    with pytest.raises(ConfigError, match=expected) as err:
        validate(compose("smoke", [override]))
    assert err.value.key == key


@pytest.mark.parametrize("override, key, known", [("sim.camera.hieght=1", "sim.camera.hieght", "'height'"),
                                                 ("sim.nope.x=1", "sim.nope", "'camera'")])
def test_a_misspelt_key_is_named_with_the_keys_there_are(override, key, known):
    # Hydra alone says "Could not override ... To append to your config use +key=...", which is refused too
    with pytest.raises(ConfigError, match=rf"'{key}' = '1': expected no such key; known keys: \[.*{known}") as err:
        compose("smoke", [override])
    assert err.value.key == key


def test_a_section_set_as_a_whole_with_a_misspelt_key_is_named_with_its_value():
    with pytest.raises(ConfigError, match=r"'sim.camera' = '\{hieght:1\}': expected only keys it has; it has no "
                                          r"'hieght'; known keys: \[.*'height'") as err:
        compose("smoke", ["sim.camera={hieght:1}"])
    assert err.value.key == "sim.camera"


def test_a_dataset_key_its_file_leaves_unset_keeps_hydras_advice():
    # the contract's file sets only some keys of the schema's dataset section: there +key=... is right
    with pytest.raises(ConfigCompositionException, match=r"use \+dataset.trials.header=\[a,b\]"):
        compose("smoke", ["dataset=icub_hand_posture", "dataset.trials.header=[a,b]"])
    validate(compose("smoke", ["dataset=icub_hand_posture", "+dataset.trials.header=[a,b]"]))


@pytest.mark.parametrize("choice, clash", [("[pca,raw]", "pca and raw both choose cluster"),
                                           ("[shape,no_shape]", "shape and no_shape both choose inputs")])
def test_ablations_that_choose_the_same_group_are_refused(choice, clash):
    # Hydra keeps the last one's choice alone: [shape,no_shape] would learn on all object features
    with pytest.raises(ConfigError, match=rf"'ablation' = .*expected ablations that choose different config "
                                          rf"groups; {clash}, and only the last would count") as err:
        compose("smoke", [f"ablation={choice}"])
    assert err.value.key == "ablation"


def test_an_unknown_ablation_in_a_list_is_named_with_the_options():
    """Before, Hydra said only "Could not load 'ablation/pcaa'" (for one name it lists them)."""
    with pytest.raises(ConfigError, match=r"'ablation' = \['pca', 'pcaa'\]: expected names of conf/ablation/: "
                                          r"\[.*'no_shape'.*\] \(not \['pcaa'\]\)"):
        compose("smoke", ["ablation=[pca,pcaa]"])


def test_ablations_of_different_groups_combine():
    cfg = validate(compose("smoke", ["ablation=[shape,mle]"]))
    assert (cfg.inputs.object_set, cfg.bn.estimator) == ("shape", "mle")


@pytest.mark.slow
def test_an_app_refuses_ablations_of_one_group_before_its_work(tmp_path):
    done = subprocess.run([sys.executable, "-m", "aff.apps.learn_effects", "experiment=smoke", "ablation=[shape,no_shape]",
                           f"paths.results={tmp_path / 'results'}", f"hydra.run.dir={tmp_path / 'hydra'}"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode != 0
    assert "shape and no_shape both choose inputs" in done.stderr, done.stderr[-2000:]
    assert not (tmp_path / "results").exists()


def test_particles_are_checked_against_the_neighbours_only_where_the_particles_model_plans():
    with pytest.raises(ConfigError, match=r"up to plan.neighbours = 5") as err:  # smoke has 5 neighbours
        validate(compose("smoke", ["plan.particles=6", "plan.models=[paper,particles]"]))
    assert err.value.key == "plan.particles"
    validate(compose("smoke", ["plan.particles=6", "plan.models=[paper,local]"]))


def test_null_means_all_training_rows_and_every_shard(monkeypatch):
    import numpy as np

    import aff.sim.dataset as dataset
    from aff.learn.svm import BaselineSVM

    cfg = validate(compose("smoke", ["svm.max_train_rows=null", "sim.shard=null"]))
    assert cfg.svm.max_train_rows is None and cfg.sim.shard is None
    X = np.random.default_rng(0).normal(size=(60, 2))
    y = (X[:, 0] > 0).astype(int)
    assert BaselineSVM(max_train_rows=cfg.svm.max_train_rows).fit(X, y).svc_.shape_fit_[0] == 60
    assert BaselineSVM(max_train_rows=20).fit(X, y).svc_.shape_fit_[0] == 20
    simulated = []
    monkeypatch.setattr(dataset, "simulate_shard", lambda cfg, shard, out: simulated.append(shard))
    dataset.simulate(cfg, "unused")
    dataset.simulate(validate(compose("smoke", ["sim.shard=1"])), "unused")
    assert simulated == [*range(cfg.sim.n_shards), 1]


def test_a_stage_hash_covers_what_the_stage_reads_and_nothing_else():
    # the Snakefile's way: read-only compositions, each resolved once for all its stages' hashes
    base = composed("smoke")
    base_hash = {s: stage_hash(base, s) for s in aff.config.STAGES}

    def changed(*overrides):
        other = composed("smoke", overrides)
        return {s for s in aff.config.STAGES if base_hash[s] != stage_hash(other, s)}

    assert changed("sim.compression_level=9", "perception.batch_size=7", "tracking.ui_port=5001") == set()
    assert changed("cluster.space=pca") == {"learn_point"}
    assert changed("cluster.effect_k=4") == {"learn_effects", "learn_point"}
    assert changed("ae.bottleneck=2") == set()  # a wildcard of its jobs, not a trigger
    assert changed("ae.lr=0.01") == {"learn_autoencoder"}
    assert changed("sim.camera.noise_variance_cm2=0.3") == {"simulate", "scene_figure", "oracle", "plan"}
    # the oracle needs no learned model, only the scenes and what decides success on them
    assert changed("plan.models=[conditioned]", "plan.threshold=0.2") == {"plan"}
    assert changed("plan.depth=2") == {"oracle", "plan"}
    # the seed makes new shards and a new split; featurizing a shard does not read it
    assert {"simulate", "gather_features"} <= changed("seed=3") and "featurize" not in changed("seed=3")
    # the split is the gather's, every other perception key the shards' featurize jobs'
    assert changed("perception.test_fraction=0.2") == {"gather_features"}
    assert changed("perception.median_size=3") == {"featurize", "oracle", "plan"}
    # the factored network's keys are no trigger of the sweep's network, nor its estimator's of the nodes
    # (an imported dataset's folds learn structures with the bn keys too)
    structures = {f"learn_structure/{name}" for name in ("fixed", "hill_climb", "pc")}
    assert changed("bn.search.black_list=[[dx,dy]]") == structures | {"dataset_fold"}  # every structure honours it
    # a search's own settings rerun that structure alone (a dataset's fold learns all of them)
    assert changed("bn.search.score=k2", "bn.search.max_indegree=2") == {"learn_structure/hill_climb", "dataset_fold"}
    assert changed("bn.search.significance=0.05", "bn.search.max_cond_vars=2") == {"learn_structure/pc",
                                                                                  "dataset_fold"}
    assert changed("bn.nodes.shape_k=6") == {"factor_nodes"}
    assert changed("bn.structure=pc") == set()  # a wildcard of its jobs
    assert changed("bn.structures=[fixed,pc]") == {"compare_structures", "summarize", "dataset_fold"}  # the report links their DAGs
    assert changed("bn.equivalent_sample_size=2") == {"learn_point", "dataset_fold"} | structures


def test_each_structure_reads_the_knowledge_and_its_own_search_keys():
    search = {f"bn.search.{key}" for key in schema.StructureSearch.model_fields}
    assert set(aff.config.STRUCTURE_SEARCH_KEYS) == set(schema.STRUCTURES)
    assert set().union(*aff.config.STRUCTURE_SEARCH_KEYS.values()) == search  # no key read by none
    knowledge = {"bn.search.white_list", "bn.search.black_list", "bn.search.order"}
    assert set(aff.config.STRUCTURE_SEARCH_KEYS["fixed"]) == knowledge
    # a job's provenance (its MLflow params) records only what its structure read
    cfg = validate(compose("smoke"))
    pc = aff.config.provenance(cfg, "learn_structure/pc")["covers"]
    assert "bn.search.significance" in pc and "bn.search.score" not in pc
    assert aff.config.job_stage("learn_structure", validate(compose("smoke", ["bn.structure=pc"]))) == "learn_structure/pc"
    assert aff.config.rule_of("learn_structure/pc") == "learn_structure"


def test_a_dataset_stage_hash_covers_its_contract():
    base = composed("smoke", ("dataset=icub_hand_posture",))

    def changed(*overrides):
        other = composed("smoke", ("dataset=icub_hand_posture", *overrides))
        return {s for s in aff.config.STAGES if s.endswith("dataset") or s == "dataset_fold"
                if stage_hash(base, s) != stage_hash(other, s)}

    assert changed("dataset.nodes.hand.k=2") == {"dataset_fold"}  # the table keeps the node's columns as numbers
    assert changed("dataset.nodes.hand.method=categorical", "~dataset.nodes.hand.k") == {"import_dataset",
                                                                                         "dataset_fold"}
    assert changed("dataset.nodes.effect_x.columns=[dx,dy]") == {"import_dataset", "dataset_fold"}
    assert changed("dataset.folds=4") == {"import_dataset"}
    assert changed("dataset.effects.dx=[finalu,initu]") == {"import_dataset"}
    assert changed("++dataset.fold=1") == set()  # a wildcard of its jobs
    assert changed("dataset.trials.delimiter=','") == set()  # a key set to its default is the same contract
    assert changed("bn.estimator=mle") == {"dataset_fold"}
    assert changed("tracking.enabled=false") == {"summarize_dataset"}


def test_provenance_records_everything_upstream_and_its_hash():
    cfg = compose("smoke", ["cluster.object_k=5"])
    record = aff.config.provenance(cfg, "learn_point")
    assert record["covers"] == ["ae", "bn.equivalent_sample_size", "bn.estimator", "bn.prior_type", "bn.pseudo_count",
                                "cluster", "inputs", "perception", "seed", "sim", "svm"]
    assert record["config"]["cluster"]["object_k"] == 5
    assert "compression_level" not in record["config"]["sim"]  # runtime keys are no part of it
    assert record["config_hash"] == aff.config.config_hash(record["config"])
    other = aff.config.provenance(compose("smoke", ["cluster.object_k=5", "plan.depth=2"]), "learn_point")
    assert other["config_hash"] == record["config_hash"]


def test_validation_imports_nothing_heavy():
    code = ("import sys, aff.config, aff.schema; aff.config.validate(aff.config.compose('smoke')); "
            "print(sorted(m for m in ('mlflow', 'sklearn', 'torch', 'pgmpy', 'matplotlib', 'pybullet') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_conf_dir_is_the_projects():
    assert (Path(CONF_DIR) / "config.yaml").is_file()
