# Bayesian network O -> E <- A (pgmpy DiscreteBayesianNetwork).
estimator: bayes          # mle | bayes
prior_type: BDeu          # bayes only: BDeu (equivalent_sample_size) | dirichlet (pseudo_count) | K2 (all 1)
equivalent_sample_size: 5
pseudo_count: 1.0
