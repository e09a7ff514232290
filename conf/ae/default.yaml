bottleneck: 3
