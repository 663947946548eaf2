"""The robot model is reusable: xacro macros (PyPI's xacro) are the one source of the URDFs the
simulator and pinocchio load and of /robot_description; setup.py installs them with every mesh the
package:// URIs name; the gripper's ros2_control block for ROBOTIS's Dynamixel hardware interface
and its controllers file have the form those packages read. No ROS is started."""

from __future__ import annotations

import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from regrasp_description import ARMS, JAW_JOINTS, JawGeometry, urdf_path
from regrasp_description.urdf_gen import (
    DEFAULT_JAW,
    MESH_DIR,
    MESH_PACKAGE_URI,
    SIM_MESH_URI,
    URDF_DIR,
    build_urdf,
    robot_description,
    xacro_args,
    xacro_file,
)

REPO = Path(__file__).resolve().parents[2]
PACKAGE = REPO / "src" / "regrasp_description"
XACRO = Path(sys.executable).with_name("xacro")  # PyPI's xacro command, in the venv
CONTROLLERS = PACKAGE / "regrasp_description" / "config" / "gripper_controllers.yaml"

# The data names of the MX-106(2.0)'s control table as ROBOTIS's hardware interface reads them
# (its param/dxl_model/mx_106.model, github.com/ROBOTIS-GIT/dynamixel_hardware_interface 1.5.1):
# the gpio interfaces and parameters of the ros2_control block must be among them.
MX106_DATA_NAMES = {
    "Model Number", "Model Information", "Firmware Version", "ID", "Baud Rate",
    "Return Delay Time", "Drive Mode", "Operating Mode", "Secondary(Shadow) ID", "Protocol Type",
    "Homing Offset", "Moving Threshold", "Temperature Limit", "Max Voltage Limit",
    "Min Voltage Limit", "PWM Limit", "Current Limit", "Acceleration Limit", "Velocity Limit",
    "Max Position Limit", "Min Position Limit", "Shutdown", "Torque Enable", "LED",
    "Status Return Level", "Registered Instruction", "Hardware Error Status", "Velocity I Gain",
    "Velocity P Gain", "Position D Gain", "Position I Gain", "Position P Gain",
    "Feedforward 2nd Gain", "Feedforward 1st Gain", "BUS Watchdog", "Goal PWM", "Goal Current",
    "Goal Velocity", "Profile Acceleration", "Profile Velocity", "Goal Position",
    "Realtime Tick", "Moving", "Moving Status", "Present PWM", "Present Current",
    "Present Velocity", "Present Position",
}  # fmt: skip
# The hardware interface's joint interfaces (hardware_interface's HW_IF_*), and the
# hardware parameters it refuses to start without.
JOINT_INTERFACES = {"position", "velocity", "acceleration", "effort"}
REQUIRED_HW_PARAMS = {
    "number_of_joints",
    "number_of_transmissions",
    "port_name",
    "baud_rate",
    "dynamixel_model_folder",
}
CURRENT_UNIT_A = 0.00336  # MX-106(2.0) Goal/Present Current: 3.36 mA per unit


def xacro_cli(arm: str, **args) -> str:
    cmd = [str(XACRO), str(xacro_file(arm)), *(f"{k}:={v}" for k, v in args.items())]
    return subprocess.run(cmd, check=True, capture_output=True, text=True, timeout=120).stdout


def canonical(text: str) -> str:
    """The document without comments and whitespace between elements, attributes sorted."""

    def walk(el: ET.Element) -> str:
        attrs = " ".join(f'{k}="{v}"' for k, v in sorted(el.attrib.items()))
        inner = "".join(walk(c) for c in el if isinstance(c.tag, str))
        body = (el.text or "").strip()
        return f"<{el.tag} {attrs}>{body}{inner}</{el.tag}>"

    return walk(ET.fromstring(text.encode()))


@pytest.mark.parametrize("arm", ARMS)
def test_xacro_expands_to_the_urdf_the_simulator_and_pinocchio_load(arm):
    """PyPI's xacro command, on the package's xacro file, gives the committed URDF that
    urdf_path (the simulator, the arm controller's pinocchio model) returns."""
    loaded = urdf_path(arm)
    assert loaded == URDF_DIR / f"{arm}_gripper.urdf"
    assert canonical(loaded.read_text()) == canonical(xacro_cli(arm, mesh_uri=SIM_MESH_URI))


@pytest.mark.parametrize("arm", ARMS)
def test_robot_description_is_the_xacro_expansion_with_the_camera(arm):
    got = robot_description(arm, camera_distance=0.75)
    want = xacro_cli(arm, camera_distance=0.75, mesh_uri=MESH_PACKAGE_URI)
    assert canonical(got) == canonical(want)
    links = {el.get("name") for el in ET.fromstring(got).iter("link")}
    assert {"camera_link", "camera_optical_frame", "gripper_contact"} <= links
    # the simulator's file has no camera frames (a massless link weighs 1 kg in PyBullet)
    assert "camera_link" not in urdf_path(arm).read_text()


def test_the_xacro_defaults_are_the_default_gripper_and_a_geometry_reaches_the_urdf():
    for arm in ARMS:
        plain = xacro_cli(arm, mesh_uri=SIM_MESH_URI)
        assert canonical(plain) == canonical(xacro_cli(arm, **xacro_args(DEFAULT_JAW)))
    wide = ET.fromstring(build_urdf("planar3", JawGeometry(open_half_width=0.04)))
    (jaw,) = [j for j in wide.iter("joint") if j.get("name") == JAW_JOINTS[0]]
    assert jaw.get("type") == "prismatic" and float(jaw.find("limit").get("upper")) == 0.04


def _setup_data_files(monkeypatch) -> dict[str, list[str]]:
    """setup.py's data_files as colcon gets them: the file run in its folder, setup() caught."""
    import runpy
    import types

    got: dict = {}
    stub = types.ModuleType("setuptools")
    stub.setup = lambda **kw: got.update(kw)
    stub.find_packages = lambda *a, **k: []
    monkeypatch.setitem(sys.modules, "setuptools", stub)
    monkeypatch.chdir(PACKAGE)
    runpy.run_path(str(PACKAGE / "setup.py"))
    return {dest: list(files) for dest, files in got["data_files"]}


def test_setup_installs_every_xacro_urdf_mesh_and_the_controllers_file(monkeypatch):
    data = _setup_data_files(monkeypatch)
    share = "share/regrasp_description"
    want = {
        f"{share}/urdf": URDF_DIR,
        f"{share}/meshes/iiwa": MESH_DIR / "iiwa",
        f"{share}/config": CONTROLLERS.parent,
    }
    for dest, folder in want.items():
        files = {Path(f).name for f in data[dest]}
        assert files == {p.name for p in folder.iterdir() if p.is_file()}, dest
    # every mesh a package:// URI names is installed where the URI points
    for arm in ARMS:
        for uri in re.findall(r'filename="(package://[^"]+)"', robot_description(arm, 0.75)):
            rel = uri[len("package://regrasp_description/") :]
            dest, name = f"{share}/{Path(rel).parent}", Path(rel).name
            assert name in {Path(f).name for f in data.get(dest, [])}, uri


def _ros2_control(**args) -> tuple[ET.Element, ET.Element]:
    urdf = ET.fromstring(xacro_cli("planar3", ros2_control="true", **args))
    (block,) = urdf.findall("ros2_control")
    return urdf, block


def test_the_ros2_control_block_has_the_form_of_robotis_dynamixel_hardware_interface():
    urdf, block = _ros2_control()
    assert block.get("type") == "system" and block.get("name")
    hw = block.find("hardware")
    assert hw.findtext("plugin") == "dynamixel_hardware_interface/DynamixelHardware"
    params = {p.get("name"): (p.text or "").strip() for p in hw.findall("param")}
    assert REQUIRED_HW_PARAMS <= set(params), REQUIRED_HW_PARAMS - set(params)
    joints, gpios = block.findall("joint"), block.findall("gpio")
    assert int(params["number_of_joints"]) == len(joints) == 2
    assert int(params["number_of_transmissions"]) == len(gpios) == 2
    assert params["dynamixel_model_folder"].startswith("/")  # under the package's share folder
    # the joints: the URDF's prismatic jaws, commanded and read by effort
    types = {j.get("name"): j.get("type") for j in urdf.findall("joint")}
    assert [j.get("name") for j in joints] == list(JAW_JOINTS)
    for j in joints:
        assert types[j.get("name")] == "prismatic"
        cmd = [c.get("name") for c in j.findall("command_interface")]
        state = [s.get("name") for s in j.findall("state_interface")]
        assert cmd == ["effort"] and set(state) <= JOINT_INTERFACES
    # the servos: dxl gpios with distinct ids, interfaces and registers of the MX-106 table
    ids = []
    for g in gpios:
        gp = {p.get("name"): (p.text or "").strip() for p in g.findall("param")}
        assert gp["type"] == "dxl"
        ids.append(int(gp["ID"]))
        names = [c.get("name") for c in g.findall("command_interface")]
        names += [s.get("name") for s in g.findall("state_interface")]
        assert names and set(names) <= MX106_DATA_NAMES, set(names) - MX106_DATA_NAMES
        assert "Goal Current" in names and "Present Current" in names
        assert set(gp) - {"type", "ID"} <= MX106_DATA_NAMES
        assert gp["Operating Mode"] == "0"  # current control
    assert len(set(ids)) == 2


def test_the_transmission_turns_newtons_at_a_jaw_into_goal_current_units_and_back():
    """A joint's effort is N on a prismatic joint: the matrix's entry is N -> Goal Current units
    (lever arm / (torque per ampere * 3.36 mA)), with the servos' direction signs of
    config/hardware_mx106.yaml, and the state matrix is its inverse."""
    import numpy as np

    from regrasp_common.config import load_config
    from regrasp_common.sections.hardware import (
        DEFAULT_CALIBRATION_CURRENT,
        DEFAULT_CALIBRATION_TORQUE,
    )

    cfg = load_config(REPO / "config" / "sim_paper.yaml")
    lever = cfg.jaws.lever_arm
    _, block = _ros2_control(lever_arm=lever)
    params = {p.get("name"): p.text for p in block.find("hardware").findall("param")}

    def matrix(name):
        return np.array([float(v) for v in params[name].split(",")]).reshape(2, 2)

    j2t, t2j = matrix("joint_to_transmission_matrix"), matrix("transmission_to_joint_matrix")
    kt = DEFAULT_CALIBRATION_TORQUE[-1] / DEFAULT_CALIBRATION_CURRENT[-1]
    units_per_n = lever / (kt * CURRENT_UNIT_A)
    assert j2t == pytest.approx(np.diag([units_per_n, -units_per_n]))
    assert t2j @ j2t == pytest.approx(np.eye(2))
    # 10 N at the left pad: 0.5 N m at the servo, about 0.38 A
    assert j2t[0, 0] * 10.0 * CURRENT_UNIT_A == pytest.approx(10.0 * lever / kt)


def test_the_controllers_file_drives_the_ros2_control_joints_on_gripper_controller_commands():
    from regrasp_common import topics

    doc = yaml.safe_load(CONTROLLERS.read_text())
    cm = doc["controller_manager"]["ros__parameters"]
    assert isinstance(cm["update_rate"], int) and cm["update_rate"] > 0
    types = {k: v["type"] for k, v in cm.items() if isinstance(v, dict)}
    assert types == {
        "joint_state_broadcaster": "joint_state_broadcaster/JointStateBroadcaster",
        "gripper_controller": "effort_controllers/JointGroupEffortController",
    }
    # forward_command_controller's topic: <controller>/commands, the one the graph publishes
    assert topics.GRIPPER_COMMANDS == "gripper_controller/commands"
    _, block = _ros2_control()
    effort_joints = [
        j.get("name")
        for j in block.findall("joint")
        if "effort" in [c.get("name") for c in j.findall("command_interface")]
    ]
    assert doc["gripper_controller"]["ros__parameters"]["joints"] == effort_joints
