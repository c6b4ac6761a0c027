"""lfd_actions: learning primitive actions of a Kinova MICO arm from demonstration.

The computing modules (dataset, features, distance, dtw, classifier, ...)
import no ROS; the adapters in ``lfd_actions.nodes`` do.
"""
__version__ = '0.1.0'
