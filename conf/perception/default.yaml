median_size: 5
gaussian_size: 5
normal_neighbor: 2
n_bins: 18
test_fraction: 0.1
