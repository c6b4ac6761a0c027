"""A node's private parameters: the ROS side of ``lfd_actions.parameters``."""
from __future__ import annotations

from typing import Any, Dict, Sequence

import rospy

from ..parameters import Parameter, resolve


def private_parameters(table: Sequence[Parameter]) -> Dict[str, Any]:
    """The node's ``~name`` parameters of ``table``, defaults filled in and checked.

    Raises ValueError naming the parameter that is wrong, as ``resolve`` does.
    """
    return resolve(table, lambda name, default: rospy.get_param('~' + name, default))
