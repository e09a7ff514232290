# A vanished object's effect is its visibility change alone.
defaults:
  - default
  - _self_
vanished_effect: visibility_only
