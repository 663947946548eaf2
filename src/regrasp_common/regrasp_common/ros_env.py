"""The environment every process that starts rclpy must have, set before rclpy.init.

DDS discovery stays on this host by default: an unset (or empty) ROS_AUTOMATIC_DISCOVERY_RANGE
becomes LOCALHOST, and then ROS_STATIC_PEERS and the deprecated ROS_LOCALHOST_ONLY are dropped so
that nothing widens it. A user's own setting (SUBNET, to reach an arm driver or Foxglove on another
computer) is kept as it is, with their ROS_STATIC_PEERS. The tests, CI and every make target set
LOCALHOST themselves. The ament index is the venv's prefix when nothing else is set (the PyPI
wheels install there).

A Fast DDS profile unless the user gave their own (FASTRTPS_DEFAULT_PROFILES_FILE or
FASTDDS_DEFAULT_PROFILES_FILE): with the range LOCALHOST, fastdds_profile_loopback.xml (UDPv4 on
127.0.0.1 only, by an interface whitelist, plus shared memory, no built-in transports: the
middleware listens on loopback only and sends only to it; docs/faults.md "DDS stays on loopback"
has what `ss -uanp` and strace show); with any other range the user chose, fastdds_profile.xml (no
transport limits). Both make discovery between processes take milliseconds (frequent initial
announcements) instead of the 2.6 s periodic announcement.

Plain os.environ work, no rclpy: unit-tested without starting DDS.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import MutableMapping

DISCOVERY_RANGE_VAR = "ROS_AUTOMATIC_DISCOVERY_RANGE"
DISCOVERY_RANGE = "LOCALHOST"  # the default when the user has set none
_PROFILE = Path(__file__).with_name("fastdds_profile.xml")
LOOPBACK_PROFILE = Path(__file__).with_name("fastdds_profile_loopback.xml")
# A profile in either is the user's own: none of ours is added beside it.
PROFILE_VARS = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def apply_ros_environment(env: MutableMapping[str, str], domain_id: int | None = None) -> None:
    """Fill `env` (os.environ or a copy) as ensure_ros_environment does; see the module doc."""
    if not env.get(DISCOVERY_RANGE_VAR):
        env[DISCOVERY_RANGE_VAR] = DISCOVERY_RANGE
        # The deprecated switch would only warn next to the new one; static peers would add
        # addresses beyond this host.
        env.pop("ROS_LOCALHOST_ONLY", None)
        env.pop("ROS_STATIC_PEERS", None)
    env.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    if not any(env.get(v) for v in PROFILE_VARS):
        loopback = env[DISCOVERY_RANGE_VAR] == DISCOVERY_RANGE
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(LOOPBACK_PROFILE if loopback else _PROFILE)
    env.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(int(domain_id))


def ensure_ros_environment(domain_id: int | None = None) -> None:
    """Set this process's ROS environment; call before rclpy.init (idempotent)."""
    apply_ros_environment(os.environ, domain_id)


def child_environment(domain_id: int | None = None) -> dict[str, str]:
    """The environment for a child process that will start rclpy."""
    ensure_ros_environment(domain_id)
    return dict(os.environ)
