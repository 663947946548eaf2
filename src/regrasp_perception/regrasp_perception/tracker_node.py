"""Camera tracker node: images in, the bar's grasp state (y, y_dot) out as ObjectState.

Subscribes /camera/image_raw (+ /camera/camera_info) with sensor-data QoS and publishes
/regrasp/object_state with header.stamp = the image's stamp, so consumers see the latency.
The math is in the ROS-free modules markers, estimation and velocity; this file is plumbing.
"""

from __future__ import annotations

import math
import time
from array import array
from types import SimpleNamespace

from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image

from regrasp_common import qos, topics
from regrasp_common.config import ConfigError
from regrasp_common.diagnostics import OK, WARN, NodeDiagnostics, Status
from regrasp_common.node_main import run_node
from regrasp_common.params import declare_section
from regrasp_common.stamps import stamp_from_nanoseconds
from regrasp_description.urdf_gen import camera_distance
from regrasp_interfaces.msg import ObjectState
from regrasp_perception.annotate import annotate
from regrasp_perception.estimation import BarMarkerGeometry, BarTracker
from regrasp_perception.image import rgb_from_buffer
from regrasp_perception.markers import HsvRange, MarkerDetector
from regrasp_perception.perspective import PinholeView
from regrasp_perception.velocity import VelocityEstimator

# Malformed-image and camera-info warnings at most this often (a 200 Hz stream would flood).
LOG_THROTTLE_S = 2.0
# Larger images are refused before they are converted (a bad header must not cost seconds).
MAX_IMAGE_PIXELS = 4096 * 4096


def image_size_fault(width: int, height: int, expected: tuple[int, int] | None) -> str:
    """Why an image of width x height is refused ('' when it is not): larger than
    MAX_IMAGE_PIXELS, or not the size the stream was established with (`expected`: the camera
    info's, else the first image's). The scale of the tracker is learnt on one image size."""
    if width * height > MAX_IMAGE_PIXELS:
        return f"image size {width}x{height} exceeds {MAX_IMAGE_PIXELS} pixels"
    if expected is not None and (width, height) != expected:
        return f"image is {width}x{height}, the camera's images are {expected[0]}x{expected[1]}"
    return ""


def build_tracker(bar, tracker) -> BarTracker:
    """The ROS-free tracker from the `bar` and `tracker` config sections."""
    tracker.check(SimpleNamespace(bar=bar))
    try:
        detector = MarkerDetector(
            top=HsvRange(tuple(tracker.top_marker_hsv_lo), tuple(tracker.top_marker_hsv_hi)),
            bottom=HsvRange(
                tuple(tracker.bottom_marker_hsv_lo), tuple(tracker.bottom_marker_hsv_hi)
            ),
            jaw=HsvRange(tuple(tracker.jaw_marker_hsv_lo), tuple(tracker.jaw_marker_hsv_hi)),
            search_region=tuple(tracker.search_region),
            min_area=tracker.min_marker_area,
        )
        geometry = BarMarkerGeometry(
            bar_length=bar.length,
            marker_inset=tracker.marker_inset,
            marker_length=tracker.marker_length,
            jaw_marker_offset=tracker.jaw_marker_offset,
            jaw_occlusion_length=tracker.jaw_occlusion_length,
        )
        velocity = VelocityEstimator(
            window=tracker.mean_filter_window,
            max_jump=tracker.max_jump,
            min_samples=tracker.min_valid_frames,
            max_speed=tracker.max_speed,
        )
    except ValueError as exc:
        raise ConfigError(f"tracker: {exc}") from exc
    return BarTracker(
        detector,
        geometry,
        velocity,
        scale_memory=tracker.scale_memory,
        scale_window=tracker.scale_filter_window,
        tilt_window=tracker.tilt_filter_window,
        tilt_std=tracker.tilt_std,
        gap_bias=tracker.gap_bias,
        gap_bias_std=tracker.gap_bias_std,
    )


class TrackerNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("tracker", **kwargs)
        bar = declare_section(self, "bar")
        self.config = declare_section(self, "tracker")
        self.tracker = build_tracker(bar, self.config)
        # The pinhole model needs the camera's intrinsics (camera_info) and its mount: the contact
        # point's depth, which the robot description derives from the camera section.
        self.contact_depth = math.nan
        self.view_fault = "no camera_info yet: the pinhole model needs K"
        if self.config.perspective:
            cam = declare_section(self, "camera")
            self.contact_depth = camera_distance(
                bar.length, bar.radius, cam.fov, cam.framing_margin
            )
        self.state_pub = self.create_publisher(ObjectState, topics.OBJECT_STATE, qos.CONTROL)
        self.debug_pub = (
            self.create_publisher(Image, topics.TRACKER_DEBUG_IMAGE, qos.SENSOR_PUBLISHER)
            if self.config.publish_debug_image
            else None
        )
        image_qos = qos.RELIABLE_SENSOR if self.config.reliable_images else qos.SENSOR_DATA
        self.create_subscription(Image, topics.CAMERA_IMAGE, self.on_image, image_qos)
        self.create_subscription(
            CameraInfo, topics.CAMERA_INFO, self.on_camera_info, qos.SENSOR_DATA
        )
        self.camera_info: CameraInfo | None = None
        self.image_size: tuple[int, int] | None = None  # of the first accepted image
        # Time spent inside on_image for the latest frame (conversion, estimation, publish), s.
        self.last_processing_s = math.nan
        self.frames = 0
        self.valid_frames = 0
        self.last_reason = ""
        self.diagnostics = NodeDiagnostics(self)
        self.diagnostics.add("tracking", self.status)
        self._frames_at_report = 0
        self.get_logger().info(
            f"tracking bar L = {bar.length} m on {topics.CAMERA_IMAGE}, publishing "
            f"{topics.OBJECT_STATE} "
            f"(mean filter {self.config.mean_filter_window}, valid after "
            f"{self.config.min_valid_frames} frames)"
        )

    def on_camera_info(self, msg: CameraInfo) -> None:
        # The plain scale comes from the bar length and needs no intrinsics; the info then only
        # serves to notice a camera that sends images of another size than it announces.
        self.camera_info = msg
        if self.config.perspective:
            try:
                view = PinholeView.from_k(msg.k, self.contact_depth)
            except ValueError as exc:
                # an uncalibrated camera: no y until it is (or tracker.perspective false)
                self.view_fault = f"camera_info K unusable for the pinhole model: {exc}"
                self.tracker.view = None
                self.get_logger().error(self.view_fault, throttle_duration_sec=LOG_THROTTLE_S)
                return
            self.view_fault = ""
            self.tracker.view = view

    def on_image(self, msg: Image) -> None:
        start = time.perf_counter()
        received = time.time_ns()  # system clock: the start of the graph's latency chain
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        rgb = None
        info = self.camera_info
        expected = (
            (info.width, info.height) if info is not None and info.width and info.height else None
        ) or self.image_size
        try:
            why = image_size_fault(msg.width, msg.height, expected)
            if why:
                raise ValueError(why)
            rgb = rgb_from_buffer(msg.encoding, msg.height, msg.width, msg.step, msg.data)
        except ValueError as exc:
            self.get_logger().error(
                f"refusing image stamped {t:.6f} s: {exc}", throttle_duration_sec=LOG_THROTTLE_S
            )
            out = self.tracker.lost(t, f"malformed image: {exc}")
        else:
            if self.image_size is None:
                self.image_size = (msg.width, msg.height)
            if self.config.perspective and self.tracker.view is None:
                out = self.tracker.lost(t, self.view_fault)
            else:
                out = self.tracker.process(t, rgb)
        e = out.estimate
        state = ObjectState()
        state.header = msg.header
        state.y = float(e.y)
        state.y_dot = float(e.y_dot)
        state.valid = bool(e.valid)
        state.reason = e.reason
        state.received = stamp_from_nanoseconds(received)
        self.state_pub.publish(state)
        self.frames += 1
        self.valid_frames += int(state.valid)
        self.last_reason = state.reason
        self.last_processing_s = time.perf_counter() - start
        if self.debug_pub is not None and rgb is not None:
            self.debug_pub.publish(self._debug_image(msg, rgb, out))

    def status(self) -> Status:
        """WARN when no image came since the last report or the newest estimate is invalid."""
        new = self.frames - self._frames_at_report
        self._frames_at_report = self.frames
        values = {
            "frames": self.frames,
            "valid_frames": self.valid_frames,
            "frames_since_last_report": new,
            "processing_s": self.last_processing_s,
            "last_reason": self.last_reason,
        }
        if new == 0:
            return Status(WARN, "no camera image since the last report", values)
        if self.last_reason:
            return Status(WARN, f"estimate not valid: {self.last_reason}", values)
        return Status(OK, "tracking", values)

    @staticmethod
    def _debug_image(msg: Image, rgb, out) -> Image:
        img = annotate(rgb, out.measurement, out.estimate.y_dot)
        dbg = Image()
        dbg.header = msg.header
        dbg.height, dbg.width = img.shape[:2]
        dbg.encoding = "rgb8"
        dbg.step = dbg.width * 3
        dbg.data = array("B", img.tobytes())  # from the buffer: element-wise filling is slow
        return dbg


def main(args=None) -> int:
    return run_node(TrackerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
