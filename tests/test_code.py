"""The code half of the rerun trigger (aff.code): which modules a stage runs, and which
changes to them count."""

from __future__ import annotations

import shutil
from pathlib import Path

import aff
from aff.code import code_hash, modules

PACKAGE = {
    "__init__.py": '"""The package."""\n__version__ = "1"\n',
    "apps/__init__.py": "from aff import config\n",
    "apps/run.py": ('"""The stage\'s app."""\nfrom aff.apps import config\n\n\ndef main():\n'
                    "    from aff.sim import world  # imported when it runs, still its code\n"
                    "    return world.step()\n"),
    "config.py": "import aff.plan.search\n",  # bookkeeping: neither hashed nor followed
    "sim/__init__.py": "",
    "sim/world.py": '"""World."""\nfrom .physics import gravity\n\n\ndef step():\n    return gravity()\n',
    "sim/physics.py": 'def gravity():\n    """Down."""\n    return -9.81  # m/s^2\n',
    "plan/__init__.py": "",
    "plan/search.py": "def search():\n    return 1\n",
}


def write_package(root: Path, changes: dict[str, str] | None = None) -> Path:
    for name, text in {**PACKAGE, **(changes or {})}.items():
        path = root / "aff" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root / "aff"


def test_a_stage_runs_what_its_app_imports_through_any_module_and_nothing_else(tmp_path):
    found = modules("aff.apps.run", write_package(tmp_path))
    # aff.sim.physics only through a relative import in aff.sim.world, which the app imports
    # inside a function; the packages' __init__ run on import; config and its imports are not code
    assert set(found) == {"aff", "aff.apps.run", "aff.sim", "aff.sim.world", "aff.sim.physics"}


def test_docstrings_and_comments_change_no_hash_and_code_does(tmp_path):
    before = code_hash("run", write_package(tmp_path / "a"))
    reworded = write_package(tmp_path / "b", {
        "sim/physics.py": 'def gravity():\n    """Downwards, in m/s^2."""\n\n    return -9.81\n'})
    assert code_hash("run", reworded) == before
    changed = write_package(tmp_path / "c", {"sim/physics.py": "def gravity():\n    return -9.8\n"})
    assert code_hash("run", changed) != before
    unused = write_package(tmp_path / "d", {"plan/search.py": "def search():\n    return 2\n"})
    assert code_hash("run", unused) == before


def test_the_pipelines_stages_run_the_code_they_should(tmp_path):
    simulate, plan, learn = modules("aff.apps.simulate"), modules("aff.apps.plan"), modules("aff.apps.learn_point")
    oracle = modules("aff.apps.oracle")
    assert "aff.sim.world" in simulate and "aff.sim.world" in plan  # planning executes in the simulator
    # the oracle and the fixed policy need no learned model: a new planner must not rerun them
    assert "aff.plan.closed_loop" in oracle and not any(m.startswith(("aff.plan.search", "aff.plan.model", "aff.learn"))
                                                        for m in oracle)
    assert not any(m.startswith(("aff.plan", "aff.learn")) for m in simulate)
    assert "aff.learn.bayesnet" in learn and not any(m.startswith("aff.sim") for m in learn)
    copy = shutil.copytree(Path(aff.__file__).parent, tmp_path / "aff")
    (copy / "plan" / "search.py").write_text((copy / "plan" / "search.py").read_text() + "\nX = 1\n")
    assert code_hash("simulate", copy) == code_hash("simulate") and code_hash("plan", copy) != code_hash("plan")
    assert code_hash("oracle", copy) == code_hash("oracle")


def test_every_rule_that_runs_an_app_reruns_when_its_code_changes():
    """Snakemake's code trigger sees only a rule's command: each rule that runs an app needs
    aff.code's hash among its params (``trigger(stage)`` holds it), or an edit never reruns it."""
    import re

    rules_dir = Path(__file__).resolve().parents[1] / "workflow" / "rules"
    without = []
    for path in sorted(rules_dir.glob("*.smk")):
        for name, body in re.findall(r"^rule (\w+):\n((?:[ \t]+.*\n|\n)*)", path.read_text(), re.M):
            if "aff.apps." in body or "app(" in body:
                if "trigger(" not in body and "code_hash(" not in body:
                    without.append(f"{path.name}: {name}")
    assert without == []
