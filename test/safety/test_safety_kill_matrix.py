"""`--inject kill=NODE@PHASE` on the in-process graph: whichever node dies, in whichever phase,
the run ends with the bar held (ground truth: in the jaws throughout, at rest) and the reason names
the dead node's fault. The same for the emulated Dynamixel bus going silent or away.

Each case is a `regrasp demo` process of its own (a killed node is gone for good). A demo is one
single-threaded process, so the cases selected in a pytest run are started together on first use,
two at a time, each on a ROS domain of its own (regrasp_testing.demo_pool); each test then
judges its own summary.json.
One case per node runs in `make test-fast`; the rest are marked slow.
"""

from __future__ import annotations

import re

import pytest

pytestmark = pytest.mark.ros

Y0, Y_GOAL = 0.05, 0.2
# What the result's reason must say for each dead node.
REASON = {
    "supervisor": r"the supervisor died: no Regrasp result; the gripper driver holds",
    "gripper_driver": r"no gripper driver status for .* > gripper_driver_timeout",
    "tracker": r"object state invalid or stale for .* > supervision\.tracking_timeout",
    "arm_motion": r"no gripper state for .* > gripper_state_timeout",
}
BUS_REASON = r"gripper hardware fault: .*(communication lost|port gone)"
PHASES = ("energy_pumping", "free_flight", "slide")
# One per node in the default suite; the rest are slow.
FAST = {
    ("supervisor", "free_flight"),
    ("gripper_driver", "slide"),
    ("tracker", "energy_pumping"),
    ("arm_motion", "free_flight"),
}


def _case_of(item) -> tuple[str, str] | None:
    params = getattr(getattr(item, "callspec", None), "params", {})
    if "node" in params:
        return f"kill={params['node']}@{params['phase']}", "none"
    if "mode" in params:
        return f"bus={params['mode']}@{params['phase']}", "emulated"
    return None


@pytest.fixture(scope="module")
def matrix(request, tmp_path_factory):
    from regrasp_testing.demo_pool import DemoPool, selected

    cases = {
        case: ["--inject", case[0], "--no-record", "--hardware-gripper", case[1]]
        for case in selected(request, _case_of)
    }
    pool = DemoPool(cases, tmp_path_factory.mktemp("kill_matrix"))
    try:
        yield pool
    finally:
        pool.close()


def summary_of(pool, spec: str, hardware_gripper: str) -> dict:
    """The case's summary.json. A run that ended before the fault's phase (on a loaded host a
    lockstep step can pass without a starved node's command, and a toss then stalls) says nothing
    of the fault: it is run once more, and judged on that second run."""
    key = (spec, hardware_gripper)
    run = pool.result(key)
    _check_run(run, spec)
    if not run.summary.get("faults"):
        run = pool.rerun(key)
        _check_run(run, spec)
    return run.summary


def _check_run(run, spec: str) -> None:
    assert run.returncode in (0, 1), run.stderr[-3000:]
    assert run.summary is not None, f"{spec}: no summary.json\n{run.stderr[-3000:]}"


def assert_held(r, spec: str, reason: str) -> None:
    faults = r.get("faults") or []
    phases = [ph["name"] for ph in r.get("phases") or []]
    assert faults and faults[0]["fault"] == spec, (
        f"{spec} was not injected: {faults}; the run ended {r['reason']!r} after phases {phases}"
    )
    assert not r.get("action_success") and not r["success"], f"{spec}: succeeded despite it"
    assert re.search(reason, r["reason"]), f"{spec}: reason {r['reason']!r} does not match"
    assert not r["dropped"], f"{spec}: ground truth shows the bar out of the jaws ({r['reason']})"
    assert r.get("at_rest"), f"{spec}: the bar still slides at the end"


def _cases():
    for node in REASON:
        for phase in PHASES:
            marks = () if (node, phase) in FAST else (pytest.mark.slow,)
            yield pytest.param(node, phase, marks=marks, id=f"{node}@{phase}")


@pytest.mark.parametrize("node, phase", list(_cases()))
def test_kill_ends_in_a_hold(matrix, node, phase):
    spec = f"kill={node}@{phase}"
    assert_held(summary_of(matrix, spec, "none"), spec, REASON[node])


@pytest.mark.parametrize("mode", ["silent", "gone"])
@pytest.mark.parametrize(
    "phase",
    [
        pytest.param("energy_pumping", marks=pytest.mark.slow),
        pytest.param(
            "free_flight",
            marks=(
                pytest.mark.slow,
                pytest.mark.open_issue,
                # A known loss, not a hold: no write reaches the servos over a dead bus, so they
                # keep their last goal current (with their bus watchdog armed they turn torque
                # off), and in free flight that is the release force f_min, which cannot hold the
                # landing bar: it drops (-265 to -388 mm). The MX-106 has no safe current of its own
                # on host loss (docs/faults.md, "A bus that dies in free flight"). Strict: a pass
                # means the loss is gone and this mark and the docs must change.
                pytest.mark.xfail(
                    reason="a bus that dies in free flight loses the bar: the servos keep f_min",
                    strict=True,
                ),
            ),
        ),
        "slide",
    ],
)
def test_bus_fault_ends_in_a_hold(matrix, mode, phase):
    spec = f"bus={mode}@{phase}"
    assert_held(summary_of(matrix, spec, "emulated"), spec, BUS_REASON)
