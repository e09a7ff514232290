"""What the README and docs/ name in code exists: every file path, every ``aff`` module or
name, and every configuration key (set with ``key=value`` or named alone). The docs are where a
new user starts, and a renamed key or moved script otherwise goes stale there silently."""

from __future__ import annotations

import importlib
import re
import typing
from pathlib import Path

from pydantic import BaseModel

from aff import schema

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

_SPAN = re.compile(r"`([^`\n]+)`")
_FENCE = re.compile(r"```[a-z]*\n(.*?)```", re.S)
_PATH = re.compile(r"(?<![\w/.~-])((?:benchmarks|tools|conf|src|workflow|docs|tests|\.ci)/[\w./-]*\w)")
_AFF_NAME = re.compile(r"(?<![\w./])(aff(?:\.\w+)+)")
_SET_KEY = re.compile(r"(?<![\w./$-])[+~]{0,2}([a-z_]+(?:\.[a-z_0-9*]+)+)(?==)")
_KEY_ALONE = re.compile(r"[a-z_]+(?:\.[a-z_0-9*]+)+")
# a benchmark's command line in the docs: the script and what follows it on the line
_BENCHMARK_RUN = re.compile(r"(benchmarks/[\w-]+\.py)([^\n`|;&>]*)")
_OPTION = re.compile(r"(?<![\w-])(--[a-z][\w-]*)")
_FILE_SUFFIX = re.compile(r"\.(?:py|smk|yaml|yml|md|csv|json|parquet|png|tsv|log|db|sh|txt|html|joblib|pt)$")


def _code(doc: Path) -> list[str]:
    """The doc's inline code spans and fenced blocks."""
    text = doc.read_text()
    return _SPAN.findall(text) + _FENCE.findall(text)


def _named(pattern: re.Pattern) -> list[tuple[str, str]]:
    return sorted({(doc.name, hit) for doc in DOCS for code in _code(doc) for hit in pattern.findall(code)})


def _resolves(name: str) -> bool:
    """``aff.a.b``: its longest importable module prefix, then attributes."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return True
    return False


def _sections(annotation) -> list[type[BaseModel]]:
    """The schema sections a field's annotation may hold (through Optional, Union, Annotated)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [s for arg in typing.get_args(annotation) for s in _sections(arg)]


def _is_key(parts: list[str], annotation) -> bool:
    """Whether ``parts`` lead to a field below ``annotation``; a mapping's key (a dataset's node
    or entity name, or ``*``) is any one part."""
    if not parts:
        return True
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _is_key(parts, typing.get_args(annotation)[0])
    if origin is dict:
        return _is_key(parts[1:], typing.get_args(annotation)[1])
    for section in _sections(annotation):  # ``eval.*``: any key of the section
        fields = section.model_fields.values() if parts[0] == "*" else [section.model_fields.get(parts[0])]
        if any(f is not None and _is_key(parts[1:], f.annotation) for f in fields):
            return True
    return False


def _config_keys() -> list[tuple[str, str]]:
    """Dotted keys below a top-level section (``sim.``, ``dataset.``, ``paths.`` ...), set or named."""
    sections = {name for name, f in schema.Root.model_fields.items() if _sections(f.annotation)}
    found = set(_named(_SET_KEY))
    found |= {(doc.name, code) for doc in DOCS for code in _code(doc)
              if _KEY_ALONE.fullmatch(code) and not _FILE_SUFFIX.search(code)}
    return sorted((doc, key) for doc, key in found if key.split(".")[0] in sections)


def test_the_checks_find_what_they_look_for_and_tell_a_wrong_name():
    # a check that finds nothing would pass
    assert len(_named(_PATH)) > 50 and len(_named(_AFF_NAME)) > 50 and len(_config_keys()) > 50
    assert _is_key("sim.camera.far".split("."), schema.Root) and _is_key("eval.*".split("."), schema.Root)
    assert _is_key("dataset.nodes.hand.method".split("."), schema.Root)  # below a node's name
    assert not _is_key("sim.camera.hieght".split("."), schema.Root)
    assert not _is_key("dataset.nodes.hand.colour".split("."), schema.Root)
    assert _resolves("aff.config.compose") and _resolves("aff.sim")
    assert not _resolves("aff.config.no_such_name") and not _resolves("aff.no_such_module")


def test_every_path_named_exists():
    missing = [(doc, path) for doc, path in _named(_PATH)
               if "*" not in path and "<" not in path and not (ROOT / path).exists()]
    assert not missing, f"named in the docs but not in the repository: {missing}"


def test_every_aff_name_exists():
    missing = [(doc, name) for doc, name in _named(_AFF_NAME) if not _resolves(name)]
    assert not missing, f"named in the docs but not in the code: {missing}"


def test_every_config_key_named_is_in_the_schema():
    missing = [(doc, key) for doc, key in _config_keys() if not _is_key(key.split("."), schema.Root)]
    assert not missing, f"named in the docs but not in src/aff/schema.py: {missing}"


def test_every_option_given_to_a_benchmark_is_one_it_takes():
    """A script with an argument parser; one without (snakemake_sampled.py) hands its arguments on."""
    runs = _named(_BENCHMARK_RUN)
    assert len(runs) > 20
    parses = {script: (ROOT / script).read_text() for _, (script, _) in runs if (ROOT / script).is_file()}
    parses = {script: source for script, source in parses.items() if "ArgumentParser(" in source}
    wrong = [(doc, script, option) for doc, (script, args) in runs for option in _OPTION.findall(args)
             if script in parses and f'"{option}"' not in parses[script]]
    assert not wrong, f"options the docs give to benchmarks that their argument parsers lack: {wrong}"
