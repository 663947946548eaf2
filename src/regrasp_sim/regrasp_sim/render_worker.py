"""The simulated camera's renders in a process of their own (real time).

A render is the simulator's largest cost on the wall clock after the physics (TinyRenderer, about
0.6-0.9 ms a frame here, a fifth of a core at 200 Hz), and PyBullet holds the GIL through it, so a
thread cannot take it off the loop's core. A real camera costs the robot's computer nothing for
its exposure; this worker gives the simulated one the same shape: it holds a second Scene built
from the same sections (the same URDFs, camera, jaws and seed), and at each exposure the
simulator sends it the bodies' poses (a few dozen floats) and goes on stepping the physics while
the other core renders; the frame is collected when it is rendered, at the first period's end that
finds it done (the same period's when the render is quicker than the rest of the period's
physics, else the next one's: on the wall clock a frame may leave up to a period later than the
camera's latency says).

A frame is the one the simulator's own Scene.render() gives for the same poses, pixel for pixel
(the pixel noise too: each exposure's noise comes from the stream of its index since the reset,
which the poses carry). Lockstep runs render in the simulator's process: one
process, nothing to wait for.

The worker ends when its pipe closes (the simulator stopped or died) and ignores SIGINT, which
belongs to its parent.
"""

from __future__ import annotations

import os
import select
import signal
import socket
import subprocess
import sys
from multiprocessing.connection import Connection

import numpy as np

from regrasp_common.node_main import priority_below

# Seconds the simulator waits for its worker to start (a spawned interpreter, pybullet, a Scene)
# and for one frame; past them the worker is taken for dead.
START_TIMEOUT_S = 60.0
FRAME_TIMEOUT_S = 5.0


class RenderWorkerError(RuntimeError):
    """The render worker died or did not answer."""


def _serve(conn: Connection) -> None:
    """The worker's loop: a Scene of its own (its sections the first message), one frame per
    request."""
    from regrasp_sim.scene import Scene

    try:
        scene_kwargs = conn.recv()
    except EOFError:
        return
    scene = Scene(**scene_kwargs)  # the pixel noise: each exposure's own (render_poses' index)
    try:
        scene.reset(scene_kwargs["bar"].length / 2.0)
        conn.send(("ready", scene.cam.height, scene.cam.width))
        while True:
            try:
                poses = conn.recv()
            except EOFError:
                return
            if poses is None:
                return
            scene.set_render_poses(poses)
            frame = scene.render()
            m = frame.markers
            try:
                conn.send((m.top, m.bottom, m.contact))
                conn.send_bytes(memoryview(np.ascontiguousarray(frame.image)).cast("B"))
            except (BrokenPipeError, ConnectionResetError):
                return  # the simulator closed its end mid-frame (its shutdown): nothing to serve
    finally:
        scene.close()


class RenderWorker:
    """The parent's end: `request(poses)` (Scene.render_poses()) starts a frame, `collect()`
    waits for it: (image, (top, bottom, contact) marker pixels)."""

    def __init__(self, scene_kwargs: dict):
        # A fresh interpreter (no fork of a process holding DDS threads; multiprocessing's spawn
        # would import the parent's __main__ again), talking over a socket pair.
        mine, theirs = socket.socketpair()
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "regrasp_sim.render_worker", str(theirs.fileno())],
            pass_fds=(theirs.fileno(),),
            stdin=subprocess.DEVNULL,
            preexec_fn=_ignore_sigint,
        )
        theirs.close()
        self._conn = Connection(mine.detach())
        self.pending = False
        self._conn.send(scene_kwargs)
        msg = self._recv(START_TIMEOUT_S, "start")
        _, self.height, self.width = msg

    def _answered(self, timeout: float) -> bool:
        # select(2) itself: Connection.poll builds a selector per call, 0.1 ms here
        return bool(select.select([self._conn.fileno()], [], [], timeout)[0])

    def _recv(self, timeout: float, what: str):
        if not self._answered(timeout):
            raise RenderWorkerError(f"render worker: no {what} within {timeout} s")
        try:
            return self._conn.recv()
        except EOFError as exc:
            raise RenderWorkerError(f"render worker died ({what})") from exc

    def request(self, poses: tuple) -> None:
        if self.pending:
            raise RenderWorkerError("render worker: a frame is already pending")
        self._conn.send(poses)
        self.pending = True

    def ready(self) -> bool:
        """The pending frame is rendered (collect() will not wait for it)."""
        return self.pending and self._answered(0.0)

    def collect(self):
        top, bottom, contact = self._recv(FRAME_TIMEOUT_S, "frame")
        try:
            data = self._conn.recv_bytes()
        except EOFError as exc:
            raise RenderWorkerError("render worker died (frame)") from exc
        self.pending = False
        image = np.frombuffer(data, dtype=np.uint8).reshape(self.height, self.width, 3)
        return image, (top, bottom, contact)

    def close(self) -> None:
        try:
            self._conn.send(None)
        except (BrokenPipeError, OSError):
            pass
        self._conn.close()
        try:
            self._proc.wait(timeout=2.0)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait(timeout=2.0)


def _ignore_sigint() -> None:
    # Ctrl-C belongs to the simulator, which closes the pipe: the worker ends on EOF
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    worker_scheduling()


def worker_scheduling() -> None:
    """The worker never preempts the simulator that woke it, so a request returns at once
    instead of now and then waiting a render on the simulator's own core: under SCHED_FIFO
    (inherited from a loop process) one priority below it, so that the camera is still served
    ahead of the host's normal tasks (the simulator waits for a pending frame before it exposes
    the next); otherwise SCHED_BATCH. Linux; elsewhere the scheduling stays as it is."""
    try:
        if os.sched_getscheduler(0) == os.SCHED_FIFO:
            below = priority_below(os.sched_getparam(0).sched_priority)
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(below))
        else:
            os.sched_setscheduler(0, os.SCHED_BATCH, os.sched_param(0))
    except (AttributeError, OSError):
        pass


if __name__ == "__main__":
    _serve(Connection(int(sys.argv[1])))
    os._exit(0)
