"""What perform_action asks classify_action: the name of each performed primitive, and of the whole goal."""
from __future__ import annotations

import rospy

from lfd_actions.nodes.conversions import demonstration_to_msg
from lfd_actions.srv import ClassifyAction, ClassifyActionRequest


class Namer:
    """Calls ``classify_action`` if it is running; '' when it is not (or fails).

    The wait for the service is generous (a busy machine answers the master's
    lookup late), but made once per goal: when it is not there, the goal's
    other parts are not named either, rather than each waiting in turn.
    """

    def __init__(self, service: str = 'classify_action', timeout: float = 5.0):
        self.service, self.timeout = service, timeout
        self.proxy = rospy.ServiceProxy(service, ClassifyAction)
        self.missing = False

    def classify(self, demo, segment: bool = False):
        if self.missing:
            return None
        try:
            self.proxy.wait_for_service(self.timeout)
        except rospy.ROSException as error:
            self.missing = True
            rospy.logwarn_throttle(30.0, f'perform_action: no names from {self.service}: {error}')
            return None
        try:
            answer = self.proxy(ClassifyActionRequest(demonstration=demonstration_to_msg(demo),
                                                      segment=segment))
        except (rospy.ROSException, rospy.ServiceException) as error:
            rospy.logwarn_throttle(30.0, f'perform_action: no names from {self.service}: {error}')
            return None
        return answer if answer.success else None

    def name(self, whole, parts) -> str:
        """Fill in each part's ``recognized``; the whole's label (segmented into a|b|c when several)."""
        self.missing = False
        for entry, part in parts:
            answer = self.classify(part)
            entry.recognized = answer.label if answer is not None else ''
        if len(parts) == 1:
            return parts[0][0].recognized
        answer = self.classify(whole, segment=True)
        if answer is None:
            return ''
        return '|'.join(segment.label for segment in answer.segments) or answer.label
