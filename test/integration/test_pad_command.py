"""The ``pad`` command: it plays only once the listeners are connected, and says why it did not."""
import subprocess
import time

import yaml

from rosmaster import PrivateMaster


def test_pad_plays_every_message_once_the_listener_is_connected(ros_workspace):
    master = PrivateMaster()
    try:
        # nobody listens: it waits --wait seconds, then says what to start
        alone = master.start('rosrun', 'lfd_actions', 'pad', '--wait', '2', 'linear_z:1',
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out, err = alone.communicate(timeout=120)
        assert alone.returncode == 1, (out, err)
        assert 'nobody listened on /joy within 2 s' in err and 'teleop.launch' in err

        bad = master.start('rosrun', 'lfd_actions', 'pad', 'linear_z:soon',
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out, err = bad.communicate(timeout=120)
        assert bad.returncode == 2 and "'soon' is not a number of seconds" in err, (out, err)

        echo = master.start('rostopic', 'echo', '/joy', stdout=subprocess.PIPE, text=True)
        played = master.start('rosrun', 'lfd_actions', 'pad', 'linear_z:1', 'fingers_open:0.5',
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out, err = played.communicate(timeout=180)
        assert played.returncode == 0, (out, err)
        time.sleep(1.0)
        echo.terminate()
        text, _ = echo.communicate(timeout=30)
    finally:
        master.stop()
    messages = [m for m in yaml.safe_load_all(text) if m]
    axes = [m['axes'] for m in messages]
    # LT held for 1 s at 20 Hz from the first message on, D-pad up for 0.5 s, then the pad at rest
    assert axes[:20] == [[0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0]] * 20, axes[:3]
    assert axes[20:30] == [[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0]] * 10, axes[18:22]
    assert axes[30:] and all(a == [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0] for a in axes[30:])
