"""Keep a node's main thread out of rospy while it works, so that Ctrl-C always ends it.

rospy shuts down from its SIGINT handler, and Python runs signal handlers on
the main thread between two bytecodes, wherever that thread is. A main thread
that publishes can be inside ``Publisher.publish`` holding a connection's lock
when the signal comes; the shutdown then waits for a topic lock that rospy's
registration thread holds while it waits for that connection's lock: neither
ever goes on. Seen twice in a busy ``make test``: a simulated arm that
``roslaunch`` could not stop, left running after its launch was killed
(``py-spy dump``: the main thread in ``_TopicManager.close_all`` under
``QueuedConnection.write_data``). Here the work runs in a thread of its own and
the main thread waits in ``rospy.spin()``, holding nothing when the signal comes.
"""
from __future__ import annotations

import threading
from typing import Callable, List, Optional, TypeVar

import rospy

T = TypeVar('T')


def work_beside_spin(work: Callable[[], T], name: str = 'work', interrupted: Optional[T] = None) -> T:
    """Run ``work`` in a thread while the main thread spins; returns what it returned.

    When ``work`` returns (or raises) the node shuts down; when the node shuts
    down (Ctrl-C, ``rosnode kill``), ``work`` is expected to notice
    ``rospy.is_shutdown()`` and return. The shutdown may also close a topic
    under a ``publish`` of ``work`` (rospy raises ROSException): then this
    returns ``interrupted``. Any other exception in ``work`` is raised again
    here, on the main thread.
    """
    outcome: List = []

    def run() -> None:
        try:
            outcome.append((True, work()))
        except rospy.ROSException as error:
            # rospy closes the topics before is_shutdown() turns true: ask whether one is under way
            outcome.append((True, interrupted) if rospy.core.is_shutdown_requested() else (False, error))
        except BaseException as error:  # noqa: B902 - handed to the main thread
            outcome.append((False, error))
        finally:
            if not rospy.core.is_shutdown_requested():
                rospy.signal_shutdown(f'{name} done')

    thread = threading.Thread(target=run, name=name)
    thread.start()
    rospy.spin()
    thread.join()
    ok, value = outcome[0]
    if not ok:
        raise value
    return value
