"""The camera's renders in a process of their own (regrasp_sim.render_worker, real time): the same
frames as the simulator's own renders, pixel for pixel and noise included, and a worker that
ends with its simulator however that one ends."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from regrasp_common.config import load_config
from regrasp_sim.render_worker import RenderWorker
from regrasp_sim.scene import Scene

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / "config" / "sim_paper.yaml"


def _scene(pixel_noise: float) -> Scene:
    cfg = load_config(CONFIG)
    camera = dataclasses.replace(cfg.camera, pixel_noise=pixel_noise)
    return Scene(
        cfg.bar, cfg.friction, cfg.sim, camera, expose=True, jaws=cfg.jaws, realism=cfg.realism
    )


def _run(scene: Scene, periods: int) -> list:
    """The arm swinging, the jaws clamped, then open (the bar slides and falls), then closed."""
    frames = []
    scene.reset(0.1)
    for k in range(periods):
        scene.set_arm_command([0.6 * np.sin(k / 20.0), 0.3 * np.cos(k / 15.0), -0.2])
        scene.set_jaw_efforts([0.0, 0.0] if periods // 3 <= k < periods // 2 else [6.0, 6.0])
        scene.step_period()
        frames += scene.take_frames()
    return frames + scene.take_frames(wait=True)


@pytest.mark.parametrize("pixel_noise", [0.0, 2.0])
def test_the_workers_frames_are_the_simulators_own(pixel_noise):
    own, far = _scene(pixel_noise), _scene(pixel_noise)
    try:
        far.render_in_worker(RenderWorker(far.scene_kwargs))
        a, b = _run(own, 150), _run(far, 150)
    finally:
        own.close()
        far.close()
    assert len(a) == len(b) > 20
    moved = {round(f.y, 4) for f in a}
    assert len(moved) > 5, "the bar should move in the jaws"
    for x, y in zip(a, b, strict=True):
        assert x.stamp == y.stamp and x.y == y.y
        assert np.array_equal(x.image, y.image)
        for m in ("top", "bottom", "contact"):
            assert np.array_equal(getattr(x.markers, m), getattr(y.markers, m))


def test_a_frame_still_rendering_comes_with_a_later_period():
    scene = _scene(0.0)
    try:
        scene.render_in_worker(RenderWorker(scene.scene_kwargs))
        scene.reset(0.1)
        assert scene._pending_frame is not None  # the reset's exposure went to the worker
        for _ in range(50):
            if scene._worker.ready():
                break
            time.sleep(0.01)
        assert len(scene.take_frames()) == 1 and scene._pending_frame is None
    finally:
        scene.close()


def _worker_pids() -> set[int]:
    out = subprocess.run(["pgrep", "-f", "regrasp_sim.render_worker"], capture_output=True)
    return {int(p) for p in out.stdout.split()}


def test_the_worker_ends_with_its_simulator_killed():
    """SIGKILL of the simulator's process: its worker sees the pipe close and ends."""
    before = _worker_pids()
    child = textwrap.dedent(
        f"""
        import os, sys
        sys.path.insert(0, {str(REPO / "test" / "sim")!r})
        from test_sim_render_worker import _scene
        from regrasp_sim.render_worker import RenderWorker
        s = _scene(0.0)
        w = RenderWorker(s.scene_kwargs)
        print(w._proc.pid, flush=True)
        os.kill(os.getpid(), 9)
        """
    )
    proc = subprocess.run(
        [sys.executable, "-c", child], capture_output=True, text=True, timeout=120, cwd=REPO
    )
    assert proc.returncode == -9, proc.stderr
    pid = int(proc.stdout.split()[0])
    deadline = time.monotonic() + 10.0
    while pid in _worker_pids() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert pid not in _worker_pids(), "the render worker outlived its simulator"
    assert not (_worker_pids() - before)


def test_a_worker_whose_simulator_closes_mid_frame_ends_quietly():
    """The simulator shut down with a frame requested and not collected: the worker's send hits
    a closed pipe and it ends with status 0, no traceback in the node's log."""
    scene = _scene(0.0)
    try:
        scene.reset(0.1)
        poses = scene.render_poses()
        worker = RenderWorker(scene.scene_kwargs)
    finally:
        scene.close()
    worker.request(poses)
    worker._conn.close()  # the simulator's end gone before the frame is sent
    assert worker._proc.wait(timeout=30.0) == 0  # an uncaught BrokenPipeError exits 1


def test_a_closed_scene_leaves_no_worker():
    scene = _scene(0.0)
    worker = RenderWorker(scene.scene_kwargs)
    scene.render_in_worker(worker)
    scene.close()
    assert worker._proc.poll() is not None
    assert os.path.exists(f"/proc/{worker._proc.pid}") is False


@pytest.mark.skipif(not hasattr(os, "SCHED_FIFO"), reason="Linux scheduling policies")
def test_the_worker_runs_below_a_fifo_simulator_and_batch_beside_a_normal_one():
    code = (
        "import os, sys\n"
        "from regrasp_sim.render_worker import worker_scheduling\n"
        "if sys.argv[1] != '0':\n"
        "    try:\n"
        "        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(sys.argv[1])))\n"
        "    except PermissionError:\n"
        "        print('unpermitted'); sys.exit(0)\n"
        "worker_scheduling()\n"
        "print(os.sched_getscheduler(0), os.sched_getparam(0).sched_priority)\n"
    )
    for parent, want in (("20", (os.SCHED_FIFO, 19)), ("0", (os.SCHED_BATCH, 0))):
        out = subprocess.run(
            [sys.executable, "-c", code, parent], capture_output=True, text=True, check=True
        ).stdout.split()
        if out == ["unpermitted"]:
            continue  # SCHED_FIFO is not permitted here: only the normal case can be checked
        assert tuple(map(int, out)) == want, (parent, out)
