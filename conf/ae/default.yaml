# Autoencoder on the initial object features (paper section 3): the encoder halves the
# width layer by layer (floor) while the half stays above the bottleneck, then the
# bottleneck; the decoder mirrors it. 43 features, bottleneck 3: 43-21-10-5-3-5-10-21-43.
bottleneck: 3
# hidden-layer activation; the bottleneck and output layers are linear
activation: elu           # relu | tanh | elu | sigmoid (relu let the bottleneck-4 net die at paper scale, seed 0: val loss stuck at 1.0 = the mean)
optimizer: adam           # adam | sgd
lr: 0.001
weight_decay: 0.0
batch_size: 256
max_epochs: 300
# early stopping on a validation part of the train split; the best epoch's weights are kept
patience: 15
min_delta: 0.0
val_fraction: 0.1
seed: ${seed}
num_threads: 1
