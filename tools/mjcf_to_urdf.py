"""Writes the URDF of an MJCF arm (robot_description for ROS consumers).

    python tools/mjcf_to_urdf.py [ARM] > models/<arm>.urdf      (default ARM: arm6)

test/core/test_description.py checks that models/arm6.urdf is this script's output and that
it has the MJCF's kinematics, gravity and masses.
"""

import sys

from contact_path_teach.arms import load_arm
from contact_path_teach.description import urdf_from_mjcf

if __name__ == '__main__':
    spec = load_arm(sys.argv[1] if len(sys.argv) > 1 else None)
    sys.stdout.write(urdf_from_mjcf(spec.mjcf, spec))
