"""Where one interaction's time goes: milliseconds and physics steps per phase.

Wraps the simulator's own methods with timers (nothing in ``aff.sim`` knows about it), so
the same script profiles any commit's simulator: run it with that commit's ``src`` first
on ``PYTHONPATH``. Phases, in the order one interaction runs them:

    spawn          reset(): remove the last object, retract, spawn, the spawn steps
    render before  sense() before the action (the tiny renderer, and the robot mask)
    action set-up  execute() outside the moves: the object's box, the start and end points
    free moves     set_hand_pose() and retract_arm() during the action (joint resets, IK)
    contact moves  move_hand() and drive_fingers(): stepped under motor control
    settle         Scene.settle() after the action
    render after   sense() after the action
    encoding       range_codec.encode() of both images
    writing        the shard's Parquet file (zstd)
    set-up and loop  the scene (loading the Panda), the seeds, the rows and their Arrow table, the progress bar

Every figure is CPU time of this process (``time.process_time``), so that the other jobs
on a shared machine do not land in the phases as waiting.

    .venv/bin/python benchmarks/profile_sim.py [n_interactions]
    PYTHONPATH=/tmp/sim-old/src .venv/bin/python benchmarks/profile_sim.py 200   # another commit
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import aff.data.range_codec as range_codec
import aff.sim.dataset as dataset
from aff.config import compose
from aff.sim import robot as robot_module
from aff.sim import world

ms = defaultdict(float)
steps = defaultdict(int)
_stack = ["set-up and loop"]
_clock = [time.process_time()]


def _switch(phase: str | None) -> None:
    """Charge the time since the last switch to the running phase, then enter ``phase`` (None: leave)."""
    now = time.process_time()
    ms[_stack[-1]] += (now - _clock[0]) * 1e3
    _clock[0] = now
    if phase is None:
        _stack.pop()
    else:
        _stack.append(phase)


def _timed(owner, name: str, phase, only_under: str | None = None) -> None:
    """Charge the time inside ``owner.name`` (less nested phases) to ``phase``: a name or a
    function of the call's arguments; with ``only_under``, only when called inside that phase."""
    original = getattr(owner, name)

    def wrapper(*args, **kwargs):
        if only_under is not None and _stack[-1] != only_under:
            return original(*args, **kwargs)
        _switch(phase(*args) if callable(phase) else phase)
        try:
            return original(*args, **kwargs)
        finally:
            _switch(None)

    setattr(owner, name, wrapper)


def install() -> None:
    original_step = world.Scene.step

    def step(self):
        steps[_stack[-1]] += 1
        return original_step(self)

    world.Scene.step = step
    senses = [0]

    def render_phase(*_):
        senses[0] += 1
        return "render before" if senses[0] % 2 else "render after"

    _timed(world.Scene, "reset", "spawn")
    _timed(world.Scene, "sense", render_phase)
    _timed(world.Scene, "execute", "action set-up")
    _timed(robot_module.Panda, "set_hand_pose", "free moves")
    _timed(world.Scene, "retract_arm", "free moves", only_under="action set-up")
    _timed(robot_module.Panda, "move_hand", "contact moves")
    # the code (d433b25) and the commits before 2a39716 name the finger move close_fingers
    fingers = "drive_fingers" if hasattr(robot_module.Panda, "drive_fingers") else "close_fingers"
    _timed(robot_module.Panda, fingers, "contact moves")
    _timed(world.Scene, "settle", "settle")
    _timed(range_codec, "encode", "encoding")
    dataset.encode = range_codec.encode
    _timed(dataset, "write_parquet", "writing")


def main(n: int) -> None:
    install()
    cfg = compose("smoke", [f"sim.interactions_per_shard={n}"])
    _clock[0] = time.process_time()
    with tempfile.TemporaryDirectory() as tmp:
        t0, c0 = time.perf_counter(), time.process_time()
        dataset.simulate_shard(cfg, 0, Path(tmp))
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    _switch(None)
    print(f"{n} interactions, wall {wall:.1f} s, cpu {cpu:.1f} s: {n / cpu:.1f} interactions per CPU second")
    print(f"{'phase':<16}{'ms/interaction':>15}{'steps/interaction':>19}{'ms/step':>9}")
    order = ["spawn", "render before", "action set-up", "free moves", "contact moves", "settle",
             "render after", "encoding", "writing", "set-up and loop"]
    for phase in order:
        st = steps.get(phase, 0) / n
        per_step = f"{ms[phase] / n / st:.3f}" if st else ""
        print(f"{phase:<16}{ms[phase] / n:>15.2f}{st:>19.1f}{per_step:>9}")
    print(f"{'total':<16}{sum(ms.values()) / n:>15.2f}{sum(steps.values()) / n:>19.1f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("n_interactions", type=int, nargs="?", default=200)
    main(parser.parse_args().n_interactions)
