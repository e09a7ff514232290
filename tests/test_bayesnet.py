"""The affordance network: Bayes' rule by hand, agreement with pgmpy, persistence, errors."""

import itertools

import numpy as np
import pandas as pd
import pytest

from aff.learn.bayesnet import VARIABLES, AffordanceNetwork

# Tiny data set, counts written down: (object, action, effect) x count. Actions 2 and 3 never occur.
COUNTS = {(0, 0, 0): 3, (0, 0, 1): 1, (0, 1, 1): 2, (1, 0, 0): 1, (1, 1, 0): 1, (1, 1, 1): 2}


def tiny_df() -> pd.DataFrame:
    rows = [key for key, n in COUNTS.items() for _ in range(n)]
    return pd.DataFrame(rows, columns=list(VARIABLES))


@pytest.fixture(scope="module")
def tiny_mle() -> AffordanceNetwork:
    return AffordanceNetwork(object_k=2, effect_k=2, estimator="mle").fit(tiny_df())


def test_cpts_are_relative_frequencies(tiny_mle):
    np.testing.assert_allclose(tiny_mle.p_object_, [6 / 10, 4 / 10])
    np.testing.assert_allclose(tiny_mle.p_action_, [5 / 10, 5 / 10, 0, 0])
    np.testing.assert_allclose(tiny_mle.p_effect_[0, 0], [3 / 4, 1 / 4])
    np.testing.assert_allclose(tiny_mle.p_effect_[1, 1], [1 / 3, 2 / 3])


def test_posteriors_by_hand(tiny_mle):
    q = tiny_mle.query
    # eq. 5: p(a|o=0,e=1) ∝ p(e=1|o=0,a) p(a) = (1/4 * 1/2, 1 * 1/2, 0, 0)
    np.testing.assert_allclose(q("action", {"object": 0, "effect": 1})[0], [1 / 5, 4 / 5, 0, 0])
    # eq. 6: p(o|a=1,e=1) ∝ p(e=1|o,a=1) p(o) = (1 * 0.6, 2/3 * 0.4)
    np.testing.assert_allclose(q("object", {"action": 1, "effect": 1})[0], [9 / 13, 4 / 13])
    # eq. 7: p(e=0|o=0) = 3/4 * 1/2 + 0 * 1/2
    np.testing.assert_allclose(q("effect", {"object": 0})[0], [3 / 8, 5 / 8])
    # eq. 8: p(e=0|a=0) = 3/4 * 0.6 + 1 * 0.4
    np.testing.assert_allclose(q("effect", {"action": 0})[0], [0.85, 0.15])
    # p(e=0) = 1/2 (0.6 * 3/4 + 0 + 0.4 * 1 + 0.4 * 1/3) = 59/120
    np.testing.assert_allclose(q("effect")[0], [59 / 120, 61 / 120])
    # eqs. 9, 10: p(a=0|e=0) = 0.85 * 0.5 / (59/120); p(o=0|e=0) = 3/8 * 0.6 / (59/120)
    np.testing.assert_allclose(q("action", {"effect": 0})[0], [51 / 59, 8 / 59, 0, 0])
    np.testing.assert_allclose(q("object", {"effect": 0})[0], [27 / 59, 32 / 59])
    # joint p(a,o|e=0): axes in the order asked
    joint = q(("action", "object"), {"effect": 0})
    assert joint.shape == (1, 4, 2)
    # p(a,o|e=0) = p(e=0|o,a) p(o) p(a) / p(e=0): (3/4*0.6, 1*0.4; 0, 1/3*0.4) * 0.5 * 120/59
    np.testing.assert_allclose(joint[0, :2], np.array([[27, 24], [0, 8]]) / 59)
    np.testing.assert_allclose(q(("object", "action"), {"effect": 0})[0], joint[0].T)


def test_batched_evidence_matches_single_rows(tiny_mle):
    objects = np.array([0, 1, 1, 0])
    batch = tiny_mle.query("effect", {"object": objects, "action": 1})
    assert batch.shape == (4, 2)
    for i, o in enumerate(objects):
        np.testing.assert_array_equal(batch[i], tiny_mle.query("effect", {"object": int(o), "action": 1})[0])
    named = tiny_mle.query("effect", {"object": 0, "action": ["push_left", "push_right"]})
    np.testing.assert_array_equal(named, tiny_mle.query("effect", {"object": 0, "action": [0, 1]}))


def test_zero_probability_evidence_gives_nan_rows(tiny_mle):
    # action 3 never occurs, so under maximum likelihood p(a=3) = 0
    assert np.isnan(tiny_mle.query("object", {"action": 3})).all()


def test_bdeu_pseudo_counts_define_unseen_pairs():
    ess = 8.0
    net = AffordanceNetwork(object_k=2, effect_k=2, estimator="bayes", prior_type="BDeu",
                            equivalent_sample_size=ess).fit(tiny_df())
    # unseen (object, action) pair: pseudo-counts alone, uniform
    np.testing.assert_allclose(net.p_effect_[0, 3], [0.5, 0.5])
    # seen pair: (N_oae + ess/(E K A)) / (N_oa + ess/(K A)), K=2, A=4, E=2
    np.testing.assert_allclose(net.p_effect_[0, 0], [(3 + ess / 16) / (4 + ess / 8), (1 + ess / 16) / (4 + ess / 8)])
    np.testing.assert_allclose(net.p_action_, (np.array([5, 5, 0, 0]) + ess / 4) / (10 + ess))
    assert np.isfinite(net.query("object", {"action": 3, "effect": 1})).all()


def test_dirichlet_and_k2_priors():
    k2 = AffordanceNetwork(2, 2, estimator="bayes", prior_type="K2").fit(tiny_df())
    np.testing.assert_allclose(k2.p_effect_[0, 0], [(3 + 1) / (4 + 2), (1 + 1) / (4 + 2)])
    dirichlet = AffordanceNetwork(2, 2, estimator="bayes", prior_type="dirichlet", pseudo_count=1.0).fit(tiny_df())
    np.testing.assert_allclose(dirichlet.p_effect_, k2.p_effect_)


def _random_net(seed=0, k=3, e=4, n=150, **kw):
    rng = np.random.default_rng(seed)
    df = pd.DataFrame({"object": rng.integers(0, k, n), "action": rng.integers(0, 4, n),
                       "effect": rng.integers(0, e, n)})
    return AffordanceNetwork(object_k=k, effect_k=e, **kw).fit(df)


def _targets():
    for r in (1, 2, 3):
        yield from itertools.permutations(VARIABLES, r)


def test_agrees_with_pgmpy_variable_elimination_on_every_query_type():
    from pgmpy.inference import VariableElimination

    net = _random_net()
    ve = VariableElimination(net.to_pgmpy())
    card = net.cardinality
    n_checked = 0
    for target in _targets():
        rest = [v for v in VARIABLES if v not in target]
        for r in range(len(rest) + 1):
            for ev_vars in itertools.combinations(rest, r):
                combos = list(itertools.product(*[range(card[v]) for v in ev_vars]))
                ours = net.query(target, {v: np.array([c[i] for c in combos]) for i, v in enumerate(ev_vars)}
                                 if ev_vars else None)
                assert ours.shape == (len(combos),) + tuple(card[t] for t in target)
                for row, combo in enumerate(combos):
                    factor = ve.query(list(target), evidence=dict(zip(ev_vars, combo)) or None, show_progress=False)
                    theirs = np.transpose(factor.values, [factor.variables.index(t) for t in target])
                    np.testing.assert_allclose(ours[row], theirs, atol=1e-9, rtol=0)
                    n_checked += 1
    assert n_checked == 99  # 15 ordered targets x every evidence subset x every evidence value


def test_every_distribution_sums_to_one():
    net = _random_net(seed=3, estimator="bayes")
    rng = np.random.default_rng(1)
    for target in _targets():
        rest = [v for v in VARIABLES if v not in target]
        evidence = {v: rng.integers(0, net.cardinality[v], 50) for v in rest}
        out = net.query(target, evidence)
        np.testing.assert_allclose(out.reshape(len(out), -1).sum(axis=1), 1.0, atol=1e-12)
        assert (out >= 0).all()


def test_save_load_round_trip_is_exact(tmp_path):
    net = _random_net(seed=5, estimator="bayes", equivalent_sample_size=2.5)
    net.save(tmp_path / "network.json")
    back = AffordanceNetwork.load(tmp_path / "network.json")
    assert back.cardinality == net.cardinality and back.equivalent_sample_size == 2.5
    np.testing.assert_array_equal(back.joint(), net.joint())
    np.testing.assert_array_equal(back.query(("action", "object"), {"effect": [0, 1, 2]}),
                                  net.query(("action", "object"), {"effect": [0, 1, 2]}))
    assert [list(c.state_names.values())[0][0] for c in back.to_pgmpy().get_cpds()] == [0, 0, 0]


def test_unseen_state_still_has_a_cpt_column():
    df = pd.DataFrame({"object": [0, 0, 1], "action": [0, 1, 2], "effect": [0, 1, 0]})
    net = AffordanceNetwork(object_k=4, effect_k=3).fit(df)  # object 2, 3 and effect 2 never seen
    assert net.p_effect_.shape == (4, 4, 3)
    assert net.query("effect", {"object": 3, "action": 3}).shape == (1, 3)


@pytest.mark.parametrize("target, evidence, match", [
    ("colour", {}, "query target 'colour' unknown"),
    ("effect", {"colour": 1}, "evidence variable 'colour' unknown"),
    ("effect", {"object": 7}, "object state id 7 out of range; expected 0..2"),
    ("effect", {"object": -1}, "out of range"),
    ("effect", {"action": "throw"}, "action 'throw' unknown"),
    ("effect", {"effect": 1}, "both query target and evidence"),
    ("effect", {"object": 0.5}, "must be integers"),
    (("object", "object"), {}, "names a variable twice"),
])
def test_query_errors(target, evidence, match):
    with pytest.raises(ValueError, match=match):
        _random_net().query(target, evidence)


def test_fit_errors():
    with pytest.raises(ValueError, match="lacks column"):
        AffordanceNetwork(3, 3).fit(pd.DataFrame({"object": [0], "action": [0]}))
    with pytest.raises(ValueError, match="effect state id 5 out of range"):
        AffordanceNetwork(3, 3).fit(pd.DataFrame({"object": [0], "action": [0], "effect": [5]}))
    with pytest.raises(ValueError, match="estimator 'em' unknown"):
        AffordanceNetwork(3, 3, estimator="em").fit(tiny_df())
