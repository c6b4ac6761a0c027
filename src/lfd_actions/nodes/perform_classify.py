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

    def name(self, parts, stretches, counts) -> str:
        """Fill in each part's ``recognized``; the whole's label, a|b|c.

        ``stretches`` are the recording's runs of parts unbroken by a
        repositioning (``counts`` parts each): each is segmented on its own
        when it holds several, so that no move between them is named.
        """
        self.missing = False
        for entry, part in parts:
            answer = self.classify(part)
            entry.recognized = answer.label if answer is not None else ''
        labels, first = [], 0
        for stretch, count in zip(stretches, counts):
            if count == 1:
                labels.append(parts[first][0].recognized)
            else:
                answer = self.classify(stretch, segment=True)
                if answer is None:
                    return ''
                labels.append('|'.join(segment.label for segment in answer.segments) or answer.label)
            first += count
        return '|'.join(labels) if all(labels) else ''
