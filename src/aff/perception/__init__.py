"""Range images -> the paper's object features (section 3, Fig. 4): numpy and scipy only,
so range images from a real robot go through the same code as simulated ones.

Feature vector (43 values for 18 bins, names from ``aff.data.features.feature_names``):

* ``visibility``: 1 if at least ``perception.min_pixels`` object pixels remain after edge
  removal, else 0.
* six position values -- the paper's "six values along longitudinal, lateral and
  vertical axes", read as the object's extent: ``x_min, x_max, y_min, y_max, z_min,
  z_max``, the minimum and maximum of its filtered 3-D points in the table frame
  (metres; x away from the robot, y to its left, z up, z = 0 on the table top). Only the
  visible surface counts, so ``x_max`` is the farthest *seen* point, and ``z_min`` is at
  least ``perception.table_margin`` (points below it are table).
* 2 x ``n_bins`` shape values: normalised histograms (each sums to 1) of the polar and
  the azimuthal angle of the surface normals of eq. (1),
  N[r, c] = (d[r-n, c] - d[r, c]) x (d[r, c-n] - d[r, c]), with n =
  ``perception.normal_neighbor``. Both angles are the unsigned angles "between" of
  elementary geometry, in degrees:

  - polar: between N and the x-z plane, atan2(|N_y|, hypot(N_x, N_z)), in [0, 90];
  - azimuth: between N's projection on the x-z plane and the z axis,
    atan2(|N_x|, N_z), in [0, 180];

  ``polar_i`` counts [i, i+1) * 90/n_bins degrees and ``azimuth_i`` [i, i+1) *
  180/n_bins degrees (the last bin includes its upper end). A horizontal surface falls
  in ``polar_00`` and ``azimuth_00``; a vertical face turned towards the robot has
  polar 0 and azimuth 90 (the edge between two azimuth bins).

An invisible object (fell off the table, out of view, hidden) has every feature 0:
visibility 0, position 0, both histograms 0. There is no NaN anywhere. Effects are
final - initial for all features (eq. 2), computed in ``featurize_shards``.

Processing order (``object_features``): segment by geometry (``segmentation``: a ray's
hit inside the workspace box, at least ``table_margin`` above the table) -> remove
``edge_width`` pixels at the object's edge -> 3-D points -> ``median_size`` median and
``gaussian_size`` Gaussian over the object's own pixels (``filters``) -> normals
(``normals``) -> histograms (``histograms``).

This package's ``__init__`` imports nothing, so that importing one submodule stays light.
"""
