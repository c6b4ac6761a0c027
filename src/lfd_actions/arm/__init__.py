"""The MICO arm without ROS: its kinematics and model, the drivers' interfaces, a simulation, a scripted demonstrator.

``kinematics`` is the DH chain and the drivers' angle conventions,
``urdf_model`` generates ``urdf/*.urdf`` from it, ``driver_profiles`` says
what each driver generation publishes and accepts. ``scene`` builds the
PyBullet world and ``simulation`` moves the arm in it as the driver would.
``plans`` draws scripted demonstrations of the primitives from a seed and
``demonstrator`` performs them through any ``Driver``.

The names below are imported from their modules when first used (so that
importing ``kinematics`` does not import PyBullet).
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'demonstrator': ('Driver', 'Recording', 'get_ready', 'make_demonstrations', 'perform'),
    'driver_profiles': ('JACO', 'KINOVA', 'DriverProfile', 'FingerGoal', 'profile'),
    'kinematics': ('forward_kinematics', 'jacobian', 'resolve_twist'),
    'plans': ('PrimitivePlan', 'plan_primitive', 'plan_start', 'schedule'),
    'scene': ('Scene', 'connect', 'disconnect'),
    'simulation': ('ArmState', 'CommandRejected', 'MicoSimulation'),
    'urdf_model': ('generate_urdf',),
})
