"""The two-computer checks, on made-up names and addresses (no network)."""
import errno
import socket

import pytest

from lfd_actions.network.checks import (ERROR, OK, WARN, Finding, Reporter, advertised_name,
                                        check_master, check_node, check_own_address)

HOSTS = {'robot.lab': ['10.0.0.1'], 'laptop.lab': ['10.0.0.2'], 'localhost': ['127.0.0.1'],
         '10.0.0.1': ['10.0.0.1'], '10.0.0.2': ['10.0.0.2'], '127.0.0.1': ['127.0.0.1']}
LAPTOP = {'10.0.0.2', '127.0.0.1'}   # this machine's addresses, in these tests


def resolve(name):
    if name not in HOSTS:
        raise socket.gaierror(-3, 'Temporary failure in name resolution')
    return HOSTS[name]


def is_local(address):
    return address in LAPTOP


@pytest.mark.parametrize('environment, expected', [
    ({'ROS_HOSTNAME': 'laptop.lab', 'ROS_IP': '10.0.0.2'}, ('laptop.lab', 'ROS_HOSTNAME')),
    ({'ROS_IP': '10.0.0.2'}, ('10.0.0.2', 'ROS_IP')),
    ({'ROS_IP': ' '}, ('box', 'the host name (neither ROS_IP nor ROS_HOSTNAME is set)')),
])
def test_the_advertised_name_is_rospys(environment, expected):
    assert advertised_name(environment, 'box') == expected


def test_own_address_that_is_fine():
    findings = check_own_address('10.0.0.2', 'ROS_IP', True, resolve, is_local)
    assert [f.level for f in findings] == [OK]


@pytest.mark.parametrize('name, remote, says', [
    ('nowhere.lab', True, 'nowhere.lab does not resolve here (Temporary failure in name resolution)'),
    ('localhost', True, "localhost is this computer's loopback (127.0.0.1)"),
    ('robot.lab', True, "resolves to 10.0.0.1, none of which is this computer's"),
])
def test_own_address_problems(name, remote, says):
    [finding] = check_own_address(name, 'ROS_HOSTNAME', remote, resolve, is_local)
    assert finding.level == ERROR and says in finding.text


def test_loopback_is_fine_when_everything_is_here_and_the_host_name_warns_only_across():
    assert check_own_address('localhost', 'ROS_IP', False, resolve, is_local)[0].level == OK
    source = 'the host name (neither ROS_IP nor ROS_HOSTNAME is set)'
    levels = [f.level for f in check_own_address('laptop.lab', source, True, resolve, is_local)]
    assert levels == [OK, WARN]
    assert [f.level for f in check_own_address('laptop.lab', source, False, resolve, is_local)] == [OK]


def test_a_master_left_at_localhost_on_the_laptop_is_named():
    [finding] = check_master('http://localhost:11311', 'robot.lab', True, resolve, is_local)
    assert finding.level == ERROR
    assert 'roslaunch started a master of its own here' in finding.text
    assert 'export ROS_MASTER_URI=http://robot.lab:11311' in finding.text


def test_the_master_where_it_should_be():
    assert check_master('http://10.0.0.1:11311', 'robot.lab', True, resolve, is_local)[0].level == OK
    assert check_master('http://robot.lab:11311', '', False, resolve, is_local)[0].level == OK
    [warn] = check_master('http://robot.lab:11311', 'robot.lab', False, resolve, is_local)
    assert warn.level == WARN   # robot.launch's side, with the master on the laptop


@pytest.mark.parametrize('uri, peer, says', [
    ('http://nowhere.lab:11311', '', "its host 'nowhere.lab' does not resolve"),
    ('http://robot.lab:11311', 'nowhere.lab', 'nowhere.lab does not resolve here'),
])
def test_names_that_do_not_resolve(uri, peer, says):
    [finding] = check_master(uri, peer, True, resolve, is_local)
    assert finding.level == ERROR and says in finding.text


def _connect_raising(error):
    def connect(host, port, timeout):
        raise error
    return connect


@pytest.mark.parametrize('error, says', [
    (socket.timeout('timed out'), 'no answer from 10.0.0.1:4321 within 2 s: a firewall'),
    (ConnectionRefusedError(errno.ECONNREFUSED, 'refused'), 'refused the connection'),
    (OSError(errno.EHOSTUNREACH, 'No route to host'), 'no route to 10.0.0.1'),
    (OSError(errno.EPERM, 'Operation not permitted'), 'cannot connect to 10.0.0.1:4321'),
])
def test_nodes_that_do_not_answer(error, says):
    finding = check_node('/guard', 'http://10.0.0.1:4321/', resolve, _connect_raising(error), 2.0)
    assert finding.level == ERROR and says in finding.text


def test_a_node_whose_name_does_not_resolve_and_one_that_answers():
    bad = check_node('/xbox_teleop', 'http://laptop.local:4321/', resolve, None, 2.0)
    assert bad.level == ERROR and 'calls itself laptop.local, which does not resolve' in bad.text
    calls = []
    good = check_node('/guard', 'http://robot.lab:4321/', resolve,
                      lambda *arguments: calls.append(arguments), 2.0)
    assert good.level == OK and calls == [('robot.lab', 4321, 2.0)]


def test_the_reporter_says_each_problem_once_and_when_it_clears():
    reporter = Reporter()
    fine = Finding(OK, 'node /a', 'answers')
    broken = Finding(ERROR, 'node /a', 'no answer')
    first = reporter.changes([fine])
    assert len(first) == 1 and first[0][1].startswith('all clear') and '1 nodes answer' in first[0][1]
    assert reporter.changes([fine]) == []
    assert reporter.changes([broken]) == [(ERROR, 'node /a: no answer')]
    assert reporter.changes([broken]) == []
    assert reporter.changes([fine]) == [(OK, 'node /a: fixed, answers')]
