object_k: [5, 7, 9]
bottleneck: [2, 3, 4]
