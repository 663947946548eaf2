"""A strip of camera frames of a recorded run, like the paper's Figs. 3 and 10 (ROS-free)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from regrasp_common import topics
from regrasp_common.stamps import stamp_seconds

# Phases whose first frame goes into the strip, in the order of a regrasp.
# Columns of each frame kept in the strip, as fractions of the width.
CROP = (0.3, 0.7)
STRIP_PHASES = (
    "impulse",
    "energy_pumping",
    "release_brake",
    "free_flight",
    "catch",
    "slide",
    "hold",
    "done",
)


# A frame larger than this (pixels) is left out of the strip, as the tracker refuses it.
MAX_PIXELS = 16_000_000


def _image_array(msg) -> np.ndarray | None:
    """The frame as an RGB array, or None for one the strip cannot show (not rgb8 / bgr8, a size
    its data does not hold, empty, or over MAX_PIXELS)."""
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    if msg.encoding not in ("rgb8", "bgr8") or h < 1 or w < 1 or h * w > MAX_PIXELS:
        return None
    data = np.frombuffer(bytes(msg.data), dtype=np.uint8)
    if step < w * 3 or data.size < h * step:
        return None
    rows = data[: h * step].reshape(h, step)[:, : w * 3]
    img = rows.reshape(h, w, 3)
    return img if msg.encoding == "rgb8" else img[:, :, ::-1]


def write_frame_strip(
    bag_path: str | Path,
    phases: list[dict],
    out_png: str | Path,
    image_topic: str | None = None,
) -> Path | None:
    """The first camera frame at or after the start of each phase, side by side, labelled."""
    import cv2

    from regrasp_bringup.bags import open_bag

    wanted = [(p["name"], float(p["start_s"])) for p in phases if p.get("name") in STRIP_PHASES]
    if not wanted:
        return None
    picked: list[tuple[str, np.ndarray]] = []
    with open_bag(bag_path) as bag:
        if image_topic is None:  # the camera of the recorded graph, in its namespace
            image_topic = topics.resolve(topics.CAMERA_IMAGE, topics.find_namespace(bag.topics))
        if image_topic not in bag.topics:
            return None
        i = 0
        for m in bag.messages([image_topic]):
            msg = bag.deserialize(m)
            t = stamp_seconds(msg.header.stamp)
            img = _image_array(msg)
            if img is None:
                continue
            while i < len(wanted) and t >= wanted[i][1]:
                picked.append((wanted[i][0], img.copy()))
                i += 1
            if i == len(wanted):
                break
    if not picked:
        return None
    tiles = []
    height = picked[0][1].shape[0]  # every tile at the first frame's height (a bag may hold two
    # cameras' sizes, or a camera that changed its resolution: issue #28)
    for name, img in picked:
        if img.shape[0] != height:
            width = max(1, round(img.shape[1] * height / img.shape[0]))
            img = cv2.resize(img, (width, height), interpolation=cv2.INTER_AREA)
        # The bar hangs in the middle of the eye-in-hand view: keep the middle of each frame.
        w = img.shape[1]
        lo, hi = int(w * CROP[0]), max(int(w * CROP[1]), int(w * CROP[0]) + 1)
        tile = cv2.cvtColor(np.ascontiguousarray(img[:, lo:hi]), cv2.COLOR_RGB2BGR)
        cv2.putText(
            tile,
            name.replace("_", " "),
            (4, 14),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.4,
            (255, 255, 255),
            1,
            cv2.LINE_AA,
        )
        tiles.append(tile)
    strip = np.hstack(tiles)
    out = Path(out_png)
    out.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(out), strip)
    return out
