"""Test setup: DDS stays on this host and each pytest process gets its own ROS_DOMAIN_ID."""

from __future__ import annotations

import os

import pytest

from regrasp_common.ros_env import ensure_ros_environment

# 1..101 are safe domain ids here; parallel test runs (and CI beside a developer) must not
# cross-talk. One base per pytest run: the controller picks it and its xdist workers inherit it
# (a base per worker process, from each one's pid, let two workers' domains collide).
if "REGRASP_TEST_DOMAIN_ID" not in os.environ and "PYTEST_XDIST_WORKER" not in os.environ:
    os.environ["REGRASP_TEST_DOMAIN_ID"] = str(1 + os.getpid() % 100)
_RUN_UID = os.environ.get("PYTEST_XDIST_TESTRUNUID", "")  # the same in every worker of a run
_BASE_DOMAIN_ID = int(
    os.environ.get("REGRASP_TEST_DOMAIN_ID", 1 + (int(_RUN_UID, 16) if _RUN_UID else 0) % 100)
)
# A pytest-xdist worker (gw0, gw1, ...) is a process of its own: 25 domains further on per worker
# (regrasp_testing.demo_pool takes the domain 50 on as well, so two workers use four distinct ones).
_WORKER = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0")[2:] or 0)
TEST_DOMAIN_ID = 1 + (_BASE_DOMAIN_ID - 1 + 25 * _WORKER) % 101
# Held for the whole process (regrasp_common.domains, issue #28): a domain another regrasp run on
# this host holds (a sweep, a demo, another pytest run) is skipped for the next free one.
from regrasp_common.domains import try_hold  # noqa: E402

for _k in range(101):
    _DOMAIN_LOCK = try_hold(1 + (TEST_DOMAIN_ID - 1 + _k) % 101, "pytest")
    if _DOMAIN_LOCK is not None:
        TEST_DOMAIN_ID = _DOMAIN_LOCK.domain
        break
# The nodes keep a user's own discovery range; the tests never take one: loopback only.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
ensure_ros_environment(TEST_DOMAIN_ID)


@pytest.fixture
def ros_context():
    """An rclpy context of its own for a test that spins nodes in-process."""
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


# Tests that need the simulator (PyBullet and pybullet_data: no wheel for Python 3.12 here) carry
# the marker `sim`: given here by what their module uses or the fixtures they take (the fault rig,
# the demo pools), or set by the test itself (an iiwa case: its URDF comes from pybullet_data);
# without pybullet they are skipped with the reason.
SIM_USERS = (
    "regrasp_sim",
    "build_graph",
    "RegraspSession",
    "pybullet",
    "Launcher(",
    "FaultRig",
    "DemoPool",
)
SIM_FIXTURES = frozenset({"rig", "fresh"})  # test/faults/conftest.py: a FaultRig


def _uses_sim(path) -> bool:
    try:
        text = open(path).read()
    except OSError:
        return False
    return any(s in text for s in SIM_USERS)


def pytest_ignore_collect(collection_path, config):
    """Without pybullet, a module that imports the simulator cannot even be imported: leave it out
    (its tests are the ones the `sim` marker would skip)."""
    import importlib.util

    if collection_path.suffix != ".py" or not collection_path.name.startswith("test_"):
        return None
    if importlib.util.find_spec("pybullet") is None and _uses_sim(collection_path):
        return True
    return None


def pytest_collection_modifyitems(config, items):
    import importlib.util

    have_pybullet = importlib.util.find_spec("pybullet") is not None
    uses: dict[str, bool] = {}
    for item in items:
        path = str(item.fspath)
        if path not in uses:
            uses[path] = _uses_sim(path)
        if uses[path] or SIM_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.sim)
        if not have_pybullet and item.get_closest_marker("sim") is not None:
            item.add_marker(pytest.mark.skip(reason="needs the simulator (pybullet)"))
