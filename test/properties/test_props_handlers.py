"""Property tests of every message handler: the nodes' callbacks called with messages of any
values, stamps, shapes and encodings. None of them raises, and what each publishes is safe:
finite, within its limits, and (the supervisor, idle or after an abort) a clamp of at least the
holding force.

The nodes are built once per module from the paper's config and never spun: the handlers are
called directly, and their publishers are replaced by captures.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st
from regrasp_testing.properties import CONFIG, PROPS, Capture, any_float, finite, nanosec, sec

pytestmark = pytest.mark.ros

CLI = ["--ros-args", "--params-file", CONFIG]


@pytest.fixture(scope="module")
def ctx():
    import rclpy

    c = rclpy.Context()
    rclpy.init(context=c)
    yield c
    rclpy.try_shutdown(context=c)


def _build(ctx, cls, **extra):
    from rclpy.parameter import Parameter

    params = [Parameter(k, value=v) for k, v in extra.items()]
    return cls(context=ctx, cli_args=CLI, parameter_overrides=params)


@pytest.fixture(scope="module")
def supervisor(ctx):
    from regrasp_control.supervisor_node import SupervisorNode

    node = _build(ctx, SupervisorNode)
    node.force_pub, node.accel_pub, node.status_pub = Capture(), Capture(), Capture()
    yield node
    node.destroy_node()


def _stamp(msg, s, ns):
    msg.header.stamp.sec, msg.header.stamp.nanosec = s, ns % 1_000_000_000
    return msg


object_states = st.builds(
    lambda s, ns, y, yd, valid: (s, ns, y, yd, valid),
    sec,
    nanosec,
    any_float,
    any_float,
    st.booleans(),
)
gripper_states = st.builds(
    lambda s, ns, h, v, valid: (s, ns, h, v, valid),
    st.integers(min_value=0, max_value=10**6),
    nanosec,
    any_float,
    any_float,
    st.booleans(),
)


@PROPS
@given(
    active=st.booleans(),
    inputs=st.lists(
        st.one_of(object_states.map(lambda v: ("o", v)), gripper_states.map(lambda v: ("g", v))),
        max_size=12,
    ),
)
def test_supervisor_on_any_object_and_gripper_states(supervisor, active, inputs):
    from regrasp_interfaces.msg import GripperState, ObjectState

    sup = supervisor
    p = sup.controller.p
    if active and not sup.controller.active:
        sup.controller.start(0.2, None)
    forces, accels = sup.force_pub.msgs, sup.accel_pub.msgs
    forces.clear()
    accels.clear()
    for kind, v in inputs:
        if kind == "o":
            s, ns, y, yd, valid = v
            sup.on_object_state(_stamp(ObjectState(y=y, y_dot=yd, valid=valid), s, ns))
        else:
            s, ns, h, vel, valid = v
            sup.on_gripper_state(_stamp(GripperState(height=h, velocity=vel, valid=valid), s, ns))
    sup.on_watchdog()
    for f in forces:
        assert finite(f.normal_force) and 0.0 <= f.normal_force <= p.max_normal_force + 1e-9
    for a in accels:
        assert finite(a.accel.linear.z)
    if not sup.controller.active and forces:  # idle or aborted: the hold clamps the bar
        from regrasp_control.core.friction import no_slip_normal_force

        hold = no_slip_normal_force(p.mass, 0.0, p.mu, max(p.hold_safety_factor, 1.0))
        assert forces[-1].normal_force >= min(hold, p.max_normal_force) - 1e-9


@pytest.fixture(scope="module")
def gripper_driver(ctx):
    from regrasp_control.gripper_driver_node import GripperDriverNode

    node = _build(ctx, GripperDriverNode)
    node.command_pub, node.status_pub = Capture(), Capture()
    yield node
    node.destroy_node()


@PROPS
@given(st.lists(any_float, min_size=1, max_size=10))
def test_gripper_driver_on_any_force_command(gripper_driver, forces):
    from regrasp_interfaces.msg import NormalForceCommand

    d = gripper_driver
    limit = d.hold.drive.force_limit  # the jaws' efforts, N: the torque limit as a pad force
    for f in forces:
        d.on_command(NormalForceCommand(normal_force=f))
    d.on_hold_timer()
    for m in d.command_pub.msgs:
        assert len(m.data) == 2 and all(finite(v) and 0.0 <= v <= limit + 1e-9 for v in m.data)
    d.command_pub.msgs.clear()


@pytest.fixture(scope="module", params=[False, True], ids=["plain", "pinhole"])
def tracker(ctx, request):
    from regrasp_perception.tracker_node import TrackerNode

    # the pinhole model reads camera_info's K: any K must leave it without a view or a sound one
    node = _build(ctx, TrackerNode, **{"tracker.perspective": request.param})
    node.state_pub = Capture()
    yield node
    node.destroy_node()


ENCODINGS = ["rgb8", "bgr8", "rgba8", "bgra8", "mono8", "16UC1", "yuv422", "", "RGB8", "rgb8\x00"]


@st.composite
def images(draw):
    from sensor_msgs.msg import Image

    w = draw(st.integers(min_value=0, max_value=400))
    h = draw(st.integers(min_value=0, max_value=300))
    enc = draw(st.sampled_from(ENCODINGS))
    channels = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4}.get(enc, 1)
    step = draw(st.one_of(st.just(w * channels), st.integers(min_value=0, max_value=2000)))
    size = draw(st.one_of(st.just(step * h), st.integers(min_value=0, max_value=5000)))
    size = min(size, 400 * 300 * 4)
    img = Image(width=w, height=h, encoding=enc, step=step, is_bigendian=draw(st.integers(0, 1)))
    img.data = bytes(size)
    _stamp(img, draw(st.integers(min_value=0, max_value=10**6)), draw(nanosec))
    return img


@st.composite
def camera_infos(draw):
    from sensor_msgs.msg import CameraInfo

    info = CameraInfo(
        width=draw(st.integers(min_value=0, max_value=5000)),
        height=draw(st.integers(min_value=0, max_value=5000)),
        distortion_model=draw(st.sampled_from(["plumb_bob", "", "equidistant", "??"])),
    )
    info.k = [draw(any_float) for _ in range(9)]
    return info


@PROPS
@given(st.lists(st.one_of(images(), camera_infos()), min_size=1, max_size=6))
def test_tracker_on_any_image_and_camera_info(tracker, msgs):
    from sensor_msgs.msg import CameraInfo

    out = tracker.state_pub.msgs
    out.clear()
    images_in = 0
    for m in msgs:
        if isinstance(m, CameraInfo):
            tracker.on_camera_info(m)
        else:
            tracker.on_image(m)
            images_in += 1
    assert len(out) == images_in  # one state per image, valid or not: never silence
    for s in out:
        assert not s.valid or finite(s.y, s.y_dot)
    view = tracker.tracker.view
    assert view is None or finite(view.fx, view.fy, view.cx, view.cy) and min(view.fx, view.fy) > 0
    tracker.camera_info = None  # the next example starts without a camera size
    tracker.image_size = None
    tracker.tracker.view = None


def test_tracker_refuses_an_image_of_another_size(tracker):
    from sensor_msgs.msg import CameraInfo, Image

    tracker.state_pub.msgs.clear()
    tracker.on_camera_info(CameraInfo(width=320, height=240))
    tracker.on_image(Image(width=64, height=48, encoding="rgb8", step=192, data=bytes(192 * 48)))
    (s,) = tracker.state_pub.msgs
    assert not s.valid and "64x48" in s.reason and "320x240" in s.reason
    tracker.camera_info = None
    tracker.image_size = None


@pytest.fixture(scope="module")
def arm_controller(ctx):
    from regrasp_control.arm_controller_node import ArmControllerNode

    node = _build(ctx, ArmControllerNode, arm="planar3")
    node.state_pub, node.cmd_pub, node.diag_pub = Capture(), Capture(), Capture()
    yield node
    node.destroy_node()


JOINTS = ["shoulder_joint", "elbow_joint", "wrist_pitch_joint", "jaw_left_joint", "bogus"]


@st.composite
def joint_states(draw):
    from sensor_msgs.msg import JointState

    names = draw(st.lists(st.sampled_from(JOINTS), max_size=5))
    n = len(names)
    js = JointState(name=names)
    js.position = draw(st.lists(any_float, min_size=0, max_size=n + 1))
    js.velocity = draw(st.lists(any_float, min_size=0, max_size=n + 1))
    return _stamp(js, draw(st.integers(min_value=0, max_value=10**6)), draw(nanosec))


@st.composite
def accels(draw):
    from geometry_msgs.msg import AccelStamped

    a = AccelStamped()
    a.accel.linear.z = draw(any_float)
    return _stamp(a, draw(st.integers(min_value=0, max_value=10**6)), draw(nanosec))


@PROPS
@given(st.lists(st.one_of(joint_states(), accels()), max_size=10))
def test_arm_controller_on_any_joint_state_and_accel_command(arm_controller, msgs):
    from geometry_msgs.msg import AccelStamped

    for m in msgs:
        if isinstance(m, AccelStamped):
            arm_controller.on_accel(m)
        else:
            arm_controller.on_joint_states(m)
    for c in arm_controller.cmd_pub.msgs:
        assert all(math.isfinite(v) for v in c.data)
    for g in arm_controller.state_pub.msgs:
        assert not g.valid or finite(g.height, g.velocity)
    arm_controller.cmd_pub.msgs.clear()
    arm_controller.state_pub.msgs.clear()


@pytest.fixture(scope="module")
def sim(ctx):
    from regrasp_sim.sim_node import SimNode

    node = _build(ctx, SimNode)  # never spun: its timers do not run
    yield node
    node.close()
    node.destroy_node()


@PROPS
@given(
    st.lists(
        st.tuples(st.booleans(), st.lists(any_float, max_size=5)),
        min_size=1,
        max_size=6,
    )
)
def test_sim_on_any_arm_and_jaw_command(sim, cmds):
    import numpy as np
    from std_msgs.msg import Float64MultiArray

    for arm, data in cmds:
        msg = Float64MultiArray(data=data)
        (sim._on_arm if arm else sim._on_gripper)(msg)
    assert np.all(np.isfinite(sim.scene._arm_cmd)) and np.all(np.isfinite(sim.scene._jaw_tau))
    assert np.all(np.abs(sim.scene._jaw_tau) <= sim.jaws.torque_limit)


@PROPS
@given(
    st.lists(
        st.lists(st.one_of(any_float, st.integers(), st.text(max_size=2)), max_size=3), max_size=6
    )
)
def test_dynamixel_core_on_any_jaw_command(cmds):
    from regrasp_common.sections.hardware import Hardware
    from regrasp_hardware.dynamixel.gripper import (
        CommandError,
        DriverState,
        GripperDriverCore,
        GripperSettings,
    )

    core = GripperDriverCore(GripperSettings.from_section(Hardware(safe_force=9.0)))
    core.state = DriverState.RUNNING  # no bus: set_efforts / set_command only
    for k, c in enumerate(cmds):
        try:  # the topic's efforts (N), and torques (N m) straight to the core
            (core.set_efforts if k % 2 == 0 else core.set_command)(c, now=0.0)
        except CommandError:
            pass
        assert len(core.command) == 2 and all(math.isfinite(t) for t in core.command)
        for jaw, t in enumerate(core.hold_command()):
            assert math.isfinite(t) and (t <= 0.0 or t >= core.s.safe_torque)
            units, _ = core.goal_current_units(t, jaw)
            assert abs(units) <= core.s.current_limit_units
