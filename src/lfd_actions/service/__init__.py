"""The ``classify_action`` service without ROS: what it answers, what it learns, and the demo's report.

``classification_service`` classifies (or segments) a demonstration against
the loaded datasets, remembers its answers for ``ConfirmAction`` and learns
what is confirmed; ``demo_report`` formats the calls ``make demo`` makes.

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'classification_service': ('Answer', 'ClassificationService', 'ConfirmAnswer', 'load_datasets'),
    'demo_report': ('DemoCall', 'format_calls'),
})
