"""End-to-end regrasps in the simulator with every node in the loop and the tracker as the only
source of y: in one process (the demo's path) and as one process per node (as launch would).
Judged on the simulator's ground truth, which no controller sees."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from regrasp_bringup.session import RegraspSession

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIM_PAPER = os.path.join(REPO, "config", "sim_paper.yaml")
MANIPULATOR_H = os.path.join(REPO, "config", "manipulator_h.yaml")
TOLERANCE = 0.002
REGRASP = [sys.executable, "-m", "regrasp_bringup.cli"]


def assert_regrasped(result, y_goal):
    assert result.action_success, result.reason
    assert not result.dropped and result.at_rest
    assert abs(result.y_final - y_goal) <= TOLERANCE, result
    assert result.success


@pytest.mark.slow
def test_demo_regrasps_the_paper_case_and_writes_its_report(tmp_path):
    """`regrasp demo` with no options: 0.05 -> 0.2 m on the 0.4 m bar, 3-DOF arm, bag + report."""
    out = tmp_path / "demo"
    proc = subprocess.run(
        REGRASP + ["demo", "--out", str(out)], cwd=REPO, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    for key in (
        "y0",
        "y_goal",
        "y_final",
        "error_m",
        "success",
        "dropped",
        "regrasp_time_s",
        "max_normal_force_n",
        "phases",
    ):
        assert key in s, key
    assert s["success"] is True and s["dropped"] is False
    assert s["y0"] == pytest.approx(0.05) and s["y_goal"] == pytest.approx(0.2)
    assert abs(s["error_m"]) <= TOLERANCE
    names = [p["name"] for p in s["phases"]]
    for phase in (
        "impulse",
        "energy_pumping",
        "release_brake",
        "free_flight",
        "catch",
        "slide",
        "hold",
        "done",
    ):
        assert phase in names, names
    assert all(p["end_s"] >= p["start_s"] for p in s["phases"])
    # The tracker, not ground truth, fed the supervisor: the two agree to a few millimetres.
    assert s["tracking_error_rms_m"] < 0.002
    for png in ("y.png", "energy.png", "gripper_accel.png", "normal_force.png"):
        assert (out / "plots" / png).stat().st_size > 1000
    assert (out / "frames.png").stat().st_size > 1000
    assert_demo_bag_is_complete(out / "bag")


def assert_demo_bag_is_complete(bag):
    """The demo's bag reads with rosbags (embedded definitions only) and with the mcap reader and
    its ROS 2 decoder; every message deserialises; topics published together have equal counts."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    stamps: dict[str, list[float]] = {}
    with AnyReader([bag], default_typestore=get_typestore(Stores.EMPTY)) as reader:
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            st = (
                msg.clock
                if conn.topic == "/clock"
                else getattr(getattr(msg, "header", None), "stamp", None)
            )
            stamps.setdefault(conn.topic, []).append(
                st.sec + st.nanosec * 1e-9 if st is not None else 0.0
            )
    mcap_counts: dict[str, int] = {}
    for path in bag.glob("*.mcap"):
        with open(path, "rb") as f:
            for _, channel, _, _ in make_reader(
                f, decoder_factories=[DecoderFactory()]
            ).iter_decoded_messages():
                mcap_counts[channel.topic] = mcap_counts.get(channel.topic, 0) + 1
    assert mcap_counts == {t: len(v) for t, v in stamps.items()}
    # The simulator publishes these every control period, the supervisor those every step, the
    # camera and the tracker these every frame: over the stretch all of a group were recorded, equal
    # counts, so no message was lost on the way into the bag.
    together = [
        ("/clock", "/joint_states", "/sim/ground_truth"),
        ("/regrasp/status", "/regrasp/normal_force_cmd", "/regrasp/gripper_accel_cmd"),
        ("/camera/image_raw", "/camera/camera_info", "/regrasp/object_state"),
    ]
    for group in together:
        t0 = max(min(stamps[t]) for t in group) + 1e-6
        t1 = min(max(stamps[t]) for t in group) - 1e-6
        counts = {t: sum(t0 <= x <= t1 for x in stamps[t]) for t in group}
        assert len(set(counts.values())) == 1, counts
        assert min(counts.values()) > 300, counts


class DomainProbe:
    """A participant of its own on the test's domain that lists the node names it sees."""

    def __init__(self):
        import rclpy

        self._ctx = rclpy.Context()
        rclpy.init(context=self._ctx)
        self._node = rclpy.create_node("domain_probe", context=self._ctx)

    def wait(self, done, timeout_s: float = 10.0) -> set[str]:
        """Poll the names until `done(names)` or `timeout_s`; the last names."""
        import time

        end = time.monotonic() + timeout_s
        while not done(names := set(self._node.get_node_names())) and time.monotonic() < end:
            time.sleep(0.1)
        return names

    def close(self) -> None:
        import rclpy

        self._node.destroy_node()
        rclpy.shutdown(context=self._ctx)


@pytest.mark.slow
def test_in_process_graph_regrasps_down_and_the_experiment_case():
    """The downward case (no toss) and the hardware experiment's bar, in one session each."""
    with RegraspSession(SIM_PAPER, arm="planar3") as s:
        r = s.regrasp(0.3, 0.12)
        assert_regrasped(r, 0.12)
        names = [p["name"] for p in r.phases]
        assert "impulse" not in names and "free_flight" not in names and "slide" in names
        ours = {n.get_name() for n in [*s.graph.nodes.values(), s.client]}
        probe = DomainProbe()
        assert ours <= probe.wait(lambda names: ours <= names), "the probe never saw the graph"
    # A closed session leaves the domain, its client too: a node left alive keeps its
    # topics in the discovery (and the bags) of every later graph on the domain.
    try:
        assert not probe.wait(lambda names: not names & ours) & ours
    finally:
        probe.close()
    with RegraspSession(MANIPULATOR_H, arm="planar3") as s:
        assert_regrasped(s.regrasp(0.09, 0.11), 0.11)


@pytest.mark.slow
def test_iiwa_regrasps_the_paper_case_then_the_downward_one():
    """The KUKA iiwa 7R: the paper's case, then the downward case in the same session (after a
    reset). The hardware experiment's bar is the planar arm's (above): the arm changes nothing in
    it that these two do not already cover, and each regrasp costs CI half a minute."""
    with RegraspSession(SIM_PAPER, arm="iiwa") as s:
        assert_regrasped(s.regrasp(0.05, 0.2), 0.2)
        assert_regrasped(s.regrasp(0.3, 0.12), 0.12)


@pytest.mark.slow
def test_graph_as_separate_processes_regrasps():
    """One process per node over DDS on this host; the test process is only the action client."""
    from regrasp_bringup.launcher import Launcher, processes_of

    launcher = Launcher(SIM_PAPER, arm="planar3", grace=5.0)
    launcher.start()
    try:
        with RegraspSession(SIM_PAPER, nodes=()) as s:
            r = s.regrasp(0.05, 0.2, timeout_s=240)
        assert_regrasped(r, 0.2)
        assert not launcher.exited(), launcher.exited()
    finally:
        codes = launcher.stop()
    assert not processes_of(launcher.launch_id)
    assert all(c == 0 for c in codes.values()), codes


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--yd", "0.5"], "--yd = 0.5"),
        (["--y0", "nan"], "--y0 = nan"),
        (["--config", "no/such.yaml"], "no/such.yaml"),
    ],
)
def test_demo_refuses_bad_input_with_exit_2(tmp_path, argv, needle):
    out = tmp_path / "out"
    proc = subprocess.run(
        REGRASP + ["demo", "--out", str(out)] + argv,
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr
    assert not out.exists()  # refused before anything moved or was written


def test_demo_refuses_a_config_typo(tmp_path):
    bad = tmp_path / "typo.yaml"
    bad.write_text(
        open(SIM_PAPER).read().replace("    energy:\n      offset:", "    energy:\n      ofset:")
    )
    proc = subprocess.run(
        REGRASP + ["demo", "--config", str(bad), "--out", str(tmp_path / "o")],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert "energy.ofset" in proc.stderr and "energy.offset" in proc.stderr


@pytest.mark.slow
def test_regrasp_with_the_jaws_through_the_dynamixel_driver_on_an_emulated_bus():
    """The simulator's arm and bar, the jaw commands (efforts, N) routed through the MX-106 driver
    and emulator."""
    with RegraspSession(MANIPULATOR_H, arm="planar3", hardware_gripper="emulated") as s:
        r = s.regrasp(0.09, 0.11)
        assert_regrasped(r, 0.11)
        # The emulated servos saw goal-current writes, so the commands really went over the bus.
        assert any(t.address == 102 for t in list(s.rig.emulated.bus.transactions))


@pytest.mark.slow
def test_a_cancel_ends_in_a_hold_and_the_next_regrasp_after_a_reset_succeeds():
    """Cancel mid-toss: the bar stays held and the arm stops. Then /sim/reset moves the arm back to
    its start pose behind the arm controller's back; it must re-take its place and regrasp again."""
    with RegraspSession(SIM_PAPER, arm="planar3") as s:
        s.reset(0.05)
        s.spin_sim(0.02)
        rf = s.send_goal(0.2)
        assert s.spin_until(
            lambda: (
                s.status is not None
                and s.status.phase_name == "energy_pumping"
                and s.status.gripper_velocity > 0.5
            ),
            60,
        )
        s.goal_handle.cancel_goal_async()
        assert s.spin_until(rf.done, 60)
        res = rf.result()
        assert not res.result.success and "cancel" in res.result.reason
        s.spin_sim(0.5)
        assert s.status.phase_name == "abort"
        assert s.ground_truth.in_jaws and abs(s.ground_truth.gripper_velocity) < 0.01
        assert s.status.normal_force_cmd >= 3.0
        assert_regrasped(s.regrasp(0.05, 0.2), 0.2)


@pytest.mark.slow
def test_a_goal_near_the_bar_end_is_reached_in_one_toss():
    """0.02 -> 0.36 m on the 0.4 m bar: the gripper's travel while braking and f_min in flight make
    the paper's toss fall short of y_d; the toss plan allows for them (docs/recovery.md), so the
    graph regrasps with a single toss (re-tossing is off here: it would hide a short toss)."""
    overrides = {"recovery.max_tosses": 1}
    with RegraspSession(SIM_PAPER, arm="planar3", overrides={"supervisor": overrides}) as s:
        result = s.regrasp(0.02, 0.36)
    assert_regrasped(result, 0.36)
    assert sum(p["name"] == "impulse" for p in result.phases) == 1, result.phases


def fast_time_ratio(result, config, y0, yd):
    """regrasp time (first active phase to DONE, sim time) over the time limit of the task."""
    from regrasp_common.config import load_config
    from regrasp_control.core.state_machine import ControllerParams

    ph = result.phases
    k = next(i for i, p in enumerate(ph) if p["name"] in ("impulse", "slide"))
    start = ph[k]["start_s"]
    done = next(p["start_s"] for p in ph[k:] if p["name"] == "done")
    limit = ControllerParams.from_config(load_config(config)).time_limit(y0, yd).seconds
    return (done - start) / limit


@pytest.mark.slow
def test_fast_mode_regrasps_the_paper_and_downward_cases_within_three_time_limits():
    """controller.mode fast with the tracker in the loop: within 2 mm at rest, held, and no more
    than 3 times the time limit (docs/control.md; the issue's bar, on sim time)."""
    fast = {"supervisor": {"controller.mode": "fast"}}
    with RegraspSession(SIM_PAPER, arm="planar3", overrides=fast) as s:
        for y0, yd in ((0.05, 0.2), (0.3, 0.12)):
            r = s.regrasp(y0, yd)
            assert_regrasped(r, yd)
            assert fast_time_ratio(r, SIM_PAPER, y0, yd) <= 3.0, r.phases


@pytest.mark.slow
def test_a_late_arm_keeps_the_gripper_still_in_a_downward_slide(tmp_path):
    """config/manipulator_h_real.yaml in the simulator: the arm answers about 35 ms late and the
    bar's friction nudges its drives. A downward regrasp has no toss to fit the arm's delay on, so
    the brake must go by gripper.arm_delay: with a 5 ms brake (arm_delay 0) the gripper swung at
    +-0.8 m/s in the slide's hold and this draw of the sim campaign dropped the bar."""
    import numpy as np

    from regrasp_bringup.reporting import series_from_bag

    real = os.path.join(REPO, "config", "manipulator_h_real.yaml")
    sim = {"bar.mass": 0.0553, "friction.mu": 0.345, "friction.nu": 0.345, "sim.seed": 702330780}
    bag = tmp_path / "bag"
    with RegraspSession(real, arm="planar3", overrides={"sim": sim}, record_dir=bag) as s:
        r = s.regrasp(0.3135, 0.0549)
    assert not r.dropped, r
    s = series_from_bag(bag)
    phases = zip(s.status.t, s.status.cols["phase_name"], strict=True)
    first_toss = min((t for t, name in phases if name == "impulse"), default=np.inf)
    before = np.asarray(s.ground_truth.t) < first_toss
    speeds = np.abs(s.ground_truth.array("gripper_velocity"))[before]
    assert len(speeds) > 100 and np.all(np.isfinite(speeds))
    assert speeds.max() < 0.1, speeds.max()


@pytest.mark.slow
def test_a_bar_tilted_towards_the_camera_is_regrasped_within_the_tolerance():
    """config/manipulator_h_real.yaml in the simulator, on a draw whose bar tilts 2.95 deg in the
    pads' plane (sim.seed 7): on the plain pixel scale the tracker reads the nearer end's
    magnification as about 1.5 mm of y at this goal, and the regrasp ended 2.1 mm off with
    tracker.perspective false (0.9 mm with it); the pinhole model takes most of it out
    (docs/perception.md)."""
    import math
    import random

    from regrasp_common.config import load_config
    from regrasp_common.imperfections import draw_world
    from regrasp_sim.scene import bar_tilt

    real = os.path.join(REPO, "config", "manipulator_h_real.yaml")
    realism = load_config(real, sections=("realism",)).realism
    tilt = bar_tilt(draw_world(realism, random.Random("world-7")), 7)
    assert abs(math.degrees(tilt)) > 2.9
    with RegraspSession(real, arm="planar3", overrides={"sim": {"sim.seed": 7}}) as s:
        r = s.regrasp(0.09, 0.11)
    assert_regrasped(r, 0.11)
