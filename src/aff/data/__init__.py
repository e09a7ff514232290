"""Data contracts between stages: schemas, camera model, atomic writes, validation."""
