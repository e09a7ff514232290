# MLflow. uri null: the SQLite store <project root>/mlflow.db; MLFLOW_TRACKING_URI overrides
# it, and a uri given here overrides both. Give absolute URIs only.
uri: null
# Artifact folder for new MLflow experiments; null: mlartifacts/ beside the SQLite file.
artifact_root: null
# false: evaluate and summarize without logging to MLflow.
enabled: true
# python -m aff.apps.track_ui: the MLflow UI over the store above, on this address.
ui_host: 127.0.0.1
ui_port: 5000
