"""The tracker's marker calibration on the simulator's camera (see docs/perception.md).

The pinhole model fits the bar's tilt together with the end markers' gap bias (their centroids
sit outward of their centres: perspective.py). Near mid-bar the two are hard to tell apart, and a
regrasp that stays there gives the fit too little; a calibrated bias is the fit's prior. The
calibration is what a robot's would be: the bar swept over its length in front of the camera,
at rest at each place, and the tracker's own fit over those frames (no ground truth), over
several grasps (each with its own tilt in the pads).

    python -m regrasp_sim.calibration --config config/manipulator_h_real.yaml

prints the `tracker.gap_bias` and `tracker.gap_bias_std` that the file should carry.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from dataclasses import dataclass

import numpy as np

from regrasp_common.config import load_config
from regrasp_perception.perspective import PinholeView
from regrasp_perception.tracker_node import build_tracker
from regrasp_sim.scene import Scene

SECTIONS = ("sim", "camera", "tracker", "realism", "friction", "jaws", "bar")
# The sweep's places along the bar (shares of L) and how many; grasps (world seeds) swept.
SWEEP = (0.09, 0.91)
PLACES = 60
SEEDS = tuple(range(1, 9))


@dataclass(frozen=True)
class GapBiasCalibration:
    """The fitted gap bias of each grasp, as a share of the end markers' gap, and one pixel at
    the contact's depth in metres (to state the spread in the tracker's pixels)."""

    shares: tuple[float, ...]
    metres_per_px: float
    baseline: float

    @property
    def mean(self) -> float:
        return float(np.mean(self.shares))

    @property
    def std_px(self) -> float:
        return float(np.std(self.shares, ddof=1)) * self.baseline / self.metres_per_px


def sweep_fit(cfg, seed: int) -> tuple[float, float]:
    """One grasp (world seed): the tracker's (tilt fit, gap bias share) over a sweep of the bar,
    its prior on the bias left uncalibrated."""
    sim = dataclasses.replace(cfg.sim, seed=seed)
    tracker_cfg = dataclasses.replace(cfg.tracker, gap_bias=0.0, gap_bias_std=1.0)
    scene = Scene(cfg.bar, cfg.friction, sim, cfg.camera, jaws=cfg.jaws, realism=cfg.realism)
    try:
        tracker = build_tracker(cfg.bar, tracker_cfg)
        tracker.view = PinholeView.from_k(scene.cam.K, scene.cam.distance)
        L = cfg.bar.length
        for k, y in enumerate(np.linspace(SWEEP[0] * L, SWEEP[1] * L, PLACES)):
            scene.reset(float(y))
            tracker.process(0.05 * k, scene.render().image)
        a = tracker.tilt_prior()
        if a is None:
            raise RuntimeError(f"seed {seed}: no frame of the sweep showed both end markers")
        return a, tracker.gap_bias() / tracker.geometry.marker_baseline
    finally:
        scene.close()


def marker_gap_bias(cfg, seeds=SEEDS) -> GapBiasCalibration:
    """The gap bias of `cfg`'s markers and camera, over grasps `seeds`."""
    if not cfg.tracker.perspective:
        raise ValueError("tracker.perspective is false: the plain scale has no gap bias to fit")
    shares = tuple(sweep_fit(cfg, s)[1] for s in seeds)
    scene = Scene(cfg.bar, cfg.friction, cfg.sim, cfg.camera, jaws=cfg.jaws, realism=cfg.realism)
    try:
        metres_per_px = scene.cam.distance / float(scene.cam.K[0])
    finally:
        scene.close()
    baseline = cfg.bar.length - 2.0 * cfg.tracker.marker_inset
    return GapBiasCalibration(shares=shares, metres_per_px=metres_per_px, baseline=baseline)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m regrasp_sim.calibration", description=__doc__)
    ap.add_argument("--config", required=True, help="a params file with tracker.perspective true")
    args = ap.parse_args(argv)
    try:
        cfg = load_config(args.config, sections=SECTIONS)
        cal = marker_gap_bias(cfg)
    except (OSError, ValueError) as exc:
        print(f"calibration: {exc}", file=sys.stderr)
        return 2
    # the prior's spread: twice the grasps' scatter, so that one file's value covers a new grasp
    std_px = max(2.0 * cal.std_px, 0.01)
    print(f"# {len(cal.shares)} grasps: gap bias shares {np.round(cal.shares, 5).tolist()}")
    print(f"gap_bias: {cal.mean:.5f}")
    print(f"gap_bias_std: {std_px:.3f}")
    return 0 if math.isfinite(cal.mean) else 1


if __name__ == "__main__":
    sys.exit(main())
