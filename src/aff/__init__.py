"""aff: learning object affordances from a robot's own sensory-motor interaction."""

from aff import numerics

__version__ = "0.1.0"

# Before anything of aff imports numpy or torch, which read these when they load (aff.numerics).
numerics.pin()
