"""`make colcon-check`: the robot model as installed, from the install space alone.

    python -I -S install_space_python.py INSTALL VENV SOURCES run check_installed_model.py \
        INSTALL CONFIG

Run by tools/install_space_python.py (so regrasp_description is the installed module). For each
arm: the installed URDF the simulator loads (share/regrasp_description/urdf/<arm>_gripper.urdf) is
the installed xacro file expanded; every package:// URI of the ROS model names an installed file;
and what the installed robot_state node publishes on /robot_description (latched) equals the
installed xacro file expanded with the camera distance of CONFIG. Exit 1 naming what differs.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path


def main() -> int:
    install, config = Path(sys.argv[1]), Path(sys.argv[2])
    share = install / "share" / "regrasp_description"
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from std_msgs.msg import String

    from regrasp_common import topics
    from regrasp_common.config import load_config
    from regrasp_description import ARMS, urdf_gen
    from regrasp_description.robot_state_node import LATCHED, RobotStateNode

    problems = []
    for arm in ARMS:
        installed = share / "urdf" / f"{arm}_gripper.urdf"
        if urdf_gen.build_urdf(arm, urdf_dir=share / "urdf") != installed.read_text():
            problems.append(f"{installed} is not the installed xacro file expanded")
        model = urdf_gen.robot_description(arm, 0.75, urdf_dir=share / "urdf")
        for uri in re.findall(r'filename="(package://[^"]+)"', model):
            pkg, _, rel = uri[len("package://") :].partition("/")
            if not (install / "share" / pkg / rel).is_file():
                problems.append(f"{arm}: {uri} is not installed")
    cfg = load_config(config)
    distance = urdf_gen.camera_distance(
        cfg.bar.length, cfg.bar.radius, cfg.camera.fov, cfg.camera.framing_margin
    )
    rclpy.init()
    try:
        for arm in ARMS:
            node = RobotStateNode(
                parameter_overrides=[Parameter("arm", value=arm)]
                + [
                    Parameter(f"{s}.{k}", value=v)
                    for s in ("bar", "camera")
                    for k, v in vars(getattr(cfg, s)).items()
                    if v is not None and not isinstance(v, (tuple, dict))
                ]
            )
            probe = rclpy.create_node("model_probe")
            got: list[str] = []
            probe.create_subscription(
                String, topics.ROBOT_DESCRIPTION, lambda m, got=got: got.append(m.data), LATCHED
            )
            ex = SingleThreadedExecutor()
            ex.add_node(node)
            ex.add_node(probe)
            for _ in range(500):
                ex.spin_once(timeout_sec=0.02)
                if got:
                    break
            want = urdf_gen.robot_description(arm, distance, urdf_dir=share / "urdf")
            if not got:
                problems.append(f"{arm}: no /robot_description from the installed robot_state node")
            elif got[0] != want:
                problems.append(f"{arm}: /robot_description is not the installed xacro expanded")
            ex.shutdown()
            node.destroy_node()
            probe.destroy_node()
    finally:
        rclpy.shutdown()
    for p in problems:
        print(f"colcon-check: FAIL model: {p}", file=sys.stderr)
    if not problems:
        print(
            "colcon-check: ok   the installed URDFs are the installed xacro files expanded, every "
            "package:// mesh is installed, /robot_description is the installed xacro expanded"
        )
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
