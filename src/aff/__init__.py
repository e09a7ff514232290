"""aff: learning object affordances from a robot's own sensory-motor interaction."""

__version__ = "0.1.0"
