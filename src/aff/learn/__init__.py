"""Learning (paper sections 3 and 4.2): autoencoder, object and effect categories,
the Bayesian network O -> E <- A, and the SVM baselines of [29].

Public API, by module (each module's docstring has the details):

- ``aff.learn.bayesnet``: ``AffordanceNetwork(object_k, effect_k, estimator=..., ...)``
  with ``fit(df)``, ``query(target, evidence) -> ndarray``, ``cardinality``,
  ``save(path)``, ``AffordanceNetwork.load(path)``, ``to_pgmpy()``; ``VARIABLES``.
- ``aff.learn.svm``: ``BASELINES`` (name -> :class:`Baseline`), ``baseline_xy(name,
  features_df, categories_df) -> (X, y)``, ``BaselineSVM``, ``save_baseline``,
  ``load_baseline``.
- ``aff.learn.autoencoder``: ``layer_widths``, ``AutoencoderEmbedding`` (fit /
  transform / reconstruct / save / load).
- ``aff.learn.categories``: effect and object K-means, ``load_model``.
- ``aff.learn.inputs``: ``read_features`` (checks the features contract), ``train_mask``;
  the views of the ``inputs`` config section: ``object_view`` (``inputs.object_set``),
  ``effect_view`` (``inputs.vanished_effect``), ``read_inputs`` (read, then the effect view).
- ``aff.learn.stages``: the four stage functions the Hydra apps call (where they write:
  ``aff.paths``).
- ``aff.learn.nodes``, ``aff.learn.factored``, ``aff.learn.structure``: the factored
  network (the object and the effect split into named discrete nodes), its node table, and
  structure learning over any table of discrete nodes (``fixed``, ``hill_climb``, ``pc``).
"""
