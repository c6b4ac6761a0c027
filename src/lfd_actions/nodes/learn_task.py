"""learn_task FILE... --task NAME -o PROGRAM.yaml: the command (``lfd_actions.task.learn_command``), with the
package's embedded default dataset found where the package is installed."""
from __future__ import annotations

import os
import sys

import rospkg

from lfd_actions.task import learn_command


def main(argv=None) -> int:
    try:
        default = os.path.join(rospkg.RosPack().get_path('lfd_actions'), 'data', 'default_demonstrations.csv')
    except rospkg.ResourceNotFound:
        default = ''
    # the ROS remappings a launch file adds (__name:=, __log:=) are not the command's
    arguments = [a for a in (sys.argv[1:] if argv is None else argv) if ':=' not in a]
    return learn_command.main(arguments, default)
