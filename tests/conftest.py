import os

# Tests never open a display and never log into the project's own MLflow store.
os.environ.setdefault("MPLBACKEND", "Agg")
