"""The scripts in benchmarks/ name only what aff has.

Nothing runs them in the suite (they print speed figures, for minutes), so a rename in aff
used to break one silently until someone ran it (bench_evaluate.py called
``queries.effect_table`` after it had moved to ``aff.learn.bayesnet``). Every name a
script imports from aff, and every attribute it reads from an aff module, must exist.
"""

import ast
import importlib
import inspect
from pathlib import Path

import pytest

BENCHMARKS = sorted((Path(__file__).parents[1] / "benchmarks").glob("*.py"))


def _missing_names(source: str) -> list[str]:
    """The aff names ``source`` uses that do not resolve, as ``module.name`` strings."""
    tree = ast.parse(source)
    modules, missing = {}, []   # local name -> aff module
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "aff":
                    importlib.import_module(alias.name)
                    top = alias.asname or alias.name.split(".")[0]
                    modules[top] = importlib.import_module(alias.name if alias.asname else "aff")
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "aff":
            module = importlib.import_module(node.module)
            for alias in node.names:
                if hasattr(module, alias.name):
                    value = getattr(module, alias.name)
                else:
                    try:
                        value = importlib.import_module(f"{node.module}.{alias.name}")
                    except ModuleNotFoundError:
                        missing.append(f"{node.module}.{alias.name}")
                        continue
                if inspect.ismodule(value):
                    modules[alias.asname or alias.name] = value
    for node in ast.walk(tree):
        # module.attr read (not assigned: profile_sim.py wraps functions by assigning them)
        if (isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Load)
                and isinstance(node.value, ast.Name) and node.value.id in modules):
            module = modules[node.value.id]
            if not hasattr(module, node.attr):
                try:
                    importlib.import_module(f"{module.__name__}.{node.attr}")
                except ModuleNotFoundError:
                    missing.append(f"{module.__name__}.{node.attr}")
    return missing


@pytest.mark.parametrize("script", BENCHMARKS, ids=lambda p: p.name)
def test_a_benchmark_names_only_what_aff_has(script):
    assert _missing_names(script.read_text()) == []


def test_a_renamed_function_is_caught():
    source = ("from aff.evaluate import queries\nfrom aff.learn.bayesnet import effect_table, gone\n"
              "import aff.data.range_codec as codec\nqueries.effect_table(1)\ncodec.encode\nqueries.ask\n")
    assert _missing_names(source) == ["aff.learn.bayesnet.gone", "aff.evaluate.queries.effect_table"]


def test_there_are_benchmarks():
    assert len(BENCHMARKS) > 10


SCRIPTS = [s for s in BENCHMARKS if 'if __name__ == "__main__":' in s.read_text()]


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_a_benchmark_answers_help_with_its_docstring_and_runs_nothing(script, monkeypatch, capsys):
    import os
    import runpy
    import sys

    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # bench_structure sets them
        monkeypatch.setenv(var, os.environ.get(var, "1"))
    monkeypatch.setattr(sys, "argv", [str(script), "--help"])
    monkeypatch.syspath_prepend(str(script.parent))
    with pytest.raises(SystemExit) as exit_:
        runpy.run_path(str(script), run_name="__main__")
    assert exit_.value.code in (0, None)
    first_line = ast.get_docstring(ast.parse(script.read_text())).splitlines()[0]
    assert first_line.split("``")[0][:40] in " ".join(capsys.readouterr().out.split())


def test_a_bare_word_among_key_values_is_refused_by_name(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS[0].parent))
    from overrides_cli import key_values

    assert key_values(["experiment=smoke", "plan.models=[paper]"], "doc") == ["experiment=smoke", "plan.models=[paper]"]
    with pytest.raises(SystemExit, match="^oracle: expected key=value"):
        key_values(["experiment=smoke", "oracle"], "doc")
