"""The stages' Hydra apps (aff.apps): what they do before Hydra composes anything."""

import sys

import pytest

import aff.apps


def test_a_run_without_the_fixed_hash_seed_starts_again_with_it(monkeypatch):
    calls = []
    monkeypatch.setattr(aff.apps.os, "execve", lambda exe, argv, env: calls.append((exe, argv, env)))
    monkeypatch.setattr(sys, "argv", ["/x/learn_structure.py", "experiment=smoke", "bn.structure=hill_climb"])
    monkeypatch.setenv("PYTHONHASHSEED", "7")
    aff.apps.run_with_fixed_hash_seed("-m", "aff.apps.learn_structure")
    (exe, argv, env), = calls
    assert exe == sys.executable
    assert argv[1:] == ["-m", "aff.apps.learn_structure", "experiment=smoke", "bn.structure=hill_climb"]
    assert env["PYTHONHASHSEED"] == "0"
    monkeypatch.setenv("PYTHONHASHSEED", "0")
    aff.apps.run_with_fixed_hash_seed("-m", "aff.apps.learn_structure")
    assert len(calls) == 1  # with the seed already fixed, it runs on


class _Started(Exception):
    pass


@pytest.mark.parametrize("app", ["learn_structure", "dataset_fold"])
def test_the_apps_whose_results_follow_set_order_fix_the_hash_seed_first(monkeypatch, app):
    """pgmpy's hill climbing breaks ties in the order of sets of strings: a run by hand must
    learn what the workflow's job learns."""
    import importlib

    def started(*program):
        raise _Started(" ".join(program))

    monkeypatch.setattr(aff.apps, "run_with_fixed_hash_seed", started)
    main = importlib.import_module(f"aff.apps.{app}").main
    with pytest.raises(_Started, match=f"^-m aff.apps.{app}$"):
        main()
