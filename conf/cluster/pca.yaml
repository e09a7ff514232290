# Object categories by K-means on PCA of the standardised initial features (as many
# components as ae.bottleneck) instead of the autoencoder's latent space.
defaults:
  - default
  - _self_
space: pca
