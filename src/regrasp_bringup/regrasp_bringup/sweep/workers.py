"""Running the draws: on the 1-D plant (the control core, ~0.1 s a run) or in the simulator with all
nodes (a RegraspSession per worker process, ~6-12 s a run), over K worker processes.

Workers use the 'spawn' start method: rclpy does not survive a fork, and a clean interpreter per
worker keeps the model runs independent of the parent too. Each sim worker claims a ROS domain of
its own among SIM_DOMAIN_BASE.. (a lock file per domain, `claim_domain`), so parallel graphs never
see each other, not even those of two sweeps at once on one host.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import signal
import sys
import time
from dataclasses import dataclass, field

from regrasp_bringup.sweep.draws import Draw
from regrasp_common.variants import VARIANTS

PLANTS = ("model", "sim")
CONTROLLERS = VARIANTS  # every controller variant (regrasp_common.variants)
# ROS domains of the sim workers: 215 + worker index, clear of the test suite's (1..101: the
# conftest's 1 + pid % 100 and the helpers' fixed ids). 215..232 are the ids whose DDS ports lie
# above Linux's ephemeral port range (32768-60999) and below 65536.
SIM_DOMAIN_BASE = 215
SIM_MAX_WORKERS = 18  # domain ids stay <= 232
# Wall time one simulated regrasp may take before it counts as failed (s).
SIM_RUN_TIMEOUT_S = 180.0


@dataclass(frozen=True)
class Job:
    """What every worker needs besides the draw (picklable: it crosses into spawned processes)."""

    config_path: str
    plant: str = "model"
    controllers: tuple[str, ...] = CONTROLLERS
    velocity_window: int | None = None  # None: plant.velocity_window of the config
    tolerance_m: float = 0.002
    arm: str | None = None
    config_overrides: dict = field(default_factory=dict)
    # --inject specs (regrasp_common.inject), normalised; parsed again in each worker.
    inject: tuple[str, ...] = ()

    @property
    def injection(self):
        from regrasp_common.inject import parse_injections

        return parse_injections(self.inject)


def failure_reason(row: dict) -> str:
    """A short, countable name for why a run failed ('' when it succeeded)."""
    if row["success"]:
        return ""
    if row["dropped"]:
        return "dropped"
    r = row["reason"]
    if row.get("outcome") == "TIMEOUT" or r.startswith("timeout:"):
        return "sim_timeout"
    for key, name in (
        ("no toss is left", "no_tosses_left"),
        ("no re-toss can reach", "no_retoss_plan"),
        ("cannot be reached", "unreachable"),
        ("did not settle", "slide_timeout"),
        ("below the goal", "rest_below_goal"),
        ("moved during the hold", "moved_in_hold"),
        ("stale", "tracking_lost"),
        ("energy pumping", "toss_timeout"),
        ("about to leave", "near_bar_end"),
        ("exception", "worker_error"),
        ("no Regrasp result", "sim_timeout"),
    ):
        if key in r:
            return name
    if row["outcome"] == "DONE" or row.get("action_success"):
        return "off_goal"  # the controller said done, the plant disagrees (ground truth)
    if not row["at_rest"]:
        return "not_at_rest"
    return "other"


def _row(
    draw: Draw,
    controller: str,
    *,
    success,
    error_m,
    dropped,
    at_rest,
    regrasp_time_s,
    outcome,
    reason,
    wall_s,
    **extra,
) -> dict:
    row = draw.as_row()
    row.update(
        controller=controller,
        success=bool(success),
        error_m=error_m,
        dropped=bool(dropped),
        at_rest=bool(at_rest),
        regrasp_time_s=regrasp_time_s,
        outcome=outcome,
        reason=reason.replace("\n", " "),
        wall_s=wall_s,
        **extra,
    )
    row["failure"] = failure_reason(row)
    return row


# ---- the 1-D plant -------------------------------------------------------------------------------
_CFG_CACHE: dict = {}


def _model_config(job: Job):
    key = (job.config_path, tuple(sorted(job.config_overrides.items())))
    if key not in _CFG_CACHE:
        from regrasp_common.config import load_config, with_overrides

        cfg = load_config(job.config_path)
        if job.config_overrides:
            cfg = with_overrides(cfg, job.config_overrides)
        _CFG_CACHE[key] = cfg
    return _CFG_CACHE[key]


def with_time_ratio(rows: list[dict], cfg, draw: Draw) -> list[dict]:
    """Add time_limit_s (core/time_limit.py, the fast mode's A) and time_ratio to each row."""
    from regrasp_control.core.state_machine import ControllerParams

    limit = ControllerParams.from_config(cfg).time_limit(draw.y0, draw.y_goal).seconds
    for r in rows:
        t = r.get("regrasp_time_s")
        r["time_limit_s"] = limit
        ok = t is not None and math.isfinite(t) and limit > 0.0
        r["time_ratio"] = t / limit if ok else math.nan
    return rows


def run_model(cfg, draw: Draw, controller, velocity_window: int | None = None, injection=None):
    """One controller (a variant's name or its ControllerOptions) on one draw of the 1-D plant:
    the draw's plant and camera (under the config's realism switches, with `injection`'s plant
    and sensor faults, a regrasp_common.inject.SimInjection); the runner's RunResult."""
    import dataclasses

    from regrasp_bringup.model_runner import SensorModel, run_regrasp
    from regrasp_common.inject import SimInjection

    inj = injection if injection is not None else SimInjection()
    window = velocity_window or cfg.plant.velocity_window
    # the draw's camera under the config's realism switches (latency, noise, jitter, blur, ...)
    sensor = SensorModel.from_config(
        cfg, rate=draw.camera_rate, latency=draw.latency, noise=draw.noise_y, window=window
    )
    if inj.frame_drop > 0.0:  # an injected frame drop on top of the camera's own drops
        sensor = dataclasses.replace(
            sensor, drop_rate=1.0 - (1.0 - sensor.drop_rate) * (1.0 - inj.frame_drop)
        )
    return run_regrasp(
        cfg,
        draw.y0,
        draw.y_goal,
        controller=controller,
        plant_overrides={
            "mass": draw.mass,
            "mu": draw.mu,
            "nu": draw.nu,
            "toss_scale": draw.toss_scale * inj.toss_scale,
        },
        sensor=sensor,
        seed=draw.seed,
        record=False,
        frame_freeze=inj.frame_freeze,
    )


def run_model_draw(job: Job, draw: Draw) -> list[dict]:
    """Every controller of the job on the same draw (same plant, same camera noise seed)."""
    cfg = _model_config(job)
    inj = job.injection.sim  # --inject toss_scale / frame_drop / frame_freeze on the 1-D plant
    rows = []
    for c in job.controllers:
        t0 = time.perf_counter()
        try:
            r = run_model(cfg, draw, c, job.velocity_window, inj)
        except Exception as exc:  # one bad run must not end the campaign: it is counted
            rows.append(
                _row(
                    draw,
                    c,
                    success=False,
                    error_m=math.nan,
                    dropped=False,
                    at_rest=False,
                    regrasp_time_s=math.nan,
                    outcome="ERROR",
                    reason=f"exception: {exc!r}",
                    wall_s=time.perf_counter() - t0,
                )
            )
            continue
        ok = r.success and abs(r.error) <= job.tolerance_m
        rows.append(
            _row(
                draw,
                c,
                success=ok,
                error_m=r.error,
                dropped=r.dropped,
                at_rest=r.at_rest,
                regrasp_time_s=r.regrasp_time,
                outcome=r.outcome_phase,
                reason=r.reason,
                wall_s=time.perf_counter() - t0,
                **recovery_columns(r, cfg),
                **r.world.as_row(),
            )
        )
    return with_time_ratio(rows, cfg, draw)


def recovery_columns(r, cfg) -> dict:
    """Tosses used and left, and the nu/m, mu/m estimates with their errors against the truth."""
    from regrasp_common.sections.recovery import Recovery

    rec = getattr(cfg, "recovery", None) or Recovery()
    out = {"tosses": len(r.tosses), "tosses_left": rec.max_tosses - len(r.tosses)}
    for key, col in (
        ("nu_over_m", "nu_m"),
        ("nu_over_m_first_slide", "nu_m_first"),
        ("mu_over_m", "mu_m"),
    ):
        e = r.estimate.get(key, {})
        out[f"{col}_est"] = e.get("value")
        out[f"{col}_sigma"] = e.get("sigma")
        out[f"{col}_true"] = e.get("truth")
        out[f"{col}_prior"] = e.get("nominal")  # the controller's own (the config's) figure
        out[f"{col}_rel_error"] = e.get("relative_error")
    return out


# ---- the simulator -------------------------------------------------------------------------------
# this worker's index, its session and the session's key, its ROS domain and the domain's lock
_SIM: dict = {"worker": 0, "session": None, "key": None, "domain": None, "domain_fd": None}


def _sim_session(job: Job, draw: Draw, controller: str):
    """One RegraspSession per worker, rebuilt only when the true bar or the controller changes."""
    key = (
        draw.mass,
        draw.mu,
        draw.nu,
        draw.camera_rate,
        draw.latency,
        draw.toss_scale,
        draw.seed,
        controller,
    )
    if _SIM["session"] is not None and _SIM["key"] == key and not _SIM["session"].spent:
        return _SIM["session"]
    if _SIM["session"] is not None:
        _SIM["session"].close()
        _SIM["session"] = None
    from regrasp_bringup.session import RegraspSession

    injection = job.injection
    overrides = {
        "sim": {
            "bar.mass": draw.mass,
            "friction.mu": draw.mu,
            "friction.nu": draw.nu,
            "camera.rate": draw.camera_rate,
            "camera.latency": draw.latency,
            # the draw's pixel noise and world (arm gain, friction phase: the 1-D plant's draws)
            "sim.seed": draw.seed,
            **injection.sim_parameters(),
        },
        "supervisor": {"controller_variant": controller},
    }
    if draw.toss_scale != 1.0:  # --toss-error: this draw's release error, times any --inject one
        from regrasp_common.inject import SIM_PARAMETERS

        overrides["sim"][SIM_PARAMETERS["toss_scale"]] = draw.toss_scale * injection.sim.toss_scale
    _SIM["session"] = RegraspSession(
        job.config_path,
        arm=job.arm,
        overrides=overrides,
        domain_id=_sim_domain(),
        tolerance_m=job.tolerance_m,
        inject=injection,
    )
    _SIM["key"] = key
    return _SIM["session"]


def sim_world_columns(cfg, seed: int) -> dict:
    """What a simulated run draws from its seed: the 1-D plant's columns (arm gain, tilt,
    friction phase) and the tilt with its side (positive: the top end towards the camera)."""
    from regrasp_sim.scene import bar_tilt, world_of

    world = world_of(cfg.realism, seed)
    return {**world.as_row(), "tilt_signed_deg": math.degrees(bar_tilt(world, seed))}


def run_sim_draw(job: Job, draw: Draw) -> list[dict]:
    rows = []
    world = sim_world_columns(_model_config(job), draw.seed)
    for c in job.controllers:
        t0 = time.perf_counter()
        try:
            s = _sim_session(job, draw, c)
            r = s.regrasp(draw.y0, draw.y_goal, timeout_s=SIM_RUN_TIMEOUT_S)
        except Exception as exc:
            # A regrasp out of wall time is a timeout, not a crash; either way the next run
            # starts from a fresh graph.
            close_sim()
            timeout = isinstance(exc, TimeoutError)
            rows.append(
                _row(
                    draw,
                    c,
                    success=False,
                    error_m=math.nan,
                    dropped=False,
                    at_rest=False,
                    regrasp_time_s=math.nan,
                    outcome="TIMEOUT" if timeout else "ERROR",
                    reason=f"timeout: {exc}" if timeout else f"exception: {exc!r}",
                    wall_s=time.perf_counter() - t0,
                    **world,
                )
            )
            continue
        rows.append(
            _row(
                draw,
                c,
                success=r.success,
                error_m=r.error_m,
                dropped=r.dropped,
                at_rest=r.at_rest,
                regrasp_time_s=r.sim_time_s,
                outcome="DONE" if r.action_success else "ABORT",
                reason=r.reason,
                wall_s=r.wall_time_s,
                action_success=r.action_success,
                **world,
            )
        )
    return with_time_ratio(rows, _model_config(job), draw)


def claim_domain(start: int = 0) -> tuple[int, int]:
    """A ROS domain no other regrasp run on this host holds (regrasp_common.domains: the lock file
    every run takes): (domain id, the open lock file's fd, held until the process ends or closes
    it). Tries SIM_DOMAIN_BASE + start first, then the others; RuntimeError when all
    SIM_MAX_WORKERS are taken."""
    from regrasp_common.domains import try_hold

    for k in range(SIM_MAX_WORKERS):
        domain = SIM_DOMAIN_BASE + (start + k) % SIM_MAX_WORKERS
        lock = try_hold(domain, "regrasp sweep worker", reentrant=False)
        if lock is not None:
            return domain, lock.fd
    raise RuntimeError(
        f"all {SIM_MAX_WORKERS} ROS domains of simulated sweeps ({SIM_DOMAIN_BASE}.."
        f"{SIM_DOMAIN_BASE + SIM_MAX_WORKERS - 1}) are held by other regrasp runs on this host"
    )


def _sim_domain() -> int:
    """This worker's domain, claimed on its first simulated draw and kept."""
    if _SIM["domain"] is None:
        _SIM["domain"], _SIM["domain_fd"] = claim_domain(_SIM["worker"])
    return _SIM["domain"]


def close_sim() -> None:
    session, _SIM["session"] = _SIM["session"], None
    if session is not None:
        session.close()


# ---- the pool ------------------------------------------------------------------------------------
def _init_worker(ids) -> None:
    _SIM["worker"] = ids.get()


def _run_one(args) -> list[dict]:
    job, draw = args
    return (run_sim_draw if job.plant == "sim" else run_model_draw)(job, draw)


class Progress:
    """Progress on stderr with tqdm: done/total draws, rate, time left, failed runs."""

    def __init__(self, total: int, stream=None, label: str = "sweep"):
        from tqdm import tqdm

        self.total, self.done = total, 0
        self.bar = tqdm(
            total=total,
            desc=label,
            unit="draws",
            file=stream if stream is not None else sys.stderr,
            mininterval=0.5,
            dynamic_ncols=False,
            ncols=100,
        )

    def step(self, failed: int = 0) -> None:
        self.done += 1
        if failed:
            self.bar.set_postfix_str(f"{failed} failed runs", refresh=False)
        self.bar.update(1)
        if self.done == self.total:
            self.bar.close()

    def close(self) -> None:
        self.bar.close()


# ---- Dask ----------------------------------------------------------------------------------------
# A local Dask cluster binds every socket to loopback (scheduler, workers) and has no dashboard:
# nothing of a sweep listens on or sends to another address.
LOOPBACK = "127.0.0.1"


def _dask_worker_index() -> int:
    """This Dask worker's index on its host, for its ROS domain (a LocalCluster names its
    workers 0, 1, ...; other names hash into the range). Hosts do not see each other's DDS
    traffic (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), so only workers of one host must differ."""
    from distributed import get_worker

    name = get_worker().name
    try:
        return int(name) % SIM_MAX_WORKERS
    except (TypeError, ValueError):
        import zlib

        return zlib.crc32(str(name).encode()) % SIM_MAX_WORKERS


def _dask_run_one(args) -> list[dict]:
    if args[0].plant == "sim":
        _SIM["worker"] = _dask_worker_index()
    return _run_one(args)


def local_cluster(workers: int):
    """A LocalCluster of `workers` single-threaded worker processes on 127.0.0.1, no dashboard."""
    from distributed import LocalCluster

    return LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        host=LOOPBACK,
        dashboard_address=None,
        worker_dashboard_address=None,
        silence_logs=40,
    )


def _run_on_dask(address: str, items, take) -> None:
    from distributed import Client, as_completed

    cluster = None
    if address.startswith("local"):  # "local" or "local:K": a cluster of K workers here
        k = int(address.partition(":")[2] or 2)
        cluster = local_cluster(k)
        address = cluster.scheduler_address
    try:
        with Client(address) as client:
            futures = client.map(_dask_run_one, items, pure=False)
            for fut in as_completed(futures):
                take(fut.result())
    finally:
        if cluster is not None:
            cluster.close()


def run_draws(
    job: Job,
    draws: list[Draw],
    workers: int = 1,
    progress: bool = True,
    scheduler: str | None = None,
) -> list[dict]:
    """All rows (one per draw and controller), in draw order. `scheduler`: the address of a Dask
    distributed scheduler (tcp://HOST:PORT) to run the draws on, or 'local[:K]' for a local
    cluster of K workers on 127.0.0.1; None: `workers` processes of a multiprocessing pool."""
    bar = Progress(len(draws)) if progress else None
    results: dict[int, list[dict]] = {}
    failed = 0

    def take(rows):
        nonlocal failed
        results[rows[0]["index"]] = rows
        failed += sum(not r["success"] for r in rows)
        if bar:
            bar.step(failed)

    items = [(job, d) for d in draws]
    try:
        if scheduler:
            _run_on_dask(scheduler, items, take)
        elif workers <= 1:
            try:
                for it in items:
                    take(_run_one(it))
            finally:
                close_sim()
        else:
            ctx = mp.get_context("spawn")
            ids = ctx.Queue()
            for k in range(workers):
                ids.put(k)
            # Ctrl-C (issue #28): the workers start with SIGINT ignored (the disposition survives
            # their exec), so only this process takes it: KeyboardInterrupt here, the pool's
            # exit terminates them, no traceback from each.
            old_int = signal.signal(signal.SIGINT, signal.SIG_IGN)
            try:
                pool = ctx.Pool(
                    workers, initializer=_init_worker, initargs=(ids,), maxtasksperchild=None
                )
            finally:
                signal.signal(signal.SIGINT, old_int)
            with pool:
                for rows in pool.imap_unordered(_run_one, items, chunksize=1):
                    take(rows)
    finally:
        if bar:
            bar.close()
    return [r for i in sorted(results) for r in results[i]]


__all__ = [
    "Job",
    "PLANTS",
    "CONTROLLERS",
    "run_draws",
    "run_model_draw",
    "run_sim_draw",
    "failure_reason",
    "Progress",
    "SIM_DOMAIN_BASE",
    "SIM_MAX_WORKERS",
    "LOOPBACK",
    "local_cluster",
]
