"""A synthetic but realistic regrasp run written straight into a bag (no ROS graph)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from regrasp_bringup.bags import BagWriter, regrasp_typestore
from regrasp_common import topics

DT = 0.005  # control period, s
T0 = 100.0  # stamp of the first message, s
Y0, Y_GOAL, Y_END = 0.10, 0.25, 0.2512
# (phase, name, start s, end s) relative to T0
PHASES = [
    (0, "IDLE", 0.0, 0.2),
    (1, "IMPULSE", 0.2, 0.3),
    (2, "ENERGY_PUMPING", 0.3, 0.6),
    (3, "RELEASE_BRAKE", 0.6, 0.7),
    (4, "FREE_FLIGHT", 0.7, 0.8),
    (5, "CATCH", 0.8, 0.85),
    (6, "SLIDE", 0.85, 1.3),
    (7, "HOLD", 1.3, 1.5),
    (8, "DONE", 1.5, 1.6),
]
F_MAX = 14.5  # peak commanded normal force, N
TRACK_LATENCY = 0.01
# Timing carried in the messages: every STEP_GAP_EVERY-th control step comes 2 periods late
# (2 missed periods), every STALE_EVERY-th one used a stale object state; the graph's latency
# from image arrival to the force command alternates 2 and 3 ms; images arrive RECEIVE_DELAY after
# their exposure.
STEP_GAP_EVERY = 100
STALE_EVERY = 50
RECEIVE_DELAY = 0.0004


def phase_at(t: float):
    for p in PHASES:
        if p[2] <= t < p[3]:
            return p
    return PHASES[-1]


def y_true(t: float) -> float:
    """The bar goes from Y0 up through the toss and slides to Y_END (smooth, monotone)."""
    s = np.clip((t - 0.2) / 1.1, 0.0, 1.0)
    return Y0 + (Y_END - Y0) * (3 * s**2 - 2 * s**3)


def write_run_bag(
    path: Path,
    *,
    ground_truth: bool = True,
    drop_at: float | None = None,
    storage: str = "mcap",
    abort_reason: str | None = None,
    images: tuple[tuple[int, int], ...] = (),
    flush_every: int = 0,
) -> dict:
    """The run's bag; `images`: camera frames (rgb8) of these (width, height) sizes in turn, one
    every 10 control periods (a demo's bag has a frame strip drawn from them). flush_every: a chunk
    closed every so many messages, as the recorder's flushes do (0: rosbags' own chunking)."""
    ts = regrasp_typestore()
    T = ts.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    Vec, Pose = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Pose"]
    Point, Quat = T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/Quaternion"]
    rng = np.random.default_rng(7)
    forces = []

    def hdr(t):
        ns = int(round((T0 + t) * 1e9))
        return Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="world")

    def tm(t):
        ns = int(round((T0 + t) * 1e9))
        return Time(sec=ns // 10**9, nanosec=ns % 10**9)

    with BagWriter(path, storage) as w:
        names = {
            topics.resolve(topics.SUPERVISOR_STATUS): "regrasp_interfaces/msg/SupervisorStatus",
            topics.resolve(topics.OBJECT_STATE): "regrasp_interfaces/msg/ObjectState",
            topics.resolve(topics.GRIPPER_ACCEL_CMD): "geometry_msgs/msg/AccelStamped",
            topics.resolve(topics.NORMAL_FORCE_CMD): "regrasp_interfaces/msg/NormalForceCommand",
            topics.resolve(
                topics.GRIPPER_DRIVER_STATUS
            ): "regrasp_interfaces/msg/GripperDriverStatus",
            topics.resolve(topics.JOINT_STATES): "sensor_msgs/msg/JointState",
        }
        if ground_truth:
            names[topics.resolve(topics.GROUND_TRUTH)] = "regrasp_interfaces/msg/BarGroundTruth"
        if images:
            names[topics.resolve(topics.CAMERA_IMAGE)] = "sensor_msgs/msg/Image"
        for t_, ty in names.items():
            w.add_topic(t_, ty)

        written = [0]

        def put(topic, t, msg):
            w.write(topic, int(round((T0 + t) * 1e9)), ts.serialize_cdr(msg, msg.__msgtype__))
            written[0] += 1
            if flush_every and written[0] % flush_every == 0:
                w.flush()

        n = int(round(PHASES[-1][3] / DT))
        for k in range(n):
            t = k * DT
            phase, name, *_ = phase_at(t)
            reason = "entered " + name.lower()
            if abort_reason and t >= 1.0:
                phase, name, reason = 9, "ABORT", abort_reason
            y = y_true(t)
            f = F_MAX * np.sin(np.pi * (t - 0.85) / 0.45) if name == "SLIDE" else 2.0
            forces.append(f)
            energy = 0.02 + 0.3 * min(1.0, max(0.0, (t - 0.2) / 0.4))
            accel = 9.0 * np.sin(2 * np.pi * t / 0.1) if name == "ENERGY_PUMPING" else 0.0
            put(
                topics.resolve(topics.SUPERVISOR_STATUS),
                t,
                T["regrasp_interfaces/msg/SupervisorStatus"](
                    header=hdr(t),
                    phase=phase,
                    phase_name=name,
                    energy=energy,
                    goal_energy=0.32,
                    y=y,
                    y_dot=0.0,
                    y_goal=Y_GOAL,
                    gripper_height=0.5,
                    gripper_velocity=0.0,
                    accel_cmd=accel,
                    friction_force_cmd=0.0,
                    normal_force_cmd=f,
                    clipped=False,
                    reason=reason,
                    toss=1 if t >= 0.2 else 0,
                    nu_over_m=float("nan"),
                    nu_over_m_sigma=float("nan"),
                    mu_over_m=float("nan"),
                    mu_over_m_sigma=float("nan"),
                    step_time=tm(DT * (k + 2 * (k // STEP_GAP_EVERY))),
                    object_age=TRACK_LATENCY,
                    object_stale=k % STALE_EVERY == 0,
                ),
            )
            put(
                topics.resolve(topics.GRIPPER_ACCEL_CMD),
                t,
                T["geometry_msgs/msg/AccelStamped"](
                    header=hdr(t),
                    accel=T["geometry_msgs/msg/Accel"](
                        linear=Vec(x=0.0, y=0.0, z=accel), angular=Vec(x=0.0, y=0.0, z=0.0)
                    ),
                ),
            )
            put(
                topics.resolve(topics.NORMAL_FORCE_CMD),
                t,
                T["regrasp_interfaces/msg/NormalForceCommand"](
                    header=hdr(t),
                    normal_force=f,
                    exposure=tm(t - TRACK_LATENCY),
                    image_received=tm(t - TRACK_LATENCY + RECEIVE_DELAY),
                    published=tm(t - TRACK_LATENCY + RECEIVE_DELAY + 0.002 + 0.001 * (k % 2)),
                ),
            )
            put(
                topics.resolve(topics.GRIPPER_DRIVER_STATUS),
                t,
                T["regrasp_interfaces/msg/GripperDriverStatus"](
                    header=hdr(t),
                    commanded_force=f,
                    applied_force=min(f, 12.0),
                    jaw_torque=np.array([0.1, 0.1]),
                    saturated=f > 12.0,
                    holding_on_silence=False,
                ),
            )
            put(
                topics.resolve(topics.JOINT_STATES),
                t,
                T["sensor_msgs/msg/JointState"](
                    header=hdr(t),
                    name=["j1"],
                    position=np.array([0.0]),
                    velocity=np.array([0.0]),
                    effort=np.array([0.0]),
                ),
            )
            if ground_truth:
                in_jaws = drop_at is None or t < drop_at
                put(
                    topics.resolve(topics.GROUND_TRUTH),
                    t,
                    T["regrasp_interfaces/msg/BarGroundTruth"](
                        header=hdr(t),
                        y=y,
                        y_dot=0.0,
                        gripper_height=0.5,
                        gripper_velocity=0.0,
                        bar_pose=Pose(
                            position=Point(x=0.0, y=0.0, z=0.0),
                            orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0),
                        ),
                        in_jaws=in_jaws,
                    ),
                )
            if images and k % 10 == 0:
                w_px, h_px = images[(k // 10) % len(images)]
                put(
                    topics.resolve(topics.CAMERA_IMAGE),
                    t,
                    T["sensor_msgs/msg/Image"](
                        header=hdr(t),
                        height=h_px,
                        width=w_px,
                        encoding="rgb8",
                        is_bigendian=0,
                        step=3 * w_px,
                        data=rng.integers(0, 255, 3 * w_px * h_px, dtype=np.uint8),
                    ),
                )
            if k % 1 == 0:  # camera at the control rate here; stamp = image time (latency)
                ti = t - TRACK_LATENCY
                if ti >= 0:
                    put(
                        topics.resolve(topics.OBJECT_STATE),
                        t,
                        T["regrasp_interfaces/msg/ObjectState"](
                            header=hdr(ti),
                            y=y_true(ti) + rng.normal(0, 2e-4),
                            y_dot=0.0,
                            valid=True,
                            reason="",
                            received=tm(ti + RECEIVE_DELAY),
                        ),
                    )
    return {"n": n, "f_max": float(np.max(forces))}
