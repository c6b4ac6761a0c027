"""A node's private parameters: the ROS side of ``lfd_actions.parameters``."""
from __future__ import annotations

from typing import Any, Callable, Dict, Optional, Sequence, Tuple, Type, TypeVar

import rospy

from ..parameters import Parameter, describe, resolve

Adapter = TypeVar('Adapter')


def private_parameters(table: Sequence[Parameter]) -> Dict[str, Any]:
    """The node's ``~name`` parameters of ``table``, defaults filled in and checked.

    Raises ValueError naming the parameter that is wrong, as ``resolve`` does.
    """
    return resolve(table, lambda name, default: rospy.get_param('~' + name, default))


def run_adapter(name: str, table: Sequence[Parameter], make: Callable[[Dict[str, Any]], Adapter],
                errors: Tuple[Type[Exception], ...] = (ValueError,),
                run: Optional[Callable[[Adapter], int]] = None, node_name: str = '') -> int:
    """A node's life: ``rospy.init_node``, its adapter made from its private parameters, then ``run``.

    The parameters are logged first (making the adapter may take a while: a
    dataset read, kernels warmed up); a bad parameter, or one of ``errors``
    while making the adapter, is logged as fatal after ``name``, and the exit
    status is 1. Otherwise it is what ``run(adapter)`` returns (None:
    ``rospy.spin()``, then 0). ``node_name`` (default ``name``) is the ROS name.
    """
    rospy.init_node(node_name or name)
    try:
        params = private_parameters(table)
        rospy.loginfo(f'{name} parameters:\n' + describe(table, params))
        adapter = make(params)
    except errors as error:
        rospy.logfatal(f'{name}: {error}')
        return 1
    if run is None:
        rospy.spin()
        return 0
    return run(adapter)
