"""Issue #28: with discovery LOCALHOST and the project's Fast DDS profile, the middleware listens on
loopback only. A child process brings up two nodes that talk (as an in-process graph does), then
reads `ss -uanp` for its own sockets (docs/faults.md, "DDS stays on loopback", has what it shows).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

CHILD = textwrap.dedent(
    """
    import json, os, subprocess, time
    from regrasp_common.ros_env import ensure_ros_environment
    ensure_ros_environment()
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import String
    rclpy.init()
    a, b = Node("loopback_pub"), Node("loopback_sub")
    got = []
    pub = a.create_publisher(String, "loopback_probe", 10)
    b.create_subscription(String, "loopback_probe", lambda m: got.append(m.data), 10)
    ex = SingleThreadedExecutor()
    ex.add_node(a)
    ex.add_node(b)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 10 and len(got) < 20:
        pub.publish(String(data="x"))
        ex.spin_once(timeout_sec=0.02)
    out = subprocess.run(["ss", "-uanp"], capture_output=True, text=True).stdout
    mine = [ln.split()[3] for ln in out.splitlines() if f"pid={os.getpid()}," in ln]
    print(json.dumps({"received": len(got), "sockets": mine,
                      "profile": os.environ.get("FASTRTPS_DEFAULT_PROFILES_FILE", "")}))
    rclpy.shutdown()
    """
)


@pytest.fixture(scope="module")
def sockets():
    if shutil.which("ss") is None:
        pytest.skip("no `ss` on this machine")
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
    }
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    r = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stderr[-3000:]
    data = json.loads(r.stdout.strip().splitlines()[-1])
    assert data["received"] >= 20, data
    assert data["profile"].endswith("fastdds_profile_loopback.xml"), data
    return data["sockets"]


def _split(addr: str) -> tuple[str, int]:
    host, _, port = addr.rpartition(":")
    return host.strip("[]"), int(port)


def test_every_dds_port_listens_on_loopback_only(sockets):
    domain = int(os.environ["ROS_DOMAIN_ID"])
    lo, hi = 7400 + 250 * domain, 7400 + 250 * (domain + 1)  # RTPS ports of this domain
    dds = [s for s in sockets if lo <= _split(s)[1] < hi]
    assert dds, sockets
    assert all(_split(s)[0] == "127.0.0.1" for s in dds), sockets
    # the rest (fixed and output ports) that are not ephemeral are on loopback too
    fixed = [s for s in sockets if _split(s)[1] < 32768]
    assert all(_split(s)[0] == "127.0.0.1" for s in fixed), sockets


@pytest.mark.xfail(
    strict=True,
    reason="rmw_fastrtps with LOCALHOST still opens two send sockets on ephemeral ports bound "
    "to 0.0.0.0 and to the host's own address, besides the profile's loopback ones "
    "(docs/faults.md, 'DDS stays on loopback'); strace shows every datagram sent goes to "
    "127.0.0.1",
)
def test_no_socket_is_bound_to_another_address(sockets):
    assert all(_split(s)[0] == "127.0.0.1" for s in sockets), sockets
