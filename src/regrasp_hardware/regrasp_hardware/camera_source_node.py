"""CameraSourceNode: sensor_msgs/Image (rgb8) and CameraInfo from a V4L2 camera or a video file.

Publishes /camera/image_raw and /camera/camera_info (reliable publishers: both reliable and
best-effort subscribers match) at `camera.rate` on the node clock (the rate the tracker and the
controller are told: one fact). Each image is stamped
right after its frame is grabbed, before decoding, and the CameraInfo carries the same header.
Parameters: camera.rate; hardware.camera_source, camera_width, camera_height, camera_frame_id,
camera_calibration (a camera_info YAML; '' for a 60 degree pinhole guess), camera_loop.
A video file that ends stops the stream (or restarts with camera_loop); a device that stops
delivering frames is reported, and the node keeps trying.
"""

from __future__ import annotations

from array import array

from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image

from regrasp_common import topics
from regrasp_common.config import ConfigError
from regrasp_common.diagnostics import OK, WARN, NodeDiagnostics, Status
from regrasp_common.node_main import run_node
from regrasp_common.params import declare_section
from regrasp_common.qos import SENSOR_PUBLISHER
from regrasp_hardware.camera.calibration import CameraCalibration, CameraCalibrationError
from regrasp_hardware.camera.source import CameraSourceError, FrameSource

LOG_THROTTLE_S = 2.0


def camera_info_msg(cal: CameraCalibration) -> CameraInfo:
    info = CameraInfo()
    info.width, info.height = cal.width, cal.height
    info.distortion_model = cal.distortion_model
    info.d = list(cal.d)
    info.k = list(cal.k)
    info.r = list(cal.r)
    info.p = list(cal.p)
    return info


class CameraSourceNode(Node):
    def __init__(self, **kwargs):
        super().__init__("camera_source", **kwargs)
        self.hw = declare_section(self, "hardware")
        hw = self.hw
        self.fps = declare_section(self, "camera").rate
        try:
            self.source = FrameSource(
                hw.camera_source, hw.camera_width, hw.camera_height, self.fps, hw.camera_loop
            )
        except CameraSourceError as exc:
            raise ConfigError(f"hardware.camera_source = {hw.camera_source!r}: {exc}") from exc
        width, height = self.source.size
        try:
            cal = (
                CameraCalibration.load(hw.camera_calibration)
                if hw.camera_calibration
                else CameraCalibration.default(width, height)
            )
        except CameraCalibrationError as exc:
            raise ConfigError(f"hardware.camera_calibration: {exc}") from exc
        if (cal.width, cal.height) != (width, height):
            raise ConfigError(
                f"hardware.camera_calibration is for {cal.width}x{cal.height} images but the "
                f"camera gives {width}x{height} (set hardware.camera_width/height)"
            )
        self.calibration = cal
        self.image_pub = self.create_publisher(Image, topics.CAMERA_IMAGE, SENSOR_PUBLISHER)
        self.info_pub = self.create_publisher(CameraInfo, topics.CAMERA_INFO, SENSOR_PUBLISHER)
        self.published = 0
        self._published_at_report = 0
        self.timer = self.create_timer(1.0 / self.fps, self.on_timer)
        # the device: a V4L2 index is /dev/video<index> (OpenCV's V4L2 backend), else the path
        src = str(hw.camera_source)
        self.diagnostics = NodeDiagnostics(
            self, hardware_id=f"/dev/video{src}" if src.isdigit() else src
        )
        self.diagnostics.add("camera", self.status)
        if self.source.resized:
            self.get_logger().warn(
                f"source gives {self.source.native_size[0]}x{self.source.native_size[1]}; "
                f"resizing to {width}x{height}"
            )
        self.get_logger().info(
            f"{'device' if self.source.device else 'file'} {hw.camera_source}: "
            f"{width}x{height} rgb8 at {self.fps} Hz, frame '{hw.camera_frame_id}'"
            + ("" if cal.calibrated else ", no calibration file: default intrinsics")
        )

    def on_timer(self) -> None:
        if not self.source.grab():
            if self.source.ended:
                self.get_logger().info(
                    f"end of {self.hw.camera_source} after {self.published} frames"
                )
                self.timer.cancel()
            else:
                self.get_logger().error(
                    f"camera {self.hw.camera_source} gave no frame",
                    throttle_duration_sec=LOG_THROTTLE_S,
                )
            return
        stamp = self.get_clock().now().to_msg()  # at capture, before decoding
        try:
            rgb = self.source.retrieve()
        except CameraSourceError as exc:
            self.get_logger().error(str(exc), throttle_duration_sec=LOG_THROTTLE_S)
            return
        img = Image()
        img.header.stamp = stamp
        img.header.frame_id = self.hw.camera_frame_id
        img.height, img.width = rgb.shape[:2]
        img.encoding = "rgb8"
        img.is_bigendian = 0
        img.step = img.width * 3
        img.data = array("B", rgb.tobytes())  # from the buffer: element-wise filling costs ms
        info = camera_info_msg(self.calibration)
        info.header = img.header
        self.image_pub.publish(img)
        self.info_pub.publish(info)
        self.published += 1

    def status(self) -> Status:
        """Frames since the last report; WARN when none came, OK at the end of a file."""
        new = self.published - self._published_at_report
        self._published_at_report = self.published
        values = {"frames": self.published, "frames_since_last_report": new}
        if self.source.ended:
            return Status(OK, "end of the file", values)
        if new == 0:
            return Status(WARN, "no frame since the last report", values)
        return Status(OK, "publishing", values)

    def close(self) -> None:
        self.source.close()


def main(args=None) -> int:
    return run_node(CameraSourceNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
