"""Variant folders: an override moves exactly the stages whose results it changes, names
the folder after what changed them, and never takes over another variant's folder."""

from pathlib import Path

import pytest
import yaml
from omegaconf import OmegaConf

from aff import config, variants
from aff.apps import job_paths
from aff.config import DATASET_STAGES, STAGES, compose
from aff.paths import ExperimentPaths

EVERY_STAGE = set(STAGES) - set(DATASET_STAGES)  # of the simulated experiment
DATA = {"simulate", "scene_figure", "featurize", "gather_features", "feature_figures"}


def moved(*overrides):
    run = variants.resolve("smoke", list(overrides))
    return {stage for stage in STAGES if run.is_variant(stage)}


@pytest.mark.parametrize("overrides, stages", [
    ((), set()),
    (("sim.compression_level=9", "perception.batch_size=7", "tracking.ui_port=5001"), set()),  # runtime knobs
    (("ae.bottleneck=2", "cluster.object_k=5", "sim.shard=1"), set()),  # a job's wildcards, not a variant
    (("tracking=server", "tracking.uri=http://127.0.0.1:5050"), set()),  # where runs are logged
    (("cluster.space=pca",), {"learn_point", "evaluate_point", "plan", "summarize"}),
    (("ablation=pca",), {"learn_point", "evaluate_point", "plan", "summarize"}),
    (("plan.episodes=10",), {"oracle", "plan", "summarize"}),
    (("plan.models=[conditioned]",), {"plan", "summarize"}),  # the oracle needs no model
    (("eval.curve_points=11",), {"evaluate_point", "summarize"}),
    # the sweep's network stays, and so do the structures that do not search by score
    (("bn.search.score=k2",), {"learn_structure/hill_climb", "compare_structures", "summarize"}),
    (("bn.search.order=[]",), {"learn_structure/fixed", "learn_structure/hill_climb", "learn_structure/pc",
                               "compare_structures", "summarize"}),
    (("bn.structure=pc",), set()),  # a job's wildcard
    (("ablation=shape",), {"learn_autoencoder", "learn_svm", "learn_point", "evaluate_point", "plan", "summarize"}),
    (("ablation=no_shape",), {"learn_effects", "learn_svm", "learn_point", "evaluate_point", "plan", "summarize"}),
    (("learn_seed=1",), EVERY_STAGE - DATA - {"track_init", "oracle"}),
    # a featurizer key: every shard's features and all after them, the oracle's and planner's
    # closed-loop perception too; the split's key: the gather and what learns from its rows
    (("perception.median_size=3",), EVERY_STAGE - {"simulate", "scene_figure", "track_init"}),
    (("perception.test_fraction=0.2",), EVERY_STAGE - {"simulate", "scene_figure", "featurize", "oracle", "track_init"}),
    (("sim.camera.noise_variance_cm2=0.3",), EVERY_STAGE - {"track_init"}),
    (("seed=3",), EVERY_STAGE - {"track_init"}),
    # more shards: the same shards and more of them, so only the gather on; longer shards: new
    # data for what learns; the same scenes for the oracle and the figure either way
    (("sim.n_shards=3",), EVERY_STAGE - {"simulate", "featurize", "scene_figure", "oracle", "track_init"}),
    (("sim.interactions_per_shard=30",), EVERY_STAGE - {"scene_figure", "oracle", "track_init"}),
])
def test_an_override_moves_exactly_the_stages_it_changes(overrides, stages):
    assert moved(*overrides) == stages


def test_a_key_given_twice_takes_the_last_value_as_hydra_does():
    assert compose("smoke", ["plan.episodes=2", "plan.episodes=10"]).plan.episodes == 10  # Hydra's rule
    run = variants.resolve("smoke", ["plan.episodes=2", "plan.episodes=10"])
    assert run.stage_overrides["plan"] == ("plan.episodes=10",)
    assert variants.resolve("smoke", ["plan.episodes=10", "plan.episodes=2"]).stage_overrides["plan"] == ("plan.episodes=2",)


def test_the_same_overrides_in_another_order_make_the_same_run():
    given = ["paths.results=out", "exp_name=smk", "tracking.uri=http://h:1", "tracking=server", "ablation=pca",
             "learn_seed=1"]
    assert variants.folder_overrides(given) == variants.folder_overrides(given[::-1]) == \
        ["exp_name=smk", "paths.results=out"]
    assert variants.tracking_overrides(given) == variants.tracking_overrides(given[::-1])
    assert variants.resolve("smoke", given) == variants.resolve("smoke", given[::-1])


@pytest.mark.parametrize("spellings, written", [
    (["plan.threshold=0.2", "plan.threshold=0.20", "plan.threshold=2e-1"], "plan.threshold=0.2"),
    (["sim.camera.far=4", "sim.camera.far=4.0"], "sim.camera.far=4"),  # the schema reads either as 4.0
    (["sim.actions=[push_left,lift]", "sim.actions=[ push_left, lift ]"], "sim.actions=[push_left,lift]"),
    (["+bn.nodes.extra=1.50", "+bn.nodes.extra=1.5"], "+bn.nodes.extra=1.5"),
    (["perception.flag=True", "perception.flag=true"], "perception.flag=true"),
    # forcing a key every composition holds is setting it
    (["++plan.episodes=10", "plan.episodes=10", "++plan.episodes=10.0"], "plan.episodes=10"),
    (["++bn.search.score=k2", "bn.search.score=k2"], "bn.search.score=k2"),
    # a contract's key is there only where its file sets it, a new node's key never
    (["++dataset.fold=1"], "++dataset.fold=1"),
    (["++bn.nodes.extra=1"], "++bn.nodes.extra=1"),
    # ablations that choose different config groups compose alike in either order
    (["ablation=[pca,no_shape]", "ablation=[no_shape, pca]"], "ablation=[no_shape,pca]"),
])
def test_a_value_written_another_way_makes_the_same_variant(spellings, written):
    """Before, each spelling had its own folder, and the same jobs ran again in it."""
    assert {tuple(variants.effective([s])) for s in spellings} == {(written,)}


def test_ablations_in_either_order_compose_the_same_configuration():
    """The premise of writing an ablation list sorted, for the shipped ablations."""
    one, other = (compose("smoke", [f"ablation=[{a},{b}]"]) for a, b in (("pca", "no_shape"), ("no_shape", "pca")))
    assert OmegaConf.to_container(one) == OmegaConf.to_container(other)


def test_the_order_of_ablations_that_set_keys_or_share_a_group_is_kept(tmp_path, monkeypatch):
    (tmp_path / "ablation").mkdir()
    for name, text in {"a": "defaults:\n  - override /cluster: pca\n", "b": "defaults:\n  - override /inputs: shape\n",
                       "c": "defaults:\n  - override /cluster: raw\n",
                       "own": "# @package _global_\ndefaults:\n  - override /bn: mle\nseed: 3\n"}.items():
        (tmp_path / "ablation" / f"{name}.yaml").write_text(text)
    monkeypatch.setattr(config, "CONF_DIR", tmp_path)
    assert config.ablations_commute(["b", "a"])
    assert not config.ablations_commute(["c", "a"])  # both choose cluster: the last one's choice counts
    assert not config.ablations_commute(["own", "a"])  # its seed could meet another's
    assert not config.ablations_commute(["b", "nope"])  # Hydra's composition names the unknown one
    assert variants.canonical("ablation=[c,a]") == "ablation=[c,a]"
    assert variants.canonical("ablation=[own,a]") == "ablation=[own,a]"


@pytest.mark.parametrize("override", ["exp_name='1'", "a.b='x,y'", "a.b=1,2", "~a.b",
                                      "sim.camera={far:4.0}", "a.b=nan"])
def test_a_value_that_would_read_otherwise_written_back_is_kept_as_typed(override):
    # '1' written back as 1 would be a number, x,y a sweep; nan is not equal to itself
    assert variants.effective([override]) == [override]


def test_both_spellings_of_a_value_share_the_variants_folders():
    assert variants.resolve("smoke", ["plan.threshold=0.20"]) == variants.resolve("smoke", ["plan.threshold=0.2"])
    assert variants.resolve("smoke", ["++plan.episodes=10"]) == variants.resolve("smoke", ["plan.episodes=10"])


def test_each_seed_of_a_study_is_its_own_run_whatever_learn_seed_the_command_line_gives():
    from aff.study import design

    roots = {seed: variants.resolve("smoke", overrides).root("learn_point")
             for _, seed, overrides in design.study_runs("smoke", "smoke", ["learn_seed=5"]) if _ == "base"}
    assert roots[1].name == "learn_seed=1" and roots[0] != roots[1]


@pytest.mark.parametrize("override, expected", [
    ("experiment=smoke", "expected --config experiment=smoke"),
    ("dataset=icub_hand_posture", "expected --config dataset=icub_hand_posture"),
    ("perception.batch_size=7", "a runtime key"),
    ("sim.compression_level=9", "conf/experiment/<name>.yaml"),
    ("ae.bottleneck=3", "each job takes ae.bottleneck from its output path"),
    ("+sim.shard=1", "each job takes sim.shard from its output path"),
    ("hydra.verbose=true", "gives each job its Hydra settings"),
])
def test_an_override_no_job_would_see_is_refused_by_the_workflow(override, expected):
    with pytest.raises(ValueError, match=expected.replace("+", r"\+").replace(".", r"\.").replace("<", "<")):
        variants.check_workflow_overrides(["ablation=pca", override])
    variants.check_workflow_overrides(["ablation=pca", "dataset.dir=/data", "tracking=server", "learn_seed=2"])


@pytest.mark.parametrize("overrides, stages", [
    (("bn.estimator=mle",), {"dataset_fold", "summarize_dataset"}),
    # how a numeric node is made discrete is the folds'; the table keeps its columns as numbers
    (("dataset.nodes.hand.k=2",), {"dataset_fold", "summarize_dataset"}),
    (("dataset.nodes.effect_x.edges=[-0.05,0.05]",), {"dataset_fold", "summarize_dataset"}),
    # a categorical node's columns are the table's text: the import reads each node's method
    (("dataset.nodes.hand.method=categorical", "~dataset.nodes.hand.k"), set(DATASET_STAGES)),
    (("dataset.dir=/elsewhere", "cluster.space=pca"), set()),  # where, and a key no stage of the dataset reads
])
def test_a_dataset_run_moves_only_its_own_stages(overrides, stages):
    assert moved("dataset=icub_hand_posture", *overrides) == stages


@pytest.mark.parametrize("override", ["sim.camera.far=3", "perception.gaussian_sigma=1",
                                      "bn.equivalent_sample_size=5.0", "eval.latent_views=[[30.0,45.0],[80,0]]"])
def test_a_default_written_another_way_is_the_base_run_and_reruns_nothing(override):
    """3 for the float 3.0 (and 5.0 for conf's 5) is the value the schema and the apps read: no
    variant, and every rerun trigger the base run's (the trigger used to hash 3 and 3.0 apart, so
    the base run's jobs ran again in its own folder, and once more without the override)."""
    from aff.config import composed, stage_hash

    assert moved(override) == set()
    base, other = composed("smoke", ()), composed("smoke", (override,))
    assert {s: stage_hash(other, s) for s in EVERY_STAGE} == {s: stage_hash(base, s) for s in EVERY_STAGE}


def test_overrides_valid_only_together_all_name_the_variant():
    # a node switched to k-means needs its k and no bin edges: any two alone are no valid contract
    switch = ("dataset.nodes.effect_x.method=kmeans", "~dataset.nodes.effect_x.edges=[-0.06,-0.025,0.025,0.06]",
              "+dataset.nodes.effect_x.k=3")
    run = variants.resolve("smoke", ["dataset=icub_hand_posture", *switch])
    assert {stage for stage in STAGES if run.is_variant(stage)} == set(DATASET_STAGES)
    assert run.stage_overrides["dataset_fold"] == tuple(sorted(switch))


def test_a_logging_job_is_told_where_to_log_but_not_the_ui_port():
    given = ["tracking=server", "tracking.uri=http://h:1", "tracking.ui_port=5001", "ablation=pca", "trackingx=1"]
    assert variants.tracking_overrides(given) == ["tracking.uri=http://h:1", "tracking=server"]  # sorted


def test_each_stage_is_named_after_the_overrides_that_change_it():
    run = variants.resolve("smoke", ["learn_seed=1", "ablation=no_shape", "sim.compression_level=9"])
    assert run.name == "ablation=no_shape,learn_seed=1"
    root = run.exp_dir / variants.VARIANTS_DIR
    assert run.root("learn_autoencoder") == root / "learn_seed=1"  # the autoencoder never sees effects
    assert run.root("learn_effects") == root / "ablation=no_shape,learn_seed=1"
    assert run.root("featurize") == run.exp_dir
    paths = ExperimentPaths.of_run(run)
    assert paths.features == run.exp_dir / "features.parquet"
    assert paths.ae_model(2).parent == root / "learn_seed=1" / "ae" / "bottleneck~2"
    assert paths.point(5, 2).metrics == root / "ablation=no_shape,learn_seed=1" / "sweep/object_k~5/bottleneck~2/metrics.json"


def test_the_base_run_keeps_the_experiments_paths():
    run = variants.resolve("smoke", [])
    assert run.name == variants.BASE and ExperimentPaths.of_run(run) == ExperimentPaths(run.exp_dir)


@pytest.mark.parametrize("overrides", [["sim.shard=1", "tracking.enabled=false"], ["exp_name=smoke_b"], ["learn_seed=1"]])
def test_a_job_finds_the_paths_its_resolved_run_gives(tmp_path, overrides):
    # the experiment's own jobs take their folder from their config without resolving; a variant resolves
    overrides = [*overrides, f"paths.results={tmp_path}"]
    paths = job_paths("learn_autoencoder", "smoke", overrides, compose("smoke", overrides))
    run = variants.resolve("smoke", overrides)
    assert paths == ExperimentPaths.of_run(run)
    assert (paths.root("learn_autoencoder") / variants.RECORD).is_file() == run.is_variant("learn_autoencoder")


def test_an_override_that_changes_nothing_names_nothing():
    # learn_seed defaults to seed (0): stating it again is the base run
    assert moved("learn_seed=0") == set()
    run = variants.resolve("smoke", ["learn_seed=0", "cluster.space=pca"])
    assert run.stage_overrides["learn_point"] == ("cluster.space=pca",)


def test_exp_name_picks_another_experiment_folder_not_a_variant():
    run = variants.resolve("smoke", ["exp_name=smoke_b", "cluster.space=pca"])
    assert run.exp_dir.name == "smoke_b" and run.root("learn_point").parent.parent == run.exp_dir


def test_a_folder_recorded_for_other_overrides_is_refused(tmp_path):
    folder = tmp_path / "variants" / "cluster.space=pca"
    variants.claim(folder, ["cluster.space=pca"])
    variants.claim(folder, ["cluster.space=pca"])  # the same variant again: fine
    record = (folder / variants.RECORD).read_text()
    with pytest.raises(variants.VariantError, match=r"records the overrides \['cluster.space=pca'\]"):
        variants.claim(folder, ["cluster.space=raw"])
    assert (folder / variants.RECORD).read_text() == record


def test_unsafe_characters_do_not_make_paths():
    assert variants.folder_name(["sweep.object_k=[5,7]", "a.b=x/y"]) == "a.b=x_y,sweep.object_k=[5,7]"


@pytest.mark.parametrize("text, key, expected", [
    ("variants: {base: []}\nseeds: [0, one]\n", "study bad: seeds[1]", "an integer"),
    ("variants: {base: []}\nseeds: [0, 0]\n", "study bad: seeds", "each item at most once"),
    ("variants: {base: []}\npoints: [[7, 3], [5, 2], [7, 3]]\n", "study bad: points", "each item at most once"),
    ("variants: {base: [], fast: [perception.batch_size=7]}\n", "study bad: variant fast", "a runtime key"),
    ("variants: {my-variant: []}\n", "study bad: variants[my-variant]", "matching"),
    ("variants: {base: []}\nreference: pca\n", "study bad: reference", r"one of its variants \['base'\]"),
    # YAML keeps the last of a key given twice: the pca variant would vanish
    ("variants:\n  base: []\n  x: [ablation=pca]\n  x: [ablation=raw]\n", "study bad", r'(?s)key \'x\' given twice.*bad.yaml", line 4'),
    ("variants: {base: [}\n", "study bad", "a YAML mapping of the study's keys"),
    ("variants: {base: [], s: [learn_seed=3]}\nseeds: [0]\n", "study bad: variant s",
     r"no learn_seed: the study runs every variant with each of its seeds \[0\]"),
    # its jobs log where the command line says: tracking.enabled=false was silently ignored
    ("variants: {base: [], u: [ablation=pca, tracking.enabled=false]}\n", "study bad: variant u",
     r"no tracking keys: every variant of a study .* logs where the whole study does"),
    ("variants: {base: [], u: [tracking=server]}\n", "study bad: variant u", r"no tracking keys"),
    # its jobs were given the command line's folder: they wrote into results/<exp>/, not results/elsewhere/
    ("variants: {base: [], e: [exp_name=elsewhere]}\n", "study bad: variant e",
     r"no experiment folder keys: every variant of a study runs in the same experiment folder"),
    ("variants: {base: [], e: [paths.results=/tmp/x]}\n", "study bad: variant e", r"no experiment folder keys"),
    ("variants: {base: []}\npoints: [[1, 2]]\n", "study bad: points[0]", "object_k, its first number, of 2 or more"),
])
def test_a_bad_study_names_its_key_and_what_was_expected(tmp_path, monkeypatch, text, key, expected):
    from aff.config import ConfigError
    from aff.study import design

    monkeypatch.setattr(design, "STUDY_DIR", tmp_path)
    (tmp_path / "bad.yaml").write_text(text)
    with pytest.raises(ConfigError, match=expected) as err:
        design.load_study("bad")
    assert err.value.key == key


@pytest.mark.parametrize("given, points, expected", [
    # the smoke run's 2 shards leave the base run 43 train rows; the variant's 1 leaves 22
    ([], "[[23, 2]]",
     r"= \[23, 2\]: expected at most the 22 train rows as object categories.* \(variant few, seed 0\)"),
    ([], "[[5, 43]]", r"= \[5, 43\]: expected a bottleneck below the 43 object features \(variant base, seed 0\)"),
])
def test_a_study_point_its_runs_cannot_learn_is_refused(tmp_path, monkeypatch, given, points, expected):
    # a study point is no sweep point, so the sweep's checks do not see it
    from aff.config import ConfigError
    from aff.study import design

    monkeypatch.setattr(design, "STUDY_DIR", tmp_path)
    (tmp_path / "bad.yaml").write_text(f"variants: {{base: [], few: [sim.n_shards=1]}}\npoints: {points}\n")
    with pytest.raises(ConfigError, match=expected) as err:
        design.study_runs("smoke", "bad", given)
    assert err.value.key == "study bad: points"


def test_a_study_variant_that_does_not_compose_is_named(tmp_path, monkeypatch):
    from aff.config import ConfigError
    from aff.study import design

    monkeypatch.setattr(design, "STUDY_DIR", tmp_path)
    (tmp_path / "bad.yaml").write_text("variants: {base: [], odd: [ablation=nope]}\n")
    with pytest.raises(ConfigError, match="variant odd") as err:
        design.study_runs("smoke", "bad")
    assert "Available options in 'ablation'" in str(err.value)


@pytest.mark.parametrize("study, refused, same_as", [
    # the default, 1.0, written as an integer: the base run
    ("{base: [], sigma: [perception.gaussian_sigma=1], pca: [ablation=pca]}", "sigma", "base"),
    # what the pca ablation sets, in its own key: before, two folders of the same runs
    ("{base: [], pca: [ablation=pca], space: [cluster.space=pca]}", "space", "pca"),
])
def test_a_study_variant_that_changes_nothing_its_comparison_reads_is_refused(tmp_path, monkeypatch, study, refused,
                                                                              same_as):
    from aff.config import ConfigError
    from aff.study import design

    monkeypatch.setattr(design, "STUDY_DIR", tmp_path)
    (tmp_path / "bad.yaml").write_text(f"variants: {study}\n")
    with pytest.raises(ConfigError, match=rf"expected overrides that change what its runs learn or evaluate; .* its "
                                          rf"runs are those of variant '{same_as}' \(seed 0\)$") as err:
        design.study_runs("smoke", "bad")
    assert err.value.key == f"study bad: variant {refused}"


def test_a_study_variant_that_pins_every_seed_learn_seed_feeds_is_refused(tmp_path, monkeypatch):
    """Before, its two seeds read one run, and the comparison showed a spread of 0 over n = 2."""
    from aff.config import ConfigError
    from aff.study import design

    monkeypatch.setattr(design, "STUDY_DIR", tmp_path)
    (tmp_path / "bad.yaml").write_text("variants: {base: [], fixed: [cluster.seed=5, ae.seed=5, svm.seed=5]}\n"
                                       "seeds: [0, 1]\n")
    with pytest.raises(ConfigError, match=r"overrides that leave its seeds apart; with these, its seeds 0 and 1 are "
                                          r"one run") as err:
        design.study_runs("smoke", "bad")
    assert err.value.key == "study bad: variant fixed"
    (tmp_path / "bad.yaml").write_text("variants: {base: [], fixed: [cluster.seed=5]}\nseeds: [0, 1]\n")
    assert len(design.study_runs("smoke", "bad")) == 4  # ae.seed and svm.seed still follow the seeds


def test_a_command_line_override_that_makes_two_study_variants_one_is_named(tmp_path, monkeypatch):
    from aff.config import ConfigError
    from aff.study import design

    monkeypatch.setattr(design, "STUDY_DIR", tmp_path)
    (tmp_path / "two.yaml").write_text("variants: {base: [], pca: [ablation=pca]}\n")
    given = ["cluster.space=pca"]  # every variant has it: the base run becomes the pca variant's
    with pytest.raises(ConfigError, match=r"its runs are those of variant 'base' .*; every variant has the command "
                                          r"line's overrides \['cluster.space=pca'\] too") as err:
        design.study_runs("smoke", "two", given)
    assert err.value.key == "study two: variant pca"


def test_a_study_variant_that_sets_a_key_of_the_command_lines_is_refused(tmp_path, monkeypatch):
    """Before, overrides=[ablation=pca] was silently lost in the no_shape variant: the last value wins."""
    from aff.config import ConfigError
    from aff.study import design

    monkeypatch.setattr(design, "STUDY_DIR", tmp_path)
    (tmp_path / "two.yaml").write_text("variants: {base: [], no_shape: [ablation=no_shape]}\n")
    with pytest.raises(ConfigError, match=r"no key that the command line's overrides \['ablation=pca'\] set too: "
                                          r"the variant's \['ablation=no_shape'\] would replace them") as err:
        design.study_runs("smoke", "two", ["ablation=pca"])
    assert err.value.key == "study two: variant no_shape"
    assert len(design.study_runs("smoke", "two", ["cluster.space=pca"])) == 2  # other keys combine


def _hand_run_dir(*overrides):
    """Where ``python -m aff.apps.gather_features <overrides>`` has Hydra record its config."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    from aff.config import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = hydra_compose(config_name="config", overrides=list(overrides), return_hydra_config=True)
    cfg.hydra.job.name = "gather_features"
    return Path(cfg.hydra.run.dir)


def test_a_stage_run_by_hand_as_a_variant_keeps_off_the_workflow_jobs_hydra_record():
    workflow_job = ExperimentPaths.from_config(compose("smoke", ["paths.results=out"])).hydra_dir("gather_features")
    assert _hand_run_dir("experiment=smoke", "paths.results=out") == workflow_job  # the same job
    assert _hand_run_dir("experiment=smoke", "paths.results=out", "perception.normal_neighbor=3") == \
        workflow_job / "perception.normal_neighbor=3"


def test_the_hydra_folder_leaves_out_exactly_the_keys_that_pick_the_experiment_folder():
    from aff.config import CONF_DIR

    hydra = yaml.safe_load((CONF_DIR / "config.yaml").read_text())["hydra"]
    assert set(hydra["job"]["config"]["override_dirname"]["exclude_keys"]) == {"experiment", *variants.FOLDER_KEYS}


def test_a_study_with_command_line_overrides_compares_in_their_own_folder():
    """Before, every set of overrides wrote results/<exp>/studies/<study>/, each replacing the last."""
    from aff.study.design import study_dir

    exp = Path("results/smoke")
    assert study_dir(exp, "smoke") == study_dir(exp, "smoke", ["learn_seed=5"]) == exp / "studies" / "smoke"
    given = ["eval.curve_points=11", "eval.calibration_bins=5"]
    assert study_dir(exp, "smoke", given) == study_dir(exp, "smoke", given[::-1]) == \
        exp / "variants" / "eval.calibration_bins=5,eval.curve_points=11" / "studies" / "smoke"
    assert study_dir(exp, "smoke", ["tracking=server"]) == exp / "studies" / "smoke"  # where runs log names nothing
