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


def start_adapter(name: str, table: Sequence[Parameter], make: Callable[[Dict[str, Any]], Adapter],
                  errors: Tuple[Type[Exception], ...] = (ValueError,)) -> Optional[Adapter]:
    """The node's adapter made from its private parameters, or None when it cannot start.

    The parameters are logged first (making the adapter may take a while: a
    dataset read, kernels warmed up); a bad parameter, or one of ``errors``
    while making the adapter, is logged as fatal, after ``name``.
    """
    try:
        params = private_parameters(table)
        rospy.loginfo(f'{name} parameters:\n' + describe(table, params))
        return make(params)
    except errors as error:
        rospy.logfatal(f'{name}: {error}')
        return None
