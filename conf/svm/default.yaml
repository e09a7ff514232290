# SVM baselines of [29]: standardised inputs (train statistics) + exact scikit-learn SVC.
kernel: rbf               # rbf | poly | sigmoid | linear
C: 1.0
gamma: scale              # 'scale' (1 / (n_inputs * input variance), as in SVC) or a number > 0
# SVC costs ~quadratic time in the rows (about 1 min per model on 38,000 rows), so each
# baseline trains on a stratified random subsample of at most this many train rows
# (null = all); benchmarks/bench_svm.py prints its test accuracy against all rows.
max_train_rows: 16000
seed: ${seed}
