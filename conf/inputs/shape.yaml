# Objects by shape alone: visibility and the 36 angle histograms, no position features.
defaults:
  - default
  - _self_
object_set: shape
