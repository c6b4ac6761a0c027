"""lfd_actions: learning primitive actions of a Kinova MICO arm from demonstration.

The data model (``dataset``, ``parameters``) sits here; each concern has a
subpackage (``classify``, ``segment``, ``arm``, ``teleop``, ``record``,
``service``, ``cli``), none of which imports ROS; the adapters in
``lfd_actions.nodes`` do. docs/design.md says what may import what.
"""
__version__ = '0.1.0'
