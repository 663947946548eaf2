"""Camera source: calibration files, frames from a video file made here, and the node feeding the
tracker (frames drawn by the perception package's synthetic scene, written as an MJPG .avi)."""

import math
import time

import cv2
import numpy as np
import pytest

from regrasp_hardware.camera.calibration import CameraCalibration, CameraCalibrationError
from regrasp_hardware.camera.source import CameraSourceError, FrameSource

CALIBRATION = """\
image_width: 320
image_height: 240
camera_name: eye_in_hand
camera_matrix: {rows: 3, cols: 3, data: [300.0, 0.0, 159.5, 0.0, 301.0, 119.5, 0.0, 0.0, 1.0]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [-0.1, 0.01, 0.0, 0.0, 0.0]}
rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
projection_matrix: {rows: 3, cols: 4, data: [300.0, 0, 159.5, 0, 0, 301.0, 119.5, 0, 0, 0, 1, 0]}
"""


def write_video(path, frames_rgb, fps=30.0):
    h, w = frames_rgb[0].shape[:2]
    vw = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (w, h))
    assert vw.isOpened()
    for f in frames_rgb:
        vw.write(cv2.cvtColor(f, cv2.COLOR_RGB2BGR))
    vw.release()
    return str(path)


def test_calibration_file_is_read(tmp_path):
    p = tmp_path / "cam.yaml"
    p.write_text(CALIBRATION)
    cal = CameraCalibration.load(p)
    assert (cal.width, cal.height) == (320, 240) and cal.k[0] == 300.0 and cal.k[4] == 301.0
    assert cal.d[0] == -0.1 and len(cal.p) == 12 and cal.calibrated


def test_bad_calibration_files_are_named(tmp_path):
    with pytest.raises(CameraCalibrationError, match="does not exist"):
        CameraCalibration.load(tmp_path / "none.yaml")
    p = tmp_path / "bad.yaml"
    p.write_text(
        CALIBRATION.replace(
            "data: [300.0, 0.0, 159.5, 0.0, 301.0, 119.5, 0.0, 0.0, 1.0]", "data: [300.0, 0.0]"
        )
    )
    with pytest.raises(CameraCalibrationError, match="camera_matrix"):
        CameraCalibration.load(p)
    p.write_text(CALIBRATION.replace("image_width: 320", "image_width: -3"))
    with pytest.raises(CameraCalibrationError, match="image_width"):
        CameraCalibration.load(p)


def test_default_intrinsics_are_a_centred_pinhole():
    cal = CameraCalibration.default(320, 240)
    assert cal.k[2] == pytest.approx(159.5) and cal.k[5] == pytest.approx(119.5)
    assert cal.k[0] == pytest.approx(160.0 / math.tan(math.radians(30.0))) and not cal.calibrated


def test_frames_come_from_a_file_in_order_and_end(tmp_path):
    frames = [np.full((48, 64, 3), (10 * k, 0, 255 - 10 * k), np.uint8) for k in range(6)]
    src = FrameSource(write_video(tmp_path / "v.avi", frames))
    got = []
    while src.grab():
        got.append(src.retrieve())
    assert len(got) == 6 and src.ended and got[0].shape == (48, 64, 3)
    # rgb order survives (MJPG is lossy, so a tolerance)
    assert np.abs(got[3].astype(int).mean(axis=(0, 1)) - (30, 0, 225)).max() < 8


def test_a_file_can_loop_and_be_resized(tmp_path):
    frames = [np.zeros((48, 64, 3), np.uint8) for _ in range(3)]
    src = FrameSource(write_video(tmp_path / "v.avi", frames), width=32, height=24, loop=True)
    n = 0
    for _ in range(7):
        assert src.grab()
        assert src.retrieve().shape == (24, 32, 3)
        n += 1
    assert n == 7 and src.resized


def test_a_missing_source_is_named():
    with pytest.raises(CameraSourceError, match="nothing-here.avi"):
        FrameSource("/tmp/nothing-here.avi")


@pytest.mark.ros
def test_the_node_feeds_the_tracker_from_a_video_file(tmp_path, ros_context):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import CameraInfo, Image

    from regrasp_common import qos, topics
    from regrasp_hardware.camera_source_node import CameraSourceNode
    from regrasp_interfaces.msg import ObjectState
    from regrasp_perception.synthetic import SyntheticScene
    from regrasp_perception.tracker_node import TrackerNode

    L = 0.4
    base = SyntheticScene(angle=math.pi / 2 + 0.1)

    def scene_at(y):  # the bar's middle stays at the image centre, as in the perception tests
        jp = np.array([160.0, 120.0]) - base.scale * (y - L / 2) * base.axis
        return SyntheticScene(angle=base.angle, jaw_pixel=tuple(jp)).render(y)

    true_y = [0.10 + 0.002 * k for k in range(40)]  # the grasp slides 2 mm per frame
    video = write_video(tmp_path / "bar.avi", [scene_at(y) for y in true_y])
    cal = tmp_path / "cam.yaml"
    cal.write_text(CALIBRATION)

    camera = CameraSourceNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("hardware.camera_source", value=video),
            Parameter("camera.rate", value=100.0),
            Parameter("hardware.camera_frame_id", value="eye_in_hand"),
            Parameter("hardware.camera_calibration", value=str(cal)),
        ],
    )
    camera.timer.cancel()  # start the stream once the tracker is connected
    tracker = TrackerNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("bar.length", value=L),
            Parameter("bar.mass", value=0.156),
            Parameter("bar.radius", value=0.01),
            Parameter("tracker.marker_inset", value=0.01),
        ],
    )
    probe = Node("camera_probe", context=ros_context)
    images, infos, states = [], [], []
    probe.create_subscription(Image, topics.CAMERA_IMAGE, images.append, qos.SENSOR_DATA)
    probe.create_subscription(CameraInfo, topics.CAMERA_INFO, infos.append, qos.SENSOR_DATA)
    probe.create_subscription(ObjectState, topics.OBJECT_STATE, states.append, qos.CONTROL)
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (camera, tracker, probe):
        ex.add_node(n)
    try:
        end = time.monotonic() + 5.0
        while time.monotonic() < end and not (
            camera.image_pub.get_subscription_count() >= 2
            and probe.count_publishers(topics.OBJECT_STATE) > 0
        ):
            ex.spin_once(timeout_sec=0.01)
        camera.timer.reset()
        end = time.monotonic() + 10.0
        while time.monotonic() < end and len(states) < len(true_y):
            ex.spin_once(timeout_sec=0.01)
        assert camera.published == len(true_y) and len(images) == len(true_y)
        assert len(states) == len(true_y)
        img, info = images[0], infos[0]
        assert (img.encoding, img.width, img.height, img.header.frame_id) == (
            "rgb8",
            320,
            240,
            "eye_in_hand",
        )
        assert info.header.stamp == img.header.stamp and info.k[0] == 300.0
        stamps = [i.header.stamp.sec + 1e-9 * i.header.stamp.nanosec for i in images]
        assert all(b > a for a, b in zip(stamps[:-1], stamps[1:], strict=True))
        assert 0.5 / 100.0 < np.median(np.diff(stamps)) < 3.0 / 100.0  # taken at the 100 Hz ticks
        # each state carries its image's stamp and the y of that frame
        by_stamp = {(i.header.stamp.sec, i.header.stamp.nanosec): k for k, i in enumerate(images)}
        errors = []
        for s in states:
            k = by_stamp[(s.header.stamp.sec, s.header.stamp.nanosec)]
            if s.valid:
                errors.append(abs(s.y - true_y[k]))
        assert len(errors) >= len(true_y) // 2, (
            f"only {len(errors)} valid states: {states[-1].reason}"
        )
        print(
            f"tracker on MJPG video: {len(errors)} valid states, |y error| max "
            f"{max(errors) * 1e3:.2f} mm, median {np.median(errors) * 1e3:.2f} mm"
        )
        # MJPG artefacts cost the odd frame up to ~2.6 mm here (FFV1, lossless: max 0.7 mm)
        assert np.median(errors) < 0.001 and max(errors) < 0.004
    finally:
        ex.shutdown()
        camera.close()
        for n in (camera, tracker, probe):
            n.destroy_node()


@pytest.mark.ros
def test_the_node_takes_its_frame_rate_from_camera_rate_only(tmp_path, ros_context):
    """The camera source's frame rate is camera.rate, the rate the tracker and the controller are
    told (one camera fact); the earlier hardware.camera_fps is refused, naming camera.rate."""
    from rclpy.parameter import Parameter

    from regrasp_common.errors import ConfigError
    from regrasp_hardware.camera_source_node import CameraSourceNode

    video = write_video(tmp_path / "bar.avi", [np.zeros((48, 64, 3), np.uint8)] * 3)
    camera = CameraSourceNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("hardware.camera_source", value=video),
            Parameter("camera.rate", value=50.0),
        ],
    )
    try:
        assert camera.timer.timer_period_ns == 20_000_000
    finally:
        camera.destroy_node()
    with pytest.raises(ConfigError, match=r"hardware.camera_fps = 100.*set camera.rate only"):
        CameraSourceNode(
            context=ros_context,
            parameter_overrides=[
                Parameter("hardware.camera_source", value=video),
                Parameter("hardware.camera_fps", value=100.0),
            ],
        )
