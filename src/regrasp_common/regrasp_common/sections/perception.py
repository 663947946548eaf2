"""Section of the camera tracker (regrasp_perception)."""

from __future__ import annotations

from dataclasses import dataclass

from regrasp_common.errors import ConfigError
from regrasp_common.spec import spec


@dataclass(frozen=True)
class Tracker:
    mean_filter_window: int = spec(
        "Samples of the mean filter on y_dot (1: no filter)", lo=1, hi=100, default=1
    )
    min_valid_frames: int = spec(
        "Consistent frames before the state is valid again (>= 3, the backward "
        "difference's support)",
        lo=3,
        hi=1000,
        default=3,
    )
    max_jump: float = spec(
        "Largest change of y between two frames a bar can make (a bar sliding freely over "
        "its length reaches sqrt(2 g L); at the camera's slowest rate); more is a misread",
        unit="m",
        lo=0.0,
        lo_open=True,
        hi=5.0,
        default=0.1,
    )
    max_speed: float = spec(
        "Largest |y_dot| between two frames a bar can make; more is a misread",
        unit="m/s",
        lo=0.0,
        lo_open=True,
        hi=100.0,
        default=10.0,
    )
    marker_length: float = spec(
        "Extent of each end marker along the bar",
        unit="m",
        lo=0.0,
        lo_open=True,
        hi=1.0,
        default=0.02,
    )
    marker_inset: float = spec(
        "Distance from a bar end to the centre of its marker (0: centred on the end)",
        unit="m",
        lo=0.0,
        hi=1.0,
        default=0.0,
    )
    jaw_occlusion_length: float = spec(
        "Extent along the bar that the jaws hide around the contact",
        unit="m",
        lo=0.0,
        hi=1.0,
        default=0.0,
    )
    jaw_marker_offset: float = spec(
        "Added to y: the jaw marker's constant offset from the contact point along the bar",
        unit="m",
        lo=-1.0,
        hi=1.0,
        default=0.0,
    )
    scale_memory: float = spec(
        "How long the pixel scale of the last frame with both end markers may "
        "serve when one is fully hidden (0: never)",
        unit="s",
        lo=0.0,
        hi=10.0,
        default=0.5,
    )
    scale_filter_window: int = spec(
        "Frames whose pixel scale is averaged for y (1: each frame's own); the "
        "camera rides on the hand, so the scale is nearly constant and its "
        "quantisation noise is worth averaging out",
        lo=1,
        hi=1000,
        default=1,
    )
    perspective: bool = spec(
        "y in the pinhole model, from camera_info's K and the camera mount's distance from the "
        "contact point (the camera section, as the robot description has it): right for a bar "
        "tilted towards or away from the camera, which the plain scale takes for a shift of y",
        default=False,
    )
    tilt_filter_window: int = spec(
        "Frames whose tilt (pinhole model) is averaged, each by how well it tells the tilt; a "
        "clamped bar keeps its tilt in the hand, so a long window is right",
        lo=1,
        hi=100000,
        default=600,
    )
    tilt_std: float = spec(
        "How far a bar is expected to tilt in the hand (pinhole model): the tilt's prior, which "
        "holds an upright bar where the frames tell little (contact near mid-bar)",
        unit="rad",
        lo=0.0,
        lo_open=True,
        hi=0.5,
        default=0.035,
    )
    gap_bias: float = spec(
        "How far outward the end markers' centroids sit (pinhole model), as a share of their "
        "gap: the bias's prior, fitted with the tilt (0: none known). A calibration, the fit of "
        "a sweep of the bar over its length in front of the camera "
        "(regrasp_sim.calibration.marker_gap_bias)",
        lo=-0.05,
        hi=0.05,
        default=0.0,
    )
    gap_bias_std: float = spec(
        "The gap bias prior's standard deviation (pinhole model): 1 px for an uncalibrated "
        "tracker, the calibration's spread for a calibrated one",
        unit="px",
        lo=0.0,
        lo_open=True,
        hi=100.0,
        default=1.0,
    )
    top_marker_hsv_lo: list[int] = spec(
        "Top end marker (red) HSV lower bound, OpenCV units (H 0-179; H lo > hi wraps through 0)",
        lo=0,
        hi=255,
        length=3,
        default=[170, 100, 50],
    )
    top_marker_hsv_hi: list[int] = spec(
        "Top end marker HSV upper bound", lo=0, hi=255, length=3, default=[10, 255, 255]
    )
    bottom_marker_hsv_lo: list[int] = spec(
        "Bottom end marker (blue) HSV lower bound", lo=0, hi=255, length=3, default=[110, 100, 50]
    )
    bottom_marker_hsv_hi: list[int] = spec(
        "Bottom end marker HSV upper bound", lo=0, hi=255, length=3, default=[130, 255, 255]
    )
    jaw_marker_hsv_lo: list[int] = spec(
        "Jaw contact marker (green) HSV lower bound", lo=0, hi=255, length=3, default=[50, 100, 50]
    )
    jaw_marker_hsv_hi: list[int] = spec(
        "Jaw contact marker HSV upper bound", lo=0, hi=255, length=3, default=[70, 255, 255]
    )
    search_region: list[float] = spec(
        "Search region [x_min, y_min, x_max, y_max] as fractions of the image",
        lo=0.0,
        hi=1.0,
        length=4,
        default=[0.0, 0.0, 1.0, 1.0],
    )
    min_marker_area: int = spec(
        "Smallest connected patch counted as part of a marker",
        unit="px",
        lo=1,
        hi=100000,
        default=4,
    )
    publish_debug_image: bool = spec(
        "Publish an annotated image on /regrasp/tracker/debug_image", default=False
    )
    reliable_images: bool = spec(
        "Subscribe to the images reliably (every frame, for a lockstep simulation "
        "that must be repeatable under load) instead of best effort (a live camera: "
        "the newest frame wins)",
        default=False,
    )

    def check(self, cfg) -> None:
        for name in ("top_marker", "bottom_marker", "jaw_marker"):
            for bound in ("lo", "hi"):
                h = getattr(self, f"{name}_hsv_{bound}")[0]
                if h > 179:
                    raise ConfigError(
                        f"tracker.{name}_hsv_{bound} hue = {h} is out of "
                        "range: OpenCV hue is 0..179"
                    )
            lo, hi = getattr(self, f"{name}_hsv_lo"), getattr(self, f"{name}_hsv_hi")
            if lo[1] > hi[1] or lo[2] > hi[2]:
                raise ConfigError(
                    f"tracker.{name}_hsv_lo = {lo} must not exceed tracker.{name}_hsv_hi = {hi} "
                    "in saturation and value"
                )
        x0, y0, x1, y1 = self.search_region
        if not (x0 < x1 and y0 < y1):
            raise ConfigError(
                f"tracker.search_region = {self.search_region} must have "
                "x_min < x_max and y_min < y_max"
            )
        L = cfg.bar.length if cfg is not None and getattr(cfg, "bar", None) is not None else None
        if L is not None and self.marker_inset >= L / 2:
            raise ConfigError(
                f"tracker.marker_inset = {self.marker_inset} m must be "
                f"below bar.length / 2 = {L / 2} m"
            )
