"""The code a stage runs, hashed: the rerun trigger's other half, beside its config keys.

Snakemake's own code trigger sees only a rule's shell command, ``python -m aff.apps.<stage>``,
so a changed simulator would never rerun a simulation. :func:`code_hash` hashes the modules
of aff that the stage's app imports, directly or through other modules (imports inside
functions too), read from their import statements. Their syntax trees are hashed without
docstrings, so a job reruns when the code it runs changes, and not for a comment, a docstring
or a moved line.

The configuration modules are left out (``BOOKKEEPING``): what a stage reads of the schema
is hashed key by key by ``aff.config.stage_hash``, and where results go is for Snakemake to
see, so a new key for one stage does not rerun every other.
"""

from __future__ import annotations

import ast
import functools
import hashlib
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
BOOKKEEPING = ("aff.config", "aff.schema", "aff.variants", "aff.paths", "aff.apps")


def _source(name: str, package_dir: Path) -> Path | None:
    """The file of module ``name`` (``aff.x.y``) below ``package_dir`` (the ``aff`` folder)."""
    base = package_dir.joinpath(*name.split(".")[1:])
    for path in (base / "__init__.py", base.with_suffix(".py")):
        if path.is_file():
            return path
    return None


def _imported(name: str, path: Path, tree: ast.Module) -> set[str]:
    """The aff modules (and packages) that ``tree``, module ``name`` at ``path``, imports."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # from . import x, from ..y import z
                parent = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                base = f"{parent}.{base}" if base else parent
            found.add(base)
            found.update(f"{base}.{alias.name}" for alias in node.names)  # `from aff import sim`: a module
    root = name.split(".")[0]
    # importing aff.sim.world runs aff/__init__.py and aff/sim/__init__.py too
    return {".".join(n.split(".")[:i]) for n in found if n.split(".")[0] == root
            for i in range(1, n.count(".") + 2)}


def _without_docstrings(tree: ast.Module) -> ast.Module:
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                node.body = body[1:] or [ast.Pass()]
    return tree


def _bookkeeping(name: str) -> bool:
    """``name`` is one of BOOKKEEPING or inside one (``aff.apps.plan``), not merely named alike."""
    return any(name == b or name.startswith(f"{b}.") for b in BOOKKEEPING)


@functools.lru_cache(maxsize=None)
def _module(name: str, package_dir: Path) -> tuple[str, frozenset[str]] | None:
    """(syntax tree without docstrings, as ``ast.dump``; the modules it imports) of ``name``."""
    path = _source(name, package_dir)
    if path is None:
        return None
    tree = ast.parse(path.read_text(), filename=str(path))
    return ast.dump(_without_docstrings(tree)), frozenset(_imported(name, path, tree))


def modules(entry: str, package_dir: Path = PACKAGE_DIR) -> dict[str, str]:
    """Module name -> its syntax tree without docstrings (``ast.dump``), for ``entry`` and every
    module of the package it imports, less the bookkeeping modules."""
    out: dict[str, str] = {}
    todo = [entry]
    while todo:
        name = todo.pop()
        if name in out or (name != entry and _bookkeeping(name)):
            continue
        found = _module(name, package_dir)
        if found is not None:
            out[name], imported = found
            todo.extend(imported)
    return out


@functools.lru_cache(maxsize=None)
def code_hash(stage: str, package_dir: Path = PACKAGE_DIR) -> str:
    """A short hash of the code ``python -m aff.apps.<stage>`` runs. Read once per process: a
    module changed while it runs is not seen."""
    trees = modules(f"aff.apps.{stage}", package_dir)
    blob = "\n".join(f"{name}\n{trees[name]}" for name in sorted(trees)).encode()
    return hashlib.sha256(blob).hexdigest()[:16]
