estimator: bayes
