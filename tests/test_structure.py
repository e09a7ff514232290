"""Structure learning (aff.learn.structure, aff.learn.factored): a known graph recovered from
its samples, white lists, black lists and orders honoured by every structure, the fixed graph
on three nodes answering as the paper's network does, the factored nodes' states, and bad
lists refused at config time naming the node."""

from __future__ import annotations

import json

import networkx as nx
import numpy as np
import pandas as pd
import pytest

from aff.config import ConfigError, compose, validate
from aff.evaluate.queries import ask
from aff.evaluate.structure import compare_structures, learn_structure, write_metrics
from aff.learn.bayesnet import AffordanceNetwork
from aff.learn.factored import factored_table, read_node_table
from aff.learn.nodes import FACTORED_NODES, default_order
from aff.learn.structure import Knowledge, accuracies, fit_network, impose, learn_edges
from synthetic_features import synthetic_features

# A known network of 8 nodes: two roots, a collider, chains and a second collider.
TRUE_EDGES = [("A", "C"), ("B", "C"), ("C", "D"), ("D", "E"), ("B", "F"), ("F", "G"), ("E", "H"), ("G", "H")]
CARD = {"A": 2, "B": 3, "C": 3, "D": 2, "E": 3, "F": 2, "G": 3, "H": 2}
BN = {"estimator": "bayes", "prior_type": "BDeu", "equivalent_sample_size": 5.0, "pseudo_count": 1.0}


def search(**changes) -> dict:
    base = {"score": "bic", "max_indegree": 4, "significance": 0.01, "max_cond_vars": 3, "white_list": [],
            "black_list": [], "order": []}
    return {**base, **changes}


def sample(n: int, seed: int = 0) -> pd.DataFrame:
    """Ancestral samples of the known network, with CPTs far from uniform (each parent
    configuration puts most mass on a state of its own) so that every edge matters."""
    rng = np.random.default_rng(seed)
    graph = nx.DiGraph(TRUE_EDGES)
    data: dict[str, np.ndarray] = {}
    for node in nx.topological_sort(graph):
        parents = sorted(graph.predecessors(node))
        configs = int(np.prod([CARD[p] for p in parents])) if parents else 1
        cpt = rng.dirichlet(np.full(CARD[node], 0.3), size=configs)
        cpt = 0.5 * cpt + 0.5 * np.eye(CARD[node])[np.arange(configs) % CARD[node]]
        index = np.ravel_multi_index([data[p] for p in parents], [CARD[p] for p in parents]) if parents else np.zeros(n, int)
        u = rng.random(n)[:, None]
        data[node] = (u > np.cumsum(cpt[index], axis=1)).sum(axis=1)
    return pd.DataFrame({k: data[k] for k in CARD})


@pytest.fixture(scope="module")
def samples() -> pd.DataFrame:
    return sample(20_000)


def roles_all_effect() -> dict[str, str]:
    return {n: "effect" for n in CARD}


def skeleton(edges) -> set[frozenset]:
    return {frozenset(e) for e in edges}


def test_hill_climb_with_bic_recovers_the_skeleton_of_a_known_graph(samples):
    edges, imposed = learn_edges(samples, "hill_climb", roles_all_effect(), CARD, search())
    wrong = skeleton(edges) ^ skeleton(TRUE_EDGES)
    assert len(wrong) <= 1, f"wrong edges: {wrong}"
    assert imposed == 0


@pytest.mark.parametrize("score", ["k2", "bdeu"])
def test_the_other_scores_search_too(samples, score):
    edges, _ = learn_edges(samples, "hill_climb", roles_all_effect(), CARD, search(score=score))
    assert nx.is_directed_acyclic_graph(nx.DiGraph(edges))
    # K2 is no score-equivalent score: from the empty graph its climb lands in a poorer optimum
    # here (7 of the 8 true edges and 5 extra), so only the true edges are asked for
    assert len(skeleton(TRUE_EDGES) & skeleton(edges)) >= 7


def test_a_skeleton_check_that_cannot_fail_would_be_caught(samples):
    # half the data's edges black-listed both ways: the skeleton must then be wrong
    black = [list(e) for a, b in TRUE_EDGES[:4] for e in ((a, b), (b, a))]
    edges, _ = learn_edges(samples, "hill_climb", roles_all_effect(), CARD, search(black_list=black))
    assert len(skeleton(edges) ^ skeleton(TRUE_EDGES)) > 1


@pytest.mark.parametrize("structure", ["fixed", "hill_climb", "pc"])
def test_black_listed_edges_never_appear(samples, structure):
    roles = {**roles_all_effect(), "A": "object", "B": "action"}
    black = [["A", "C"], ["C", "D"], ["B", "C"], ["G", "H"]]
    edges, _ = learn_edges(samples, structure, roles, CARD, search(black_list=black))
    assert not {tuple(e) for e in black} & set(edges)
    assert nx.is_directed_acyclic_graph(nx.DiGraph(edges))


@pytest.mark.parametrize("structure", ["fixed", "hill_climb", "pc"])
def test_an_order_is_respected_even_against_the_data(samples, structure):
    # tiers that put the true children first: every learned edge must still point forward
    order = [["H", "G", "E"], ["D", "F"], ["A", "B", "C"]]
    roles = {**roles_all_effect(), "H": "object", "A": "effect"}
    edges, _ = learn_edges(samples, structure, roles, CARD, search(order=order))
    tier = {n: i for i, t in enumerate(order) for n in t}
    assert edges, "no edge learned"
    assert all(tier[a] <= tier[b] for a, b in edges), edges


@pytest.mark.parametrize("structure", ["fixed", "hill_climb", "pc"])
def test_white_listed_edges_are_always_there(samples, structure):
    white = [["A", "H"], ["F", "D"]]  # not in the true graph
    edges, _ = learn_edges(samples, structure, roles_all_effect(), CARD, search(white_list=white))
    assert {("A", "H"), ("F", "D")} <= set(edges)


def test_impose_turns_a_forbidden_edge_around_or_drops_it():
    knowledge = Knowledge(black=(("b", "a"),), order=(("a", "b"), ("c",)))
    edges, changed = impose([("c", "a"), ("b", "a"), ("a", "b")], knowledge)
    # c -> a breaks the order: turned around; b -> a is black-listed and its reverse is there already
    assert edges == [("a", "b"), ("a", "c")] and changed == 2


def test_the_fixed_graph_on_three_nodes_answers_as_the_papers_network():
    rng = np.random.default_rng(1)
    n = 3000
    obj, act = rng.integers(0, 4, n), rng.integers(0, 4, n)
    eff = (obj + act + (rng.random(n) < 0.3)) % 3
    table = pd.DataFrame({"object": obj, "action": act, "effect": eff})
    train, test = table.iloc[:2500], table.iloc[2500:]
    roles = {"object": "object", "action": "action", "effect": "effect"}
    card = {"object": 4, "action": 4, "effect": 3}
    edges, _ = learn_edges(train, "fixed", roles, card, search())
    assert sorted(edges) == [("action", "effect"), ("object", "effect")]
    network = fit_network(edges, train, card, BN)
    paper = AffordanceNetwork(object_k=4, effect_k=3).fit(train)
    # the same CPTs, hence the same log-likelihood and answers
    got = accuracies(network, roles, test)
    want = ask(paper, {v: test[v].to_numpy() for v in roles})
    for q in ("effect", "object", "action"):
        assert got[q] == pytest.approx(float((want[q].y_pred == want[q].y_true).mean()))
    p = paper.joint()
    expected = np.log(p[test["object"].to_numpy(), test["action"].to_numpy(), test["effect"].to_numpy()])
    assert network.log_likelihood(test) == pytest.approx(expected)
    assert network.n_parameters() == 3 + 3 + 4 * 4 * 2
    assert network.joint().sum() == pytest.approx(1.0)


def test_factored_nodes_from_features():
    df = synthetic_features(600, seed=2)
    nodes = {"shape_k": 4, "shape_change_k": 3, "position_bins": 3, "displacement_edges": [-0.05, -0.01, 0.01, 0.05]}
    cluster = {"n_init": 2, "max_iter": 100, "seed": 0}
    table, description = factored_table(df, nodes, cluster)
    assert list(table.columns) == ["interaction_id", "split", *FACTORED_NODES]
    gone = (df["init_visibility"] + df["effect_visibility"] < 0.5).to_numpy()
    assert gone.any() and (~gone).any()
    assert (table["visibility_change"].to_numpy() == gone).all()
    for node in ("dx", "dy", "dz"):
        assert (table.loc[gone, node] == 5).all() and (table.loc[~gone, node] < 5).all()
    assert (table.loc[gone, "shape_change"] == 3).all()
    # a push to the left (+y, about 12 cm) lands in dy's top bin [0.05, inf)
    left = (df["action"] == "push_left").to_numpy() & ~gone
    moved = (df["effect_y_min"] + df["effect_y_max"]).to_numpy() / 2 > 0.05
    assert (table.loc[left & moved, "dy"] == 4).all() and (left & moved).any()
    # equal-frequency position bins on the train rows
    counts = table.loc[table["split"] == "train", "position_x"].value_counts(normalize=True)
    assert counts.min() > 0.3
    for name, node in description["nodes"].items():
        assert table[name].max() < len(node["states"])


def test_the_stage_writes_edges_figure_metrics_and_the_comparison(tmp_path):
    df = synthetic_features(800, seed=3)
    nodes = {"shape_k": 4, "shape_change_k": 3, "position_bins": 2, "displacement_edges": [-0.05, -0.01, 0.01, 0.05]}
    table, description = factored_table(df, nodes, {"n_init": 2, "max_iter": 100, "seed": 0})
    table.to_parquet(tmp_path / "nodes.parquet")
    (tmp_path / "nodes.json").write_text(json.dumps(description))
    dirs = {}
    for structure in ("fixed", "hill_climb", "pc"):
        dirs[structure] = tmp_path / structure
        metrics, edges = learn_structure(tmp_path / "nodes.parquet", tmp_path / "nodes.json", dirs[structure],
                                         structure=structure, search=search(order=default_order()), bn=BN)
        write_metrics(metrics, dirs[structure])
        assert (dirs[structure] / "dag.png").stat().st_size > 1000
        assert set(edges.columns) == {"source", "target", "in_fixed_graph"}
        for key in ("n_parameters", "test_log_likelihood", "accuracy.effect", "accuracy.object", "accuracy.action",
                    "accuracy.effect.dy"):
            assert key in metrics
        assert metrics["test_log_likelihood"] < 0
    fixed = json.loads((dirs["fixed"] / "metrics.json").read_text())
    assert fixed["n_edges"] == 4 * 5  # (the action and 3 object nodes) x 5 effect nodes
    comparison, report = compare_structures(dirs, tmp_path / "nodes.json")
    assert list(comparison["structure"]) == ["fixed", "hill_climb", "pc"]
    assert "### hill_climb" in report and "supported:" in report and "dropped:" in report
    _, roles, cardinality = read_node_table(tmp_path / "nodes.parquet", tmp_path / "nodes.json")
    assert roles["dx"] == "effect" and cardinality["visibility_change"] == 2


@pytest.mark.parametrize("override, key, named", [
    ("bn.search.white_list=[[action,teleport]]", "bn.search.white_list[0]", "'teleport'"),
    ("bn.search.black_list=[[shape,dx],[wobble,dy]]", "bn.search.black_list[1]", "'wobble'"),
    ("bn.search.order=[[action,shape,position_x],[visibility_change,dx,dy,dz,shape_change]]", "bn.search.order",
     "'position_y' is missing"),
    ("bn.search.order=[[action,shape,position_x,position_y],[dx,dy,dz,shape_change,spin]]", "bn.search.order",
     "'spin' is none of"),
    ("bn.search.white_list=[[dx,dy],[dy,dz],[dz,dx]]", "bn.search.white_list", "dx -> dy -> dz -> dx is a cycle"),
    ("bn.search.white_list=[[dx,shape]]", "bn.search.white_list[0]", "order allows"),
    ("bn.search.white_list=[[shape,dx]] bn.search.black_list=[[shape,dx]]", "bn.search.white_list[0]",
     "black-listed"),
])
def test_bad_lists_and_orders_are_refused_naming_the_node(override, key, named):
    with pytest.raises(ConfigError, match=named) as err:
        validate(compose("smoke", override.split(" ")))
    assert err.value.key == key


def test_no_order_and_good_lists_are_accepted():
    validate(compose("smoke", ["bn.search.order=[]", "bn.search.white_list=[[dx,dy],[dy,dz]]",
                               "bn.search.black_list=[[dz,dx]]"]))


def test_a_table_brings_its_own_nodes():
    # another dataset's columns: the same checks, against its names
    with pytest.raises(ConfigError, match="'grip'"):
        Knowledge.of(search(black_list=[["grip", "slip"]]), ["push", "slip"])
    assert Knowledge.of(search(order=[["push"], ["slip"]]), ["push", "slip"]).allows(("push", "slip"))
