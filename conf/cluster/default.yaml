# K-means categories (paper section 4.2).
object_k: 7               # object categories, on the object space below (7 object types)
effect_k: 5               # effect categories, on the 7 non-shape effect features (standardised on train)
space: ae                 # object space: ae latent | pca (same dims as ae.bottleneck) | raw standardised features
n_init: 10
max_iter: 300
seed: ${seed}
