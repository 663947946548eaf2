"""Section of the camera tracker."""
from __future__ import annotations

from dataclasses import dataclass

from regrasp_common.config import spec


@dataclass(frozen=True)
class Tracker:
    mean_filter_window: int = spec("Samples of the mean filter on y_dot (1: no filter)", lo=1, hi=100, default=1)
