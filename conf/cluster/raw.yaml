# Object categories by K-means on the standardised initial features themselves.
defaults:
  - default
  - _self_
space: raw
