# A vanished object's effect without its 36 shape entries (they would give its shape away).
defaults:
  - default
  - _self_
vanished_effect: no_shape
