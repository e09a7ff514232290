"""The featurize stage end to end on tiny synthetic shards with the real contract."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute  # noqa: F401  (pa.compute)
import pyarrow.parquet as pq
import pytest

from aff import variants
from aff.data.features import STATES, columns, feature_names
from aff.data.shards import OBJECT_TYPES, ShardError
from aff.paths import ExperimentPaths
from aff.perception.featurize_shards import (
    features_schema,
    featurize_shard,
    featurize_shards,
    gather_features,
    shard_features_schema,
)
from aff.perception.split import split_labels
from synthetic_scenes import look_at_camera, perception_params, synthetic_rows, write_synthetic_shard

ROOT = Path(__file__).resolve().parents[1]
N_PER_SHARD = 28


@pytest.fixture(scope="module")
def camera():
    return look_at_camera(model="pinhole")


@pytest.fixture(scope="module")
def shards(tmp_path_factory, camera):
    d = tmp_path_factory.mktemp("shards")
    return [write_synthetic_shard(d / f"{i}.parquet", camera,
                                  synthetic_rows(N_PER_SHARD, camera, seed=i, shard=i, first_id=1000 * i))
            for i in range(2)]


@pytest.fixture(scope="module")
def features(shards, tmp_path_factory):
    out = tmp_path_factory.mktemp("out") / "features.parquet"
    featurize_shards(shards, out, perception_params(), test_fraction=0.5, seed=0, batch_size=16)
    return pq.read_table(out)


def test_columns_are_the_contract_in_order_with_their_dtypes(features):
    names = features.schema.names
    assert names[:3] == ["interaction_id", "action", "split"]
    expected = [c for s in STATES for c in columns(s, 18)]
    assert names[3:3 + len(expected)] == expected and len(expected) == 3 * 43
    assert names[3 + len(expected)] == "object_type"
    for c in expected:
        assert features.schema.field(c).type == pa.float32()
    assert features.schema.field("interaction_id").type == pa.int64()
    assert {"pose_before_x", "pose_after_qw", "object_size_2", "object_mass"} <= set(names)
    assert features.schema.equals(features_schema(18), check_metadata=False)


def test_one_row_per_interaction_with_effect_final_minus_init_and_no_nan(features):
    df = features.to_pandas()
    assert len(df) == 2 * N_PER_SHARD and df.interaction_id.is_unique
    for f in feature_names(18):
        np.testing.assert_allclose(df[f"effect_{f}"], df[f"final_{f}"] - df[f"init_{f}"], atol=1e-6)
    assert not df.isna().any().any()
    assert (df.init_visibility == 1).all()
    # the synthetic balls roll off the table when pushed; everything else stays in view
    gone = df.object_type.str.startswith("ball") & (df.action != "lift")
    assert (df.final_visibility == np.where(gone, 0, 1)).all()
    pushed = df[(df.action == "push_forward") & ~gone]
    np.testing.assert_allclose(pushed.effect_x_max, 0.08, atol=0.015)
    lifted = df[df.action == "lift"]
    np.testing.assert_allclose(lifted.effect_z_max, 0.10, atol=0.015)


def test_split_is_stratified_and_deterministic(features, shards, tmp_path):
    df = features.to_pandas()
    assert set(df.split) == {"train", "test"}
    per_stratum = df.groupby(["action", "object_type"]).split.apply(lambda s: (s == "test").sum())
    assert (per_stratum == 1).all()  # two interactions per stratum, half of them test
    again = tmp_path / "again.parquet"
    featurize_shards(shards, again, perception_params(median_size=3), test_fraction=0.5, seed=0)
    assert pq.read_table(again).column("split").to_pylist() == features.column("split").to_pylist()


def test_split_fraction_and_seed():
    ids = np.arange(4000)
    action = np.array(["lift", "push_left"])[ids % 2]
    obj = np.array(["ball_small", "box_large"])[(ids // 2) % 2]
    s0 = split_labels(ids, action, obj, 0.1, seed=0)
    assert (s0 == "test").sum() == 400
    for a in ("lift", "push_left"):
        for o in ("ball_small", "box_large"):
            assert ((s0 == "test") & (action == a) & (obj == o)).sum() == 100
    assert (split_labels(ids, action, obj, 0.1, seed=1) != s0).any()
    # strata too small for a tenth each still give round(0.1 * n) test rows, at most one each
    small_obj = np.array([f"o{k % 12}" for k in range(48)])
    few = split_labels(ids[:48], action[:48], small_obj, 0.1, seed=0)
    assert (few == "test").sum() == 5
    assert max(((few == "test") & (small_obj == o)).sum() for o in set(small_obj)) == 1
    perm = np.random.default_rng(0).permutation(len(ids))
    assert (split_labels(ids[perm], action[perm], obj[perm], 0.1, seed=0) == s0[perm]).all()


# ------------------------------------------------------------------ one job per shard, then the gather


@pytest.fixture(scope="module")
def three_shards(tmp_path_factory, camera):
    d = tmp_path_factory.mktemp("three")
    return [write_synthetic_shard(d / f"{i}.parquet", camera,
                                  synthetic_rows(N_PER_SHARD, camera, seed=10 + i, shard=i, first_id=1000 * i))
            for i in range(3)]


def _per_shard(shards, folder: Path, params=None) -> list[Path]:
    out = []
    for i, shard in enumerate(shards):
        out.append(folder / f"{i}.parquet")
        featurize_shard(shard, out[-1], params or perception_params(), batch_size=16)
    return out


def test_the_gathered_table_is_the_one_job_table_byte_for_byte(three_shards, tmp_path):
    one_job = tmp_path / "one_job.parquet"
    featurize_shards(three_shards, one_job, perception_params(), test_fraction=0.3, seed=0, batch_size=16)
    gathered = tmp_path / "features.parquet"
    gather_features(_per_shard(three_shards, tmp_path / "per_shard"), gathered, test_fraction=0.3, seed=0)
    assert gathered.read_bytes() == one_job.read_bytes()
    table = pq.read_table(gathered)
    assert table.equals(pq.read_table(one_job)) and table.schema.metadata == pq.read_table(one_job).schema.metadata
    assert table.column("shard").to_pylist() == [i for i in range(3) for _ in range(N_PER_SHARD)]  # shard order


def test_the_split_is_assigned_over_all_rows_not_per_shard(three_shards, tmp_path):
    gathered = gather_features(_per_shard(three_shards, tmp_path), tmp_path / "f.parquet", test_fraction=0.3, seed=0)
    df = gathered.to_pandas()
    whole = split_labels(df.interaction_id.to_numpy(), df.action.to_numpy(), df.object_type.to_numpy(), 0.3, 0)
    assert (df.split.to_numpy() == whole).all()
    assert (df.split == "test").sum() == round(0.3 * len(df))
    # each shard apportioning its own test places would give another split (28 strata of one row per shard)
    per_shard = np.concatenate([split_labels(g.interaction_id.to_numpy(), g.action.to_numpy(), g.object_type.to_numpy(),
                                             0.3, 0) for _, g in df.groupby("shard", sort=True)])
    assert (per_shard != whole).any()


@pytest.mark.parametrize("fraction, train, test", [(0.001, 3 * N_PER_SHARD, 0), (0.999, 0, 3 * N_PER_SHARD)])
def test_a_split_with_an_empty_side_names_the_fraction_and_writes_nothing(fraction, train, test, three_shards,
                                                                           tmp_path):
    files = _per_shard(three_shards, tmp_path)
    out = tmp_path / "features.parquet"
    with pytest.raises(ValueError, match=rf"perception.test_fraction = {fraction} of {3 * N_PER_SHARD} interactions "
                                         rf"makes {train} train and {test} test rows"):
        gather_features(files, out, test_fraction=fraction, seed=0)
    assert not out.exists()


def test_a_shards_features_depend_on_that_shard_alone(three_shards, tmp_path):
    files = _per_shard(three_shards, tmp_path / "a")
    again = tmp_path / "again.parquet"
    featurize_shard(three_shards[1], again, perception_params(), batch_size=5)  # another batching, same rows
    assert again.read_bytes() == files[1].read_bytes()
    assert pq.read_table(files[1]).schema.equals(shard_features_schema(18), check_metadata=False)
    # gathered with other shards, shard 1's rows keep every value; only the split may move
    features = [c for c in features_schema(18).names if c != "split"]
    with_0 = gather_features(files[:2], tmp_path / "01.parquet", 0.3, 0).to_pandas().set_index("interaction_id")
    with_2 = gather_features(files[1:], tmp_path / "12.parquet", 0.3, 0).to_pandas().set_index("interaction_id")
    ids = pq.read_table(files[1]).column("interaction_id").to_pylist()
    assert with_0.loc[ids, features[1:]].equals(with_2.loc[ids, features[1:]])


def test_the_gather_refuses_shards_featurized_alike_no_more_and_writes_nothing(three_shards, tmp_path):
    files = _per_shard(three_shards[:2], tmp_path)
    other = tmp_path / "other.parquet"
    featurize_shard(three_shards[2], other, perception_params(median_size=3))
    out = tmp_path / "features.parquet"
    out.write_text("previous")
    with pytest.raises(ShardError, match=r"other.parquet: featurized with the perception settings .*"
                                         r"\"median_size\": 3.*featurize them again"):
        gather_features([*files, other], out, 0.3, 0)
    (tmp_path / "text.parquet").write_text("no Parquet file")
    for bad, message in ((tmp_path / "missing.parquet", "does not exist; run the featurize stage first"),
                         (tmp_path / "text.parquet", "not a readable shard features file"),
                         (three_shards[0], "no perception settings in its metadata")):  # a shard, not its features
        with pytest.raises(ShardError, match=message) as info:
            gather_features([files[0], bad], out, 0.3, 0)
        assert str(bad) in str(info.value)
    with pytest.raises(ShardError, match="interaction_id 0 occurs more than once across the shards"):
        gather_features([files[0], files[0]], out, 0.3, 0)
    assert out.read_text() == "previous" and not list(tmp_path.glob(".features.parquet.*"))


def test_a_bad_shard_fails_its_featurize_job_before_any_image_is_featurized(shards, tmp_path, monkeypatch):
    import aff.perception.featurize_shards as stage
    calls = []
    monkeypatch.setattr(stage, "_shard_table", lambda *a: calls.append(a))
    bad = _rewrite(shards[1], tmp_path / "1.parquet", lambda t: t.set_column(
        t.schema.get_field_index("interaction_id"), "interaction_id", pa.array([7] * t.num_rows, pa.int64())))
    with pytest.raises(ShardError, match=r"interaction_id 7 occurs more than once in .*1.parquet"):
        featurize_shard(bad, tmp_path / "features/1.parquet", perception_params())
    assert calls == [] and not (tmp_path / "features").exists()


# ------------------------------------------------------------------ bad input


def _rewrite(src, dst, table_fn=lambda t: t, metadata=None):
    table = pq.read_table(src)
    table = table_fn(table)
    meta = table.schema.metadata if metadata is None else metadata
    pq.write_table(table.replace_schema_metadata(meta), dst)
    return dst


@pytest.mark.parametrize("case, message", [
    ("missing_column", r"column 'range_after' missing"),
    ("wrong_type", r"column 'object_mass' has type double"),
    ("truncated", r"not a readable Parquet file"),
    ("not_parquet", r"not a readable Parquet file"),
    ("no_camera", r"no camera model"),
    ("bad_action", r"column 'action' has values \['jump'\]"),
    ("short_blob", r"column 'range_before', rows 0\.\.27"),
    ("missing_file", r"does not exist"),
    ("empty", r"no interactions \(0 rows\)"),
])
def test_bad_shard_is_named_and_nothing_is_written(case, message, shards, tmp_path):
    bad = tmp_path / "1.parquet"
    if case == "missing_column":
        _rewrite(shards[1], bad, lambda t: t.drop_columns(["range_after"]))
    elif case == "wrong_type":
        _rewrite(shards[1], bad, lambda t: t.set_column(t.schema.get_field_index("object_mass"), "object_mass",
                                                        t["object_mass"].cast(pa.float64())))
    elif case == "truncated":
        bad.write_bytes(Path(shards[1]).read_bytes()[:5000])
    elif case == "not_parquet":
        bad.write_text("interaction_id,action\n1,lift\n")
    elif case == "no_camera":
        _rewrite(shards[1], bad, metadata={b"other": b"x"})
    elif case == "bad_action":
        _rewrite(shards[1], bad, lambda t: t.set_column(t.schema.get_field_index("action"), "action",
                                                        pa.array(["jump"] * t.num_rows)))
    elif case == "short_blob":
        _rewrite(shards[1], bad, lambda t: t.set_column(t.schema.get_field_index("range_before"), "range_before",
                                                        pa.array([b"\x00" * 10] * t.num_rows, pa.binary())))
    elif case == "empty":
        _rewrite(shards[1], bad, lambda t: t.slice(0, 0))
    out = tmp_path / "features.parquet"
    out.write_text("previous")
    with pytest.raises(ShardError, match=message) as info:
        featurize_shards([shards[0], bad], out, perception_params(), 0.1, 0)
    assert str(bad) in str(info.value)
    assert out.read_text() == "previous"  # an earlier result survives a failed run
    assert not list(tmp_path.glob(".features.parquet.*"))


def test_a_bad_last_shard_fails_before_the_first_is_featurized(shards, tmp_path, monkeypatch):
    import aff.perception.featurize_shards as stage
    calls = []
    monkeypatch.setattr(stage, "_shard_table", lambda *a: calls.append(a))
    bad = tmp_path / "bad.parquet"
    bad.write_bytes(b"PAR1 not really")
    with pytest.raises(ShardError, match="bad.parquet"):
        featurize_shards([shards[0], bad], tmp_path / "f.parquet", perception_params(), 0.1, 0)
    assert calls == []


def test_duplicate_interaction_ids_are_refused(shards, tmp_path):
    with pytest.raises(ShardError, match="interaction_id 0 occurs more than once"):
        featurize_shards([shards[0], shards[0]], tmp_path / "f.parquet", perception_params(), 0.1, 0)


# ------------------------------------------------------------------ the Hydra app


@pytest.mark.slow  # app processes
def test_hydra_apps_featurize_the_configured_shards_and_gather_them(shards, tmp_path):
    exp = tmp_path / "results" / "smoke"
    (exp / "shards").mkdir(parents=True)
    for i, s in enumerate(shards):
        (exp / "shards" / f"{i}.parquet").write_bytes(Path(s).read_bytes())
    keys = ["experiment=smoke", f"paths.results={tmp_path / 'results'}", "perception.n_bins=9",
            "perception.test_fraction=0.5"]

    def app(name, *extra):
        return subprocess.run([sys.executable, "-m", f"aff.apps.{name}", *keys, *extra,
                               f"hydra.run.dir={tmp_path / 'hydra' / name}"], cwd=ROOT, capture_output=True, text=True)

    for name in ("featurize", "gather_features"):  # sim.shard null: every shard, one after another
        done = app(name)
        assert done.returncode == 0, done.stderr
    # a perception override is a variant: the split's key names the gather's folder alone, the
    # shards are the experiment's
    run = ExperimentPaths.of_run(variants.resolve("smoke", keys[1:]))
    assert run.shard_features(1) == exp / "variants" / "perception.n_bins=9" / "features" / "1.parquet"
    assert run.features == exp / "variants" / "perception.n_bins=9,perception.test_fraction=0.5" / "features.parquet"
    table = pq.read_table(run.features)
    assert table.num_rows == 2 * N_PER_SHARD
    assert [c for c in table.schema.names if c.startswith("init_")] == columns("init", 9)
    bad = app("featurize", "sim.shard=0", "perception.median_size=4")
    assert bad.returncode != 0 and "perception.median_size" in bad.stderr


def test_feature_figures_are_written(features, tmp_path):
    from aff.apps.feature_figures import example_interaction, plot_feature_figures
    path = tmp_path / "features.parquet"
    pq.write_table(features, path)
    written = plot_feature_figures(path, tmp_path / "figures")
    assert [p.name for p in written] == ["features_cylinder.png", "features_by_object.png"]
    for p in written:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000
    # the paper's figure shows a cylinder; an experiment that simulates none (sim.objects) gets its first type's
    df = features.to_pandas()
    cylinders = df[df.object_type.str.startswith("cylinder")]
    assert example_interaction(df).interaction_id == cylinders.interaction_id.min()
    no_cylinder = df[~df.object_type.str.startswith("cylinder")]
    first = [t for t in OBJECT_TYPES if t in set(no_cylinder.object_type)][0]
    assert example_interaction(no_cylinder).interaction_id == no_cylinder[no_cylinder.object_type == first].interaction_id.min()
    pq.write_table(pa.Table.from_pandas(no_cylinder, preserve_index=False), path)
    assert [p.name for p in plot_feature_figures(path, tmp_path / "figures")] == [p.name for p in written]
