"""What a two-computer set-up needs of names, addresses and ports, checked (no ROS).

ROS 1 joins the robot's computer and the operator's laptop by names: each
node tells the master the address others should call it at (``ROS_IP``, or
``ROS_HOSTNAME``, or else the machine's host name), and every subscriber
connects straight to its publishers there. The usual faults are silent: a
name the other computer cannot resolve, an address that is this machine's
loopback, a firewall that drops the connections, a ``ROS_MASTER_URI`` left
at ``localhost`` (so ``roslaunch`` starts a master of its own). Each check
here returns ``Finding`` rows saying what is wrong and what to do.

The lookups are passed in (``resolve``, ``is_local``, ``connect``) so that
the rules are tested without a network; ``lab_check`` passes the socket
module's.
"""
from __future__ import annotations

import errno
import socket
from dataclasses import dataclass
from typing import Callable, List, Mapping, Optional, Sequence, Tuple
from urllib.parse import urlparse

Resolve = Callable[[str], Sequence[str]]            # name -> its addresses; OSError if none
IsLocal = Callable[[str], bool]                     # address -> is it one of this machine's
Connect = Callable[[str, int, float], None]         # host, port, timeout; OSError if no answer

OK, WARN, ERROR = 'ok', 'warn', 'error'


@dataclass(frozen=True)
class Finding:
    """One check's outcome: ``level`` ok, warn or error; ``subject`` what was checked."""

    level: str
    subject: str
    text: str


def advertised_name(environment: Mapping[str, str], hostname: str) -> Tuple[str, str]:
    """The name this machine's nodes give the master, and where it comes from.

    As rospy does: ``ROS_HOSTNAME`` first, then ``ROS_IP``, then the host name.
    """
    for variable in ('ROS_HOSTNAME', 'ROS_IP'):
        value = environment.get(variable, '').strip()
        if value:
            return value, variable
    return hostname, 'the host name (neither ROS_IP nor ROS_HOSTNAME is set)'


def _is_loopback(address: str) -> bool:
    return address.startswith('127.') or address == '::1'


def check_own_address(name: str, source: str, master_is_remote: bool, resolve: Resolve,
                      is_local: IsLocal) -> List[Finding]:
    """Whether others can reach this machine's nodes at ``name`` (from ``source``)."""
    subject = f'this computer ({name}, from {source})'
    try:
        addresses = list(resolve(name))
    except OSError as error:
        return [Finding(ERROR, subject, f'{name} does not resolve here ({_reason(error)}): set '
                        'ROS_IP to this computer\'s address instead, or add the name to /etc/hosts '
                        'on both computers')]
    if master_is_remote and all(_is_loopback(a) for a in addresses):
        return [Finding(ERROR, subject, f'{name} is this computer\'s loopback '
                        f'({", ".join(addresses)}): the other computer cannot reach it; set ROS_IP '
                        'to the address of the network interface the two computers share')]
    if not any(is_local(a) for a in addresses):
        return [Finding(ERROR, subject, f'{name} resolves to {", ".join(addresses)}, none of '
                        'which is this computer\'s: nodes here cannot listen there (a stale ROS_IP?)')]
    findings = [Finding(OK, subject, f'{name} is this computer ({", ".join(addresses)})')]
    if source.startswith('the host name') and master_is_remote:
        findings.append(Finding(WARN, f'the name of this computer ({name})',
                                f'other computers must resolve the name {name}; '
                                'set ROS_IP (or ROS_HOSTNAME to a name both resolve)'))
    return findings


def check_master(master_uri: str, peer: str, master_on_peer: bool, resolve: Resolve,
                 is_local: IsLocal) -> List[Finding]:
    """``ROS_MASTER_URI`` resolves, and is (or is not) on ``peer`` as the set-up wants."""
    subject = f'the master ({master_uri})'
    host = urlparse(master_uri).hostname or ''
    try:
        master_addresses = set(resolve(host))
    except OSError as error:
        return [Finding(ERROR, subject, f'its host {host!r} does not resolve here '
                        f'({_reason(error)})')]
    if not peer:
        return [Finding(OK, subject, f'{host} resolves to {", ".join(sorted(master_addresses))}')]
    try:
        peer_addresses = set(resolve(peer))
    except OSError as error:
        return [Finding(ERROR, f'the other computer ({peer})', f'{peer} does not resolve here '
                        f'({_reason(error)}): use its address, or add it to /etc/hosts')]
    on_peer = bool(master_addresses & peer_addresses)
    if master_on_peer and not on_peer:
        local = any(is_local(a) for a in master_addresses)
        return [Finding(ERROR, subject, f'the master should be on the robot\'s computer {peer}, '
                        f'but ROS_MASTER_URI names {host}'
                        + (', this computer: roslaunch started a master of its own here, and '
                           'nothing reaches the arm' if local else '')
                        + f'; export ROS_MASTER_URI=http://{peer}:11311 and launch again')]
    if not master_on_peer and on_peer:
        return [Finding(WARN, subject, f'the master is on {peer}; robot.launch expects it on the '
                        'robot\'s computer, where it runs')]
    return [Finding(OK, subject, f'{host} resolves to {", ".join(sorted(master_addresses))}')]


def check_node(node: str, uri: str, resolve: Resolve, connect: Connect,
               timeout: float) -> Finding:
    """Whether ``node``'s XML-RPC address (from the master) is reachable from here."""
    parsed = urlparse(uri)
    host, port = parsed.hostname or '', parsed.port or 0
    subject = f'node {node} ({uri})'
    try:
        resolve(host)
    except OSError as error:
        return Finding(ERROR, subject, f'its computer calls itself {host}, which does not resolve '
                       f'here ({_reason(error)}): nothing here can subscribe to its topics or call '
                       f'its services; on that computer set ROS_IP to its address (or make {host} '
                       'resolve here, /etc/hosts)')
    try:
        connect(host, port, timeout)
    except OSError as error:
        return Finding(ERROR, subject, _connect_problem(host, port, error, timeout))
    return Finding(OK, subject, f'answers at {host}:{port}')


def _connect_problem(host: str, port: int, error: OSError, timeout: float) -> str:
    if isinstance(error, socket.timeout) or error.errno in (errno.ETIMEDOUT, errno.EAGAIN):
        return (f'no answer from {host}:{port} within {timeout:g} s: a firewall dropping '
                'connections (ROS needs every TCP port open between the two computers), or '
                'a link that is down')
    if error.errno == errno.ECONNREFUSED:
        return (f'{host}:{port} refused the connection: the node has died without unregistering, '
                f'or {host} is not that computer (two computers using one name or address?), '
                'or a firewall rejecting connections')
    if error.errno in (errno.EHOSTUNREACH, errno.ENETUNREACH):
        return f'no route to {host}: the link is down, or the address is on another network'
    return f'cannot connect to {host}:{port}: {_reason(error)}'


def _reason(error: OSError) -> str:
    return getattr(error, 'strerror', None) or str(error) or type(error).__name__


class Reporter:
    """Remembers what was said, so a repeated check reports only what changed."""

    def __init__(self):
        self._said: dict = {}

    def changes(self, findings: Sequence[Finding]) -> List[Tuple[str, str]]:
        """(level, line) to log: new problems, problems that cleared, and the first all-clear."""
        lines: List[Tuple[str, str]] = []
        current = {f.subject: f for f in findings}
        for subject, finding in current.items():
            before: Optional[Finding] = self._said.get(subject)
            if finding.level != OK and (before is None or before.text != finding.text):
                lines.append((finding.level, f'{subject}: {finding.text}'))
            elif finding.level == OK and before is not None and before.level != OK:
                lines.append((OK, f'{subject}: fixed, {finding.text}'))
        first = not self._said
        self._said = current
        if first and all(f.level == OK for f in findings):
            nodes = [f for f in findings if f.subject.startswith('node ')]
            lines.append((OK, 'all clear: ' + '; '.join(f'{f.subject}: {f.text}' for f in findings
                                                         if f not in nodes)
                          + f'; {len(nodes)} nodes answer at the addresses they gave'))
        return lines
