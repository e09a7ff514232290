"""The command line of the benchmarks that take ``key=value`` arguments (Hydra overrides, and a
script's own keys) as a stage's app does, instead of options."""

from __future__ import annotations


def key_values(argv: list[str], doc: str) -> list[str]:
    """``argv`` if every argument is ``key=value``. ``-h`` or ``--help`` prints ``doc`` (the
    script's docstring) and exits; any other argument without ``=`` is refused by name, since
    a script that dropped it would run its whole analysis without what was asked."""
    if "-h" in argv or "--help" in argv:
        print(doc.strip())
        raise SystemExit(0)
    bare = [a for a in argv if "=" not in a]
    if bare:
        raise SystemExit(f"{' '.join(bare)}: expected key=value arguments (Hydra overrides, e.g. "
                         f"experiment=smoke plan.episodes=10); --help says which this script takes")
    return argv
