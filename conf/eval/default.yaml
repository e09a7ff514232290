thresholds: [0.33, 0.25, 0.15, 0.0]
