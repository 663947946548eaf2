"""DynamixelGripperNode in-process against the emulated bus: topics, refusals, faults, reset, and a
whole regrasp's jaw commands (from the 1-D plant through the unchanged gripper torque driver)."""

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from regrasp_common import node_main, topics
from regrasp_common.qos import CONTROL
from regrasp_hardware.dynamixel import bus as dxl_bus
from regrasp_hardware.dynamixel import control_table as ct
from regrasp_hardware.emulator.pty_bus import EmulatedBus

pytestmark = pytest.mark.ros


def spin_until(executor, cond, timeout=5.0):
    return node_main.spin_until(executor, cond, timeout, step_s=0.005)


@pytest.fixture
def rig(ros_context):
    from regrasp_hardware.dynamixel_gripper_node import DynamixelGripperNode

    old = dxl_bus.dynamixel_sdk.port_handler.LATENCY_TIMER
    emu = EmulatedBus([1, 2]).start()
    node = DynamixelGripperNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("hardware.gripper_port", Parameter.Type.STRING, emu.port),
            Parameter("hardware.packet_latency", Parameter.Type.DOUBLE, 0.01),
            Parameter("hardware.cycle_on_command", Parameter.Type.BOOL, True),
            Parameter("hardware.cycle_rate", Parameter.Type.DOUBLE, 20.0),
            # The servos' bus watchdog runs on wall time: on a loaded test machine the 50 ms
            # keepalive can slip past the default 0.1 s. The watchdog itself is tested in
            # test_hw_driver.
            Parameter("hardware.bus_watchdog", Parameter.Type.DOUBLE, 0.5),
            Parameter(
                "hardware.joint_states_topic", Parameter.Type.STRING, "/hw_test/joint_states"
            ),
        ],
    )
    probe = __import__("rclpy").create_node("probe", context=ros_context)
    got = {"js": [], "diag": []}
    probe.create_subscription(JointState, "/hw_test/joint_states", got["js"].append, CONTROL)
    probe.create_subscription(DiagnosticArray, "/diagnostics", got["diag"].append, 10)
    cmd = probe.create_publisher(Float64MultiArray, topics.GRIPPER_COMMANDS, CONTROL)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    ex.add_node(probe)
    assert spin_until(ex, lambda: cmd.get_subscription_count() > 0)
    try:
        yield emu, node, probe, cmd, got, ex
    finally:
        ex.shutdown()
        node.close()
        node.destroy_node()
        probe.destroy_node()
        emu.stop()
        dxl_bus.dynamixel_sdk.port_handler.LATENCY_TIMER = old


def test_commands_reach_the_servos_and_jaw_states_come_back(rig):
    emu, node, probe, cmd, got, ex = rig
    # The command is the jaw joints' effort, N (issue #29): 22 N and 50 N on the pads at the
    # default 5 cm lever arm are 1.1 N m and 2.5 N m, the calibration's points at 1.0 A and 2.0 A
    # (taken as torques, the old unit, both would saturate the current limit).
    lever = node.jaws.lever_arm
    assert lever == 0.05
    cmd.publish(Float64MultiArray(data=[22.0, 50.0]))
    assert spin_until(ex, lambda: emu.servos[2].get("Goal Current") != 0)
    assert emu.servos[1].get("Goal Current") == round(1.0 / ct.CURRENT_UNIT_A)
    assert emu.servos[2].get("Goal Current") == -round(2.0 / ct.CURRENT_UNIT_A)
    # prismatic jaws: effort is the pad force, N, the unit of the command
    assert spin_until(ex, lambda: got["js"] and got["js"][-1].effort[1] > 40.0)
    js = got["js"][-1]
    assert list(js.name) == ["jaw_left_joint", "jaw_right_joint"]
    assert js.effort[0] == pytest.approx(22.0, abs=0.01 / lever)
    assert js.effort[1] == pytest.approx(50.0, abs=0.01 / lever)

    def running():  # commands keep coming (no hold on silence) until the 1 Hz report says OK
        cmd.publish(Float64MultiArray(data=[22.0, 50.0]))
        return got["diag"] and got["diag"][-1].status[0].level == DiagnosticStatus.OK

    assert spin_until(ex, running)


def test_a_malformed_command_is_refused_and_the_last_good_one_stands(rig):
    emu, node, probe, cmd, got, ex = rig
    cmd.publish(Float64MultiArray(data=[22.0, 22.0]))  # 1.1 N m at 5 cm: 1.0 A
    assert spin_until(ex, lambda: emu.servos[1].get("Goal Current") != 0)
    n = len(emu.writes(address=ct.GOAL_CURRENT.address, dxl_id=1))
    cmd.publish(Float64MultiArray(data=[5.0]))
    cmd.publish(Float64MultiArray(data=[float("nan"), 5.0]))
    spin_until(ex, lambda: False, timeout=0.1)
    good = round(1.0 / ct.CURRENT_UNIT_A).to_bytes(2, "little")
    later = [d for (_, _, _, d) in emu.writes(address=ct.GOAL_CURRENT.address, dxl_id=1)[n:]]
    assert all(d == good for d in later)  # only keepalive cycles, with the old value
    assert emu.servos[1].get("Goal Current") == round(1.0 / ct.CURRENT_UNIT_A)


def test_a_servo_fault_is_reported_and_reset_brings_it_back(rig):
    emu, node, probe, cmd, got, ex = rig
    cmd.publish(Float64MultiArray(data=[22.0, 22.0]))
    assert spin_until(ex, lambda: emu.servos[1].get("Goal Current") != 0)
    emu.inject_hardware_error(1, 0x04)  # overheating
    cmd.publish(Float64MultiArray(data=[24.0, 24.0]))
    assert spin_until(
        ex, lambda: got["diag"] and got["diag"][-1].status[0].level == DiagnosticStatus.ERROR
    )
    st = got["diag"][-1].status[0]
    assert st.name == topics.GRIPPER_HARDWARE_DIAGNOSTIC
    assert st.hardware_id == f"{emu.port} (Dynamixel ids 1,2)"  # the device: port and servos
    assert "overheating" in st.message and "servo 1" in st.message
    assert dict((kv.key, kv.value) for kv in st.values)["servo_1_hardware_error"] == "0x04"
    assert "safe state" in st.message and "f_min, which does not hold the bar" in st.message
    assert emu.servos[2].torque_enabled  # the healthy jaw keeps clamping
    client = probe.create_client(Trigger, "/dynamixel_gripper/reset")
    assert spin_until(ex, lambda: client.service_is_ready())
    future = client.call_async(Trigger.Request())
    assert spin_until(ex, future.done)
    assert future.result().success, future.result().message
    assert emu.servos[1].torque_enabled and emu.servos[1].hardware_error == 0
    cmd.publish(Float64MultiArray(data=[22.0, 22.0]))
    assert spin_until(ex, lambda: got["diag"][-1].status[0].level == DiagnosticStatus.OK)


@pytest.fixture
def regrasp_run():
    """The paper's hardware scenario (config/manipulator_h.yaml) on the 1-D plant."""
    import os

    from regrasp_bringup.model_runner import run_regrasp
    from regrasp_common.config import load_config

    run = run_regrasp(
        load_config(
            os.path.join(os.path.dirname(__file__), "..", "..", "config", "manipulator_h.yaml")
        )
    )
    assert run.success
    return run


@pytest.mark.slow
def test_a_full_regrasp_cycle_of_commands_reaches_the_bus(regrasp_run, rig, ros_context):
    """The paper's hardware scenario on the 1-D plant: every f_N the supervisor would send, through
    the unchanged gripper torque driver, arrives as the matching Goal Current on both servos."""
    from regrasp_common.sections.hardware import Hardware
    from regrasp_control.gripper_driver_node import GripperDriverNode
    from regrasp_hardware.dynamixel.calibration import CurrentTorqueCalibration
    from regrasp_interfaces.msg import NormalForceCommand

    emu, node, probe, cmd, got, ex = rig
    run = regrasp_run
    lever = 0.05
    driver = GripperDriverNode(
        context=ros_context,
        parameter_overrides=[Parameter("jaws.lever_arm", Parameter.Type.DOUBLE, lever)],
    )
    ex.add_node(driver)
    force_pub = probe.create_publisher(NormalForceCommand, topics.NORMAL_FORCE_CMD, CONTROL)
    assert spin_until(
        ex,
        lambda: (
            force_pub.get_subscription_count() > 0
            and driver.command_pub.get_subscription_count() > 0
        ),
    )
    hw = Hardware()
    cal = CurrentTorqueCalibration.from_table(hw.calibration_current, hw.calibration_torque)
    try:
        mismatches, sent = 0, 0

        def goal_currents():
            return emu.servos[1].get("Goal Current"), emu.servos[2].get("Goal Current")

        for k, f_n in enumerate(run.f_n):
            expected = round(cal.current_for_torque(f_n / 2 * lever) / ct.CURRENT_UNIT_A)
            force_pub.publish(NormalForceCommand(normal_force=float(f_n)))
            # The keepalive thread also writes (the previous command): wait for this command's
            # values, not for any write.
            if not spin_until(ex, lambda e=expected: goal_currents() == (e, -e), timeout=2.0):
                assert not node.core.fault, f"command {k} (f_N = {f_n} N): {node.core.fault}"
                mismatches += 1
            sent += 1
        assert sent == len(run.f_n) and mismatches == 0
        assert emu.crc_errors_received == 0 and node.core.comm_failures == 0
        # the catch clamp (9 N) and the slide's smallest force both went out as currents
        catch_units = round(cal.current_for_torque(9.0 / 2 * lever) / ct.CURRENT_UNIT_A)
        seen = {
            int.from_bytes(d, "little", signed=True)
            for (_, _, _, d) in emu.writes(address=102, dxl_id=1)
        }
        assert catch_units in seen and len(seen) > 20
    finally:
        ex.remove_node(driver)
        driver.destroy_node()


def test_a_port_that_cannot_be_opened_is_a_config_error_naming_it(ros_context):
    from regrasp_common.config import ConfigError
    from regrasp_hardware.dynamixel_gripper_node import DynamixelGripperNode

    with pytest.raises(ConfigError, match="/dev/no-such-port"):
        DynamixelGripperNode(
            context=ros_context,
            parameter_overrides=[
                Parameter("hardware.gripper_port", Parameter.Type.STRING, "/dev/no-such-port")
            ],
        )
