"""lab_check: the two computers' names, addresses and ports, checked and reported.

Started by ``robot.launch operator:=...`` and ``operator.launch robot:=...``
(docs/lab-setup.md). Every ``~period`` seconds it checks, with the rules of
``lfd_actions.network.checks``: the name this computer's nodes advertise
(``ROS_HOSTNAME``, ``ROS_IP`` or the host name) resolves to one of its
addresses, and is not loopback when the master is elsewhere; the master's
host resolves and is (on the operator's side) the robot's computer, ``~peer``;
``~peer`` resolves; and every node registered on the master answers at the
address it gave. It logs each problem once, when it appears, and when it is
fixed; it never stops anything.
"""
from __future__ import annotations

import os
import socket
from typing import List
from urllib.parse import urlparse

import rosgraph
import rospy

from lfd_actions.network.checks import (ERROR, OK, WARN, Finding, Reporter, advertised_name,
                                        check_master, check_node, check_own_address)
from lfd_actions.nodes.node_parameters import private_parameters
from lfd_actions.parameters import Parameter, describe

PARAMETERS = [
    Parameter('peer', '', '', 'the other computer, address or name: it must resolve here; "" '
              '= none'),
    Parameter('master_on_peer', False, '', 'the master must run on `~peer` (the operator\'s '
              'side: ROS_MASTER_URI must name the robot\'s computer)'),
    Parameter('period', 10.0, 's', 'check again this often; 0 = once', minimum=0.0),
    Parameter('timeout', 2.0, 's', 'how long a node\'s address may take to accept a connection',
              minimum=0.01),
]


def _resolve(name: str) -> List[str]:
    return sorted({info[4][0] for info in socket.getaddrinfo(name, None, proto=socket.IPPROTO_TCP)})


def _is_local(address: str) -> bool:
    """Only this machine's own addresses can be bound to."""
    family = socket.AF_INET6 if ':' in address else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        try:
            probe.bind((address, 0))
        except OSError:
            return False
    return True


def _connect(host: str, port: int, timeout: float) -> None:
    socket.create_connection((host, port), timeout=timeout).close()


class LabCheck:
    def __init__(self, params: dict):
        self.params = params
        self.reporter = Reporter()
        self.master = rosgraph.Master(rospy.get_name())

    def findings(self) -> List[Finding]:
        master_uri = rosgraph.get_master_uri()
        master_host = urlparse(master_uri).hostname or ''
        try:
            master_is_remote = not any(_is_local(a) for a in _resolve(master_host))
        except OSError:
            master_is_remote = True
        name, source = advertised_name(os.environ, socket.gethostname())
        findings = check_own_address(name, source, master_is_remote, _resolve, _is_local)
        findings += check_master(master_uri, self.params['peer'], self.params['master_on_peer'],
                                 _resolve, _is_local)
        try:
            _publishers, _subscribers, _services = self.master.getSystemState()
            nodes = sorted({n for group in (_publishers, _subscribers, _services)
                            for _topic, names in group for n in names})
            for node in nodes:
                if node == rospy.get_name():
                    continue
                try:
                    uri = self.master.lookupNode(node)
                except rosgraph.MasterError:
                    continue  # gone between the two calls
                findings.append(check_node(node, uri, _resolve, _connect, self.params['timeout']))
        except (OSError, rosgraph.MasterException) as error:
            findings.append(Finding(ERROR, f'the master ({master_uri})',
                                    f'does not answer ({error}): is roscore running there?'))
        return findings

    def check(self, _event=None) -> None:
        for level, line in self.reporter.changes(self.findings()):
            log = {OK: rospy.loginfo, WARN: rospy.logwarn, ERROR: rospy.logerr}[level]
            log(f'lab_check: {line}')

    def run(self) -> None:
        self.check()
        if self.params['period'] > 0:
            rospy.Timer(rospy.Duration(self.params['period']), self.check)
            rospy.spin()


def main() -> int:
    rospy.init_node('lab_check')
    try:
        params = private_parameters(PARAMETERS)
    except ValueError as error:
        rospy.logfatal(f'lab_check: {error}')
        return 1
    rospy.loginfo('lab_check:\n' + describe(PARAMETERS, params))
    LabCheck(params).run()
    return 0
