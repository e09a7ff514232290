kernel: rbf
