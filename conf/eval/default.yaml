# Evaluation on the test split (the paper's section 4.3-4.4).
# Table 2: sets of outputs with p(x) > t, for effect, object and action prediction.
thresholds: [0.33, 0.25, 0.15, 0.0]
# Table 3: (action, object) tuples with p(a, o | e) > t, given only the effect.
tuple_thresholds: [0.33, 0.25, 0.18]
# Table 5: effect sets from the action alone / the object alone with p(e | .) > t.
missing_thresholds: [0.3, 0.25]
# Threshold curves (figure): this many evenly spaced thresholds in [0, 1).
curve_points: 51
# Expected calibration error: equal-width bins of top-1 confidence.
calibration_bins: 10
# Probabilities are clipped to at least this before the log in the log-loss.
log_loss_eps: 1.0e-12
# Fig. 5: latent space seen from these [elevation, azimuth] angles (degrees).
latent_views: [[30, 45], [30, 135], [80, 0], [0, 90]]
# Scatter plots draw at most this many points (a seeded random subset).
max_plot_points: 4000
