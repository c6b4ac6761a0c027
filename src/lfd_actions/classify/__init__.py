"""Classification of demonstrations: k nearest neighbours under dynamic time warping.

``features`` turns a demonstration into feature rows, ``distance`` compares
two rows, ``dtw`` aligns two series (numba kernels), ``bounds`` gives the
lower bounds that let ``search`` skip most alignments over the series that
``store`` holds; ``classifier`` is the estimator (``KNeighborsDTW``) and
``voting`` its neighbours' vote, with ``bins`` (the 2016 study's temporal
bins) as the baseline. ``evaluation`` scores a classifier on test files;
``synthetic`` makes stand-in primitives.

The names below are imported from their modules when first used, so that
importing one module of the package does not load the others.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'bins': ('bins_distance', 'temporal_bins'),
    'bounds': ('lower_bounds',),
    'classifier': ('KNeighborsDTW', 'warm_up'),
    'distance': ('DistanceWeights', 'cost_matrix', 'sample_distance'),
    'dtw': ('dtw_distance', 'dtw_reference'),
    'evaluation': ('Evaluation', 'Outcome', 'Progress', 'evaluate', 'evaluate_with', 'format_report'),
    'features': ('FeatureOptions', 'demonstration_features', 'features_from_samples'),
    'store': ('DemonstrationStore', 'Snapshot'),
    'synthetic': ('make_dataset', 'make_demonstration'),
    'voting': ('Classification', 'Neighbour', 'vote'),
})
