# The autoencoder's latent space, standardised (train mean and sd per axis) before K-means.
defaults:
  - default
  - _self_
standardize: true
