# Absolute SQLite store in the project; MLFLOW_TRACKING_URI overrides it.
uri: null
