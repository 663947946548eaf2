"""Real-time factor of the simulator (ROS-free scene): physics alone, and with the camera at 200 Hz.

Runs the paper's scene (planar arm, 0.4 m bar clamped, arm holding, 1 ms physics step and control
period) for a stretch of sim time in one process on one core and prints sim time / wall time.
With the camera, the scene renders the strip of columns that can show the bar and the pads; the
same run with whole frames rendered (`_whole`) is the baseline, and the ratio is printed.
The last line is a JSON object: rtf_physics, rtf_camera_320x240, rtf_camera_640x480 and their
`_whole` baselines.

    .venv/bin/python benchmarks/sim_rtf.py [--seconds 2.0] [--arm planar3]
"""

from __future__ import annotations

import argparse
import json
import time

from regrasp_common.config import Bar, Camera, Friction, Sim
from regrasp_sim.scene import Scene

BAR = Bar(length=0.4, mass=0.156, radius=0.01)
FRICTION = Friction(mu=0.85, nu=0.8, epsilon=0.005)


def rtf(seconds: float, arm: str, camera: Camera, whole: bool = False) -> float:
    sim = Sim(arm=arm)
    scene = Scene(BAR, FRICTION, sim, camera)
    try:
        scene.reset(0.1)
        every = int(round(1.0 / camera.rate / sim.control_period))
        periods = int(round(seconds / sim.control_period))
        n_joints = len(scene.arm_joints)
        start = time.perf_counter()
        for k in range(periods):
            scene.set_arm_command([0.0] * n_joints)
            scene.set_jaw_torques([0.3, 0.3])
            scene.step_period()
            scene.joint_state()
            scene.ground_truth()
            if camera.enabled and k % every == 0:
                scene.render(columns=(0, camera.width) if whole else None)
        wall = time.perf_counter() - start
        return periods * sim.control_period / wall
    finally:
        scene.close()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="sim time per case, s")
    ap.add_argument("--arm", default="planar3", choices=["planar3", "iiwa"])
    a = ap.parse_args()
    out = {"rtf_physics": rtf(a.seconds, a.arm, Camera(enabled=False))}
    for w, h in ((320, 240), (640, 480)):
        cam = Camera(width=w, height=h, rate=200.0)
        out[f"rtf_camera_{w}x{h}"] = rtf(a.seconds, a.arm, cam)
        out[f"rtf_camera_{w}x{h}_whole"] = rtf(a.seconds, a.arm, cam, whole=True)
    for k, v in out.items():
        print(f"{k:28s} {v:8.2f} x real time ({a.arm}, {a.seconds} s of sim time)")
    for w, h in ((320, 240), (640, 480)):
        ratio = out[f"rtf_camera_{w}x{h}"] / out[f"rtf_camera_{w}x{h}_whole"]
        print(f"strip against whole frames at {w}x{h}: {ratio:.2f} x faster")
    print(json.dumps({k: round(v, 3) for k, v in out.items()}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
