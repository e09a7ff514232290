"""Imported datasets (aff.datasets): the import of both public shapes, the grouped folds, the
nodes' states, the baselines, the planted relations recovered, and every bad input refused."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest

import aff.config
from aff.datasets import crossval, files, importer
from aff.datasets.files import DatasetError, check_headers
from aff.datasets.folds import grouped_folds
from aff.datasets.states import NodeStates
from aff.learn.structure import Network
from synthetic_datasets import EFFS_HEADER, SALVI_HEADER, VIEWS, icub_effect, write_icub, write_salvi

pytestmark = pytest.mark.filterwarnings("ignore::FutureWarning")


def read_raw(path, sep: str = ",") -> pd.DataFrame:
    """A public set's file as the set's own tools would read it: the rows' trailing commas dropped."""
    return pd.read_csv(io.StringIO(path.read_text().replace(",\n", "\n")), sep=sep, dtype=None)


def contract(name: str, folder, *overrides: str) -> tuple[dict, dict]:
    """(the dataset contract with defaults, its files in ``folder``; the whole config as a plain
    mapping). Composed once per overrides (``composed`` caches): ``dataset.dir`` only says where."""
    cfg = aff.config.validate(aff.config.composed("paper", (f"dataset={name}", *overrides)))
    return {**aff.config.dataset_contract(cfg), "dir": str(folder)}, aff.config.to_container(cfg)


@pytest.fixture
def icub(tmp_path):
    return write_icub(tmp_path / "icub")


@pytest.fixture
def salvi(tmp_path):
    return write_salvi(tmp_path / "salvi")


def cross_validate(dataset: dict, plain: dict) -> pd.DataFrame:
    """Every fold's scores, stacked."""
    frame = importer.build(dataset, plain["seed"])
    roles = aff.config.dataset_roles(dataset)
    return pd.concat([crossval.evaluate_fold(frame, dataset, roles, f, bn=plain["bn"], svm=plain["svm"],
                                             eval_cfg=plain["eval"], n_init=4, max_iter=100, seed=0)[1]["scores"]
                      for f in range(dataset["folds"])], ignore_index=True)


def mean_accuracy(scores: pd.DataFrame, question: str, method: str, target: str = "all") -> float:
    rows = scores[(scores.question == question) & (scores.method == method) & (scores.target == target)]
    return float(rows.accuracy.mean())


# --- the import -------------------------------------------------------------------------

def test_icub_import_derives_effects_and_averages_the_views(icub):
    dataset, plain = contract("icub_hand_posture", icub)
    frame = importer.build(dataset, 0)
    raw = read_raw(icub / "all_effs.txt")
    assert len(frame) == len(raw) == 245
    np.testing.assert_allclose(frame["effect.dx"], raw.finalX - raw.initX)
    np.testing.assert_allclose(frame["effect.dy"], raw.finalY - raw.initY)
    # the bent hand's rows end in a comma: read as if they did not, and averaged over its 13 views
    desc = read_raw(icub / "all_desc.txt")
    bent = desc[desc.postureName == "bent"]
    assert len(bent) == 13
    np.testing.assert_allclose(frame.loc[raw.postureName == "bent", "hand.nu03"], bent.nu03.mean())
    lego = desc[desc.postureName == "ylego"].nu11.mean()
    np.testing.assert_allclose(frame.loc[raw.objectName == "ylego", "object.nu11"], lego)
    assert "hand.convexityDefects" not in frame.columns
    assert (frame.view == 0).all() and frame.group.nunique() == 245


def test_views_kept_as_rows_make_every_combination_in_the_trials_fold(icub):
    dataset, _ = contract("icub_hand_posture", icub, "dataset.descriptors.hand.views=rows",
                          "dataset.descriptors.object.views=rows")
    frame = importer.build(dataset, 0)
    raw = read_raw(icub / "all_effs.txt")
    views = raw.postureName.map(VIEWS) * raw.objectName.map(VIEWS)  # every hand view with every object view
    assert len(frame) == views.sum()
    per_trial = frame.groupby("trial")
    assert (per_trial.size().to_numpy() == views.to_numpy()).all()
    assert (per_trial.view.nunique().to_numpy() == views.to_numpy()).all()
    assert (per_trial.fold.nunique() == 1).all()  # a trial's view rows never split over folds


def test_salvi_import_keeps_the_categories(salvi):
    dataset, _ = contract("salvi_affordances", salvi)
    frame = importer.build(dataset, 0)
    raw = pd.read_csv(salvi / "affdata.txt", sep="\t", dtype=str)
    assert list(frame["shape.Shape"]) == list(raw.Shape)
    assert list(frame["effect.contact"]) == list(raw.Contact)
    assert list(frame.action) == list(raw.Action)


def test_the_canonical_table_is_written_with_its_sources(icub, tmp_path):
    import pyarrow.parquet as pq

    dataset, _ = contract("icub_hand_posture", icub)
    frame = importer.build(dataset, 0)
    path = tmp_path / "trials.parquet"
    importer.write(frame, dataset, path)
    pd.testing.assert_frame_equal(pd.read_parquet(path), frame)
    assert set(files.source_digests(dataset)) == {"all_effs.txt", "all_desc.txt"}
    assert b"aff.sources" in pq.read_schema(path).metadata


# --- the folds --------------------------------------------------------------------------

@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_grouped_split_never_leaks_a_group_and_is_balanced(seed):
    rng = np.random.default_rng(seed)
    groups = rng.integers(0, 40, size=1000).astype(str)
    folds = grouped_folds(groups, 5, seed)
    assert pd.Series(folds).groupby(groups).nunique().eq(1).all()
    assert set(folds) == set(range(5))
    sizes = np.bincount(folds)
    assert sizes.max() - sizes.min() <= pd.Series(groups).value_counts().max()
    np.testing.assert_array_equal(folds, grouped_folds(groups, 5, seed))  # deterministic


def test_derived_groups_keep_their_trials_together(icub):
    dataset, _ = contract("icub_hand_posture", icub, "dataset.group=[postureName,objectName]", "dataset.folds=3")
    frame = importer.build(dataset, 0)
    assert frame.group.nunique() == 6
    assert frame.groupby("group").fold.nunique().eq(1).all()


# --- states, baselines, inference -------------------------------------------------------

def test_fixed_bins_put_a_value_on_an_edge_in_the_bin_above():
    rows = pd.DataFrame({"effect.dx": [-0.1, -0.06, -0.03, 0.0, 0.025, 0.07]})
    states = NodeStates("effect_x", {"method": "bins", "edges": [-0.06, -0.025, 0.025, 0.06]}, ["effect.dx"])
    states.fit(rows, rows)
    assert list(states.transform(rows)) == [0, 1, 1, 2, 3, 4]
    assert states.meanings[0] == "dx in [-inf, -0.06)" and states.n_states == 5


def test_two_binned_columns_make_a_state_per_combination():
    rows = pd.DataFrame({"effect.a": [-1.0, 1.0, -1.0, 1.0], "effect.b": [-1.0, -1.0, 1.0, 1.0]})
    states = NodeStates("e", {"method": "bins", "edges": [0.0]}, ["effect.a", "effect.b"]).fit(rows, rows)
    assert list(states.transform(rows)) == [0, 2, 1, 3] and states.n_states == 4


def test_pca_bins_are_equal_frequency_on_the_train_rows():
    rng = np.random.default_rng(0)
    rows = pd.DataFrame({"x.a": rng.normal(size=900), "x.b": rng.normal(size=900) * 0.01})
    states = NodeStates("x", {"method": "pca_bins", "components": 1, "bins": 3}, ["x.a", "x.b"]).fit(rows, rows)
    assert np.bincount(states.transform(rows)).tolist() == [300, 300, 300]


def test_k_means_needs_as_many_distinct_train_rows_as_clusters():
    # 6 rows, 2 distinct: K-means would leave a state of no train row
    rows = pd.DataFrame({"hand.a": [0.1, 0.1, 0.1, 0.9, 0.9, 0.9], "hand.b": [1.0, 1.0, 1.0, 2.0, 2.0, 2.0]})
    NodeStates("hand", {"method": "kmeans", "k": 2}, ["hand.a", "hand.b"]).fit(rows, rows)
    with pytest.raises(ValueError, match=r"node 'hand': its 6 train rows hold 2 distinct values of \['hand.a', "
                                         r"'hand.b'\], too few for k = 3 .*dataset.nodes\[hand\].k <= 2"):
        NodeStates("hand", {"method": "kmeans", "k": 3}, ["hand.a", "hand.b"]).fit(rows, rows)


def test_categorical_states_are_the_sorted_values_of_every_row():
    every = pd.DataFrame({"c.v": ["red", "blue", "green", "blue"]})
    states = NodeStates("c", {"method": "categorical"}, ["c.v"]).fit(every.iloc[:2], every)
    assert states.meanings == ["blue", "green", "red"]
    assert list(states.transform(every)) == [2, 0, 1, 0]


def test_the_lookup_table_takes_the_mode_per_evidence_and_the_majority_elsewhere():
    evidence = np.array([[0, 0], [0, 0], [0, 0], [1, 0], [1, 0], [1, 1]])
    y = np.array([2, 2, 1, 0, 1, 1])  # (1, 0): a tie of 0 and 1 goes to 0
    test = np.array([[0, 0], [1, 0], [1, 1], [0, 1]])
    assert list(crossval.lookup(evidence, y, test, 3)) == [2, 0, 1, 1]  # (0, 1) unseen: majority 1


def test_network_query_gives_the_posterior_worked_out_by_hand():
    # a -> b: p(a) = [0.3, 0.7], p(b | a=0) = [0.9, 0.1], p(b | a=1) = [0.2, 0.8]
    net = Network(("a", "b"), {"a": 2, "b": 2}, {"a": (), "b": ("a",)},
                  {"a": np.array([0.3, 0.7]), "b": np.array([[0.9, 0.2], [0.1, 0.8]])})
    posterior = net.query(["a"], {"b": np.array([0, 1])})
    np.testing.assert_allclose(posterior, [[0.27 / 0.41, 0.14 / 0.41], [0.03 / 0.59, 0.56 / 0.59]])
    np.testing.assert_allclose(net.query(["a", "b"], {}), [[0.27, 0.03, 0.14, 0.56]])


# --- planted relations ------------------------------------------------------------------

@pytest.mark.slow
def test_icub_shape_planted_effects_are_recovered(icub):
    dataset, plain = contract("icub_hand_posture", icub)
    scores = cross_validate(dataset, plain)
    chance = mean_accuracy(scores, "effect", "majority")
    assert mean_accuracy(scores, "effect", "bn_fixed") > chance + 0.5
    assert mean_accuracy(scores, "effect", "bn_fixed") >= mean_accuracy(scores, "effect", "lookup") - 0.02
    assert mean_accuracy(scores, "effect", "bn_fixed", "effect_y") > 0.85  # taps move sideways, by the action
    assert mean_accuracy(scores, "object", "bn_fixed") > 0.85  # the pear moves further than the lego piece
    assert mean_accuracy(scores, "effect_from_action", "bn_fixed") < mean_accuracy(scores, "effect", "bn_fixed") - 0.2


def test_the_planted_displacements_are_the_ones_the_table_holds(icub):
    raw = read_raw(icub / "all_effs.txt")
    expected = np.array([icub_effect(h, o, a) for h, o, a in raw[["postureName", "objectName", "action"]].to_numpy()])
    np.testing.assert_allclose(raw.finalX - raw.initX, expected[:, 0], atol=0.03)


@pytest.mark.slow
def test_salvi_shape_planted_effects_are_recovered(salvi):
    dataset, plain = contract("salvi_affordances", salvi)
    scores = cross_validate(dataset, plain)
    for node in ("contact", "hand_velocity", "object_velocity"):
        assert (mean_accuracy(scores, "effect", "bn_fixed", node)
                > mean_accuracy(scores, "effect", "majority", node) + 0.25)
    assert mean_accuracy(scores, "action", "bn_fixed") > 0.8


@pytest.mark.slow
def test_structure_learning_finds_the_planted_parents_of_a_dataset(salvi):
    dataset, plain = contract("salvi_affordances", salvi, "bn.structures=[hill_climb]")
    frame = importer.build(dataset, 0)
    roles = aff.config.dataset_roles(dataset)
    _, tables, _ = crossval.evaluate_fold(frame, dataset, roles, 0, bn=plain["bn"], svm=plain["svm"],
                                          eval_cfg=plain["eval"], n_init=4, max_iter=100, seed=0)
    assert set(tables["edges"].structure) == {"hill_climb"}
    edges = set(map(tuple, tables["edges"][["source", "target"]].to_numpy()))
    assert {("action", "contact"), ("action", "object_velocity")} <= edges
    assert not any(a == "color" for a, _ in edges)  # the colour causes nothing
    assert ("shape", "object_velocity") in edges  # a tapped circle rolls


# --- bad input --------------------------------------------------------------------------

def test_a_missing_column_is_named_with_its_file(icub):
    (icub / "all_effs.txt").write_text((icub / "all_effs.txt").read_text().replace("finalX", "finalx", 1))
    dataset, _ = contract("icub_hand_posture", icub)
    with pytest.raises(DatasetError, match=r"all_effs.txt, column 'finalX': missing; dataset.effects\[dx\] needs it"):
        check_headers(dataset)


@pytest.mark.parametrize("text, expected", [("", "empty file"), ("\nExp\tAction\n", "a blank line")])
def test_a_file_without_a_header_on_its_first_line_is_refused(salvi, text, expected):
    (salvi / "affdata.txt").write_text(text)
    dataset, _ = contract("salvi_affordances", salvi)
    with pytest.raises(DatasetError, match=rf"affdata.txt, line 1: {expected}; expected .*header line naming the columns"):
        check_headers(dataset)


def test_a_column_named_twice_in_a_header_is_named_before_the_import(icub):
    effs = icub / "all_effs.txt"
    header, rest = effs.read_text().split("\n", 1)
    names = header.split(",")
    renamed = names.index("initu")
    names[renamed] = "initX"  # now initX twice: which one would the import read?
    effs.write_text(",".join(names) + "\n" + rest)
    dataset, _ = contract("icub_hand_posture", icub)
    with pytest.raises(DatasetError, match=r"all_effs.txt, column 'initX', line 1: the header names 'initX' more than once"):
        check_headers(dataset)


def test_a_missing_file_says_where_to_put_it(tmp_path):
    dataset, _ = contract("salvi_affordances", tmp_path / "nowhere")
    with pytest.raises(DatasetError, match="affdata.txt: no such file; download"):
        check_headers(dataset)


def _replace_line(path, line: int, old: str, new: str) -> None:
    lines = path.read_text().splitlines()
    assert old in lines[line - 1]
    lines[line - 1] = lines[line - 1].replace(old, new, 1)
    path.write_text("\n".join(lines) + "\n")


def test_an_undeclared_action_is_named_with_its_line(icub):
    _replace_line(icub / "all_effs.txt", 8, ",tapFromLeft,", ",poke,")
    dataset, _ = contract("icub_hand_posture", icub)
    with pytest.raises(DatasetError, match=r"all_effs.txt, column 'action', line 8: action 'poke' is not declared"):
        importer.build(dataset, 0)


def test_descriptors_of_entities_no_trial_meets_are_not_read(icub):
    """Before, a bad cell of the lemon, which no trial uses, refused the import, blamed on 'hand'."""
    before = importer.build(contract("icub_hand_posture", icub)[0], 0)
    lines = (icub / "all_desc.txt").read_text().splitlines()
    first_lemon = next(i for i, line in enumerate(lines) if line.startswith("lemon,"))
    fields = lines[first_lemon].split(",")
    fields[2] = "n/a"  # eccentricity
    lines[first_lemon] = ",".join(fields)
    (icub / "all_desc.txt").write_text("\n".join(lines) + "\n")
    pd.testing.assert_frame_equal(importer.build(contract("icub_hand_posture", icub)[0], 0), before)


def test_group_columns_whose_joined_values_agree_are_two_groups(salvi):
    """Joined by "|", ("x|y", "z") and ("x", "y|z") were one group, and so one fold."""
    table = pd.read_csv(salvi / "affdata.txt", sep="\t", dtype=str)
    odd = table.index % 2 == 1
    table["Color"], table["Shape"] = np.where(odd, "x|y", "x"), np.where(odd, "z", "y|z")
    table.to_csv(salvi / "affdata.txt", sep="\t", index=False)
    dataset, _ = contract("salvi_affordances", salvi, "dataset.group=[Color,Shape]", "dataset.folds=2")
    frame = importer.build(dataset, 0)
    assert frame.group.nunique() == 2 and frame.fold.nunique() == 2


def test_a_non_numeric_descriptor_is_named_with_its_line(icub):
    lines = (icub / "all_desc.txt").read_text().splitlines()
    fields = lines[5].split(",")
    fields[2] = "n/a"  # eccentricity
    lines[5] = ",".join(fields)
    (icub / "all_desc.txt").write_text("\n".join(lines) + "\n")
    dataset, _ = contract("icub_hand_posture", icub)
    with pytest.raises(DatasetError, match=r"all_desc.txt, column 'eccentricity', line 6: 'n/a' is not a number"):
        importer.build(dataset, 0)


@pytest.mark.parametrize("column, cell", [("ObjVel", ""), ("ObjVel", "NaN"), ("Color", "nan")])
def test_a_missing_value_of_a_categorical_node_is_named_with_its_line(salvi, column, cell):
    lines = (salvi / "affdata.txt").read_text().splitlines()
    fields = lines[14].split("\t")
    fields[SALVI_HEADER.index(column)] = cell
    lines[14] = "\t".join(fields)
    (salvi / "affdata.txt").write_text("\n".join(lines) + "\n")
    dataset, _ = contract("salvi_affordances", salvi)
    with pytest.raises(DatasetError, match=rf"affdata.txt, column '{column}', line 15: a missing value \('{cell}'\); "
                                           r".* is categorical and needs a state in every row \(1 such rows\)"):
        importer.build(dataset, 0)


def test_a_missing_group_is_named_with_its_line(salvi):
    """Before, the trials with an empty group cell became one group, and so one fold, silently."""
    lines = (salvi / "affdata.txt").read_text().splitlines()
    for i in (3, 9):
        lines[i] = "\t" + lines[i].split("\t", 1)[1]
    (salvi / "affdata.txt").write_text("\n".join(lines) + "\n")
    dataset, _ = contract("salvi_affordances", salvi, "dataset.group=[Exp]")
    with pytest.raises(DatasetError, match=r"affdata.txt, column 'Exp', line 4: a missing value \(''\); dataset.group "
                                           r"names each trial's group, whose trials share a fold \(2 such rows\)"):
        importer.build(dataset, 0)


def _read(tmp_path, text: str, delimiter: str = ","):
    (tmp_path / "t.csv").write_bytes(text.encode())
    return files.read_table(tmp_path, {"file": "t.csv", "delimiter": delimiter, "header": True})


@pytest.mark.parametrize("text, line, expected", [
    # before, the open quote read every later line into one cell: 2 of 4 trials were silently lost
    ('a\tnote\n1\tok\n2\t"slipped, retried\n3\tok\n4\tok\n', 3, "unexpected end of data in the row that starts here"),
    # a later quote closed it: the rows between were one cell
    ('a\tnote\n1\t"slipped\n2\tok\n3\tok"\n4\tok\n', 2, "a quoted cell runs over a line break, to line 4"),
    ('a\tnote\n1\t"ok"x\n2\tok\n', 2, "expected after"),
])
def test_a_stray_quote_is_refused_naming_the_line_of_its_row(tmp_path, text, line, expected):
    with pytest.raises(DatasetError, match=expected) as info:
        _read(tmp_path, text, "\t")
    assert info.value.line == line


def test_cells_rows_and_lines_as_spreadsheets_write_them(tmp_path):
    # a space before a quoted cell, empty columns after the last one, rows of spaces or empty
    # cells only, CRLF: before, '"b"' was a state of its own and ",,," a row of the wrong length
    text = 'a,b,,\r\n1, "b",,\r\n   \r\n,,,\r\n\r\n2,c\r\n3,"d ""e"""\r\n'
    table = _read(tmp_path, text)
    assert table.columns.tolist() == ["a", "b"]
    assert table.to_dict("list") == {"a": ["1", "2", "3"], "b": ["b", "c", 'd "e"']}
    assert [files.line_of(table, row) for row in range(3)] == [2, 6, 7]


def test_a_file_that_is_not_utf8_is_named_with_the_line_of_its_first_such_byte(salvi):
    lines = (salvi / "affdata.txt").read_text().splitlines()
    lines[40] = lines[40].replace("\t", "\tjaune\u00e9", 1)  # past the first block a decoder reads
    (salvi / "affdata.txt").write_bytes(("\n".join(lines) + "\n").encode("latin-1"))
    dataset, _ = contract("salvi_affordances", salvi)
    with pytest.raises(DatasetError, match=r"affdata.txt, line 41: byte 0xe9 is not UTF-8; expected a UTF-8 text file"):
        check_headers(dataset)  # at snakemake -n, before any job


def test_a_byte_order_mark_is_no_part_of_the_first_column(salvi):
    plain, _ = contract("salvi_affordances", salvi)
    expected = importer.build(plain, 0)
    path = salvi / "affdata.txt"
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())  # as spreadsheet programs save UTF-8
    check_headers(plain)
    pd.testing.assert_frame_equal(importer.build(plain, 0), expected)


def test_an_entity_without_descriptors_is_named(icub):
    _replace_line(icub / "all_effs.txt", 3, "fortyfive,", "curled,")
    dataset, _ = contract("icub_hand_posture", icub)
    with pytest.raises(DatasetError, match=r"all_effs.txt, column 'postureName', line 3: 'curled' has no row in "
                                           r".*all_desc.txt"):
        importer.build(dataset, 0)


def test_a_group_column_that_makes_one_group_is_refused(salvi):
    text = (salvi / "affdata.txt").read_text().splitlines()
    rows = [text[0]] + ["1\t" + line.split("\t", 1)[1] for line in text[1:]]
    (salvi / "affdata.txt").write_text("\n".join(rows) + "\n")
    dataset, _ = contract("salvi_affordances", salvi, "dataset.group=[Exp]")
    with pytest.raises(DatasetError, match=r"column 'Exp': the group columns \['Exp'\] make 1 group\(s\), fewer than"):
        importer.build(dataset, 0)


def _set_column(path, column: str, value: str) -> None:
    table = pd.read_csv(path, sep="\t", dtype=str)
    table[column] = value
    table.to_csv(path, sep="\t", index=False)


def test_a_node_of_one_value_is_refused_naming_its_column(salvi):
    # the set with one contact state: pgmpy's PC made such a node a neighbour of every other
    _set_column(salvi / "affdata.txt", "Contact", "long")
    dataset, _ = contract("salvi_affordances", salvi)
    with pytest.raises(DatasetError, match=r"affdata.txt, column 'Contact': every row gives node 'contact' the same "
                                           r"value \['long'\]: one state, nothing to learn"):
        importer.build(dataset, 0)


def test_a_table_of_one_action_is_refused(salvi):
    _set_column(salvi / "affdata.txt", "Action", "grasp")
    dataset, _ = contract("salvi_affordances", salvi)
    with pytest.raises(DatasetError, match=r"affdata.txt, column 'Action': every trial has the action 'grasp'; the "
                                           r"network needs two actions at least \(dataset.action.values is "
                                           r"\['grasp', 'tap', 'touch'\]\)"):
        importer.build(dataset, 0)


def test_a_categorical_node_over_averaged_views_is_refused_before_the_import(icub):
    """Before, the import job refused it, after reading every file; the contract alone says it."""
    with pytest.raises(aff.config.ConfigError, match=r"'dataset.descriptors\[object\].views' = 'mean': expected rows: a "
                                                     r"categorical descriptor cannot be averaged over views"):
        contract("icub_hand_posture", icub, "dataset.nodes.object.method=categorical", "~dataset.nodes.object.k",
                 "dataset.descriptors.object.columns=[nu11]")


@pytest.mark.parametrize("override, key, expected", [
    ("dataset.nodes.effect_x.columns=[dz]", "dataset.nodes[effect_x].columns", "'dz' is none of"),
    ("dataset.descriptors.hand.entity=null", "dataset.descriptors[hand].entity", "exactly when a descriptor table"),
    ("bn.search.order=[[hand,object,action],[effect_x]]", "bn.search.order", "'effect_y' is missing"),
    ("bn.search.black_list=[[shape,effect_x]]", "bn.search.black_list[0]", "'shape' is none of"),
    ("dataset.nodes.hand.k=1", "dataset.nodes[hand].k", "a value >= 2"),
    ("++dataset.fold=5", "dataset.fold", "below dataset.folds = 5"),
    ("dataset.action.values=[push]", "dataset.action.values", "at least 2 item"),
    # before, the import read it as numbers and refused a cell "not a number", though no node needs it
    ("+dataset.effects.dz=[finalZ,initZ]", "dataset.effects[dz]", r"no node of \['effect_x', 'effect_y'\] names 'dz'"),
    # before, the object's table was read as the hand's, with a comma
    ("dataset.descriptors.object.table.delimiter=x", "dataset.descriptors[object].table.delimiter",
     r"',', as dataset.descriptors\[hand\].table.delimiter reads the same file 'all_desc.txt'"),
])
def test_bad_contracts_are_refused_naming_the_key(icub, override, key, expected):
    with pytest.raises(aff.config.ConfigError, match=expected) as info:
        contract("icub_hand_posture", icub, override)
    assert info.value.key == key


def test_the_effs_header_of_the_shapes_is_the_sets_own():
    assert EFFS_HEADER.split(",")[:3] == ["postureName", "objectName", "action"]


def test_a_binned_node_whose_rows_all_fall_in_one_bin_is_refused_at_the_import(icub):
    """Before, it passed, and PC made every other node a parent of its one state."""
    dataset, _ = contract("icub_hand_posture", icub, "dataset.nodes.effect_x.edges=[1.0,2.0]")
    with pytest.raises(DatasetError, match=r"all_effs.txt, column 'dx': every row falls in one bin of node 'effect_x' "
                                           r"\(\[1.0, 2.0\]\): one state"):
        importer.build(dataset, 0)


def test_more_joint_states_than_the_network_answers_from_are_refused_at_the_import(salvi):
    """Before, a fold found it after its structure searches (12 minutes in a measured case)."""
    path = salvi / "affdata.txt"
    table = pd.read_csv(path, sep="\t", dtype=str)
    for column in ("Color", "Size", "Shape"):  # a category per trial, in each of three nodes
        table[column] = [f"{column}{i}" for i in range(len(table))]
    table.to_csv(path, sep="\t", index=False)
    dataset, _ = contract("salvi_affordances", salvi)
    with pytest.raises(DatasetError, match=r"affdata.txt: \d+ joint states of the nodes \(\{'action': 3, .*'color': "
                                           rf"{len(table)},.*\), above the 20000000"):
        importer.build(dataset, 0)


@pytest.mark.parametrize("spec, columns", [
    ({"method": "categorical"}, ["x.a"]),
    ({"method": "kmeans", "k": 3}, ["x.a", "x.b"]),
    ({"method": "pca_bins", "components": 2, "bins": 3}, ["x.a", "x.b"]),
    ({"method": "bins", "edges": [0.0, 0.5]}, ["x.a", "x.b"]),
])
def test_the_states_known_before_the_folds_are_those_a_fold_fits(spec, columns):
    from aff.datasets.states import n_states

    rng = np.random.default_rng(0)
    rows = pd.DataFrame({"x.a": rng.integers(0, 4, 60).astype(float), "x.b": rng.normal(size=60)})
    if spec["method"] == "categorical":
        rows["x.a"] = rows["x.a"].astype(str)
    assert n_states(spec, columns, rows) == NodeStates("n", spec, columns).fit(rows, rows).n_states
