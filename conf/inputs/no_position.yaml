# Objects by size and shape: the 6 position features become the 3 extents (size, not place).
defaults:
  - default
  - _self_
object_set: no_position
