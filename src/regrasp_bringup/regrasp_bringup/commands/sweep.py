"""`regrasp sweep --config FILE --n N --seed S [--mismatch mass=0.3,mu=0.2,nu=0.2] [--noise-y M]
[--camera-rate HZ] [--latency S] [--plant model|sim] [--workers K] [--controllers LIST] --out DIR`.

The evaluation campaign: N (start, goal) draws across the bar, each with a true bar that differs
from the controller's model as asked (relative errors of mass, mu, nu) and a camera (rate, latency,
noise on y; relative errors of its latency and rate as asked: the controller is told the nominal
ones), run for every controller on the same draws, on the 1-D plant or in the simulator with
all nodes, over K worker processes. Writes DIR/results.csv, DIR/summary.json, DIR/plots/. Prints one
line; exit 0 when the `regrasp` controller (or the only one run) met --min-success, 1 when not, 2 on
bad input.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from pathlib import Path

from regrasp_common.config import (
    ConfigError,
    load_config,
    parse_override,
    read_yaml,
    with_overrides,
)

EXIT_OK, EXIT_FAILED = 0, 1
# Bounds of the campaign's arguments (issue #28: `--n 10**30` was accepted and built its list for
# minutes). The largest campaign behind the docs has 1000 draws.
MAX_N = 100_000
MAX_WORKERS = 64
MAX_CAMERA_RATE_HZ = 10_000.0
MAX_LATENCY_S = 1.0
MAX_TOLERANCE_M = 1.0
MAX_NOISE_M = 1.0
MAX_VELOCITY_WINDOW = 1000


def add_arguments(parser) -> None:
    from regrasp_bringup.sweep.workers import CONTROLLERS, PLANTS

    parser.add_argument("--config", required=True, help="params file, e.g. config/sim_paper.yaml")
    parser.add_argument("--n", type=int, required=True, help="number of (start, goal) draws")
    parser.add_argument(
        "--seed", type=int, default=0, help="seed of the draws and the camera noise"
    )
    parser.add_argument(
        "--mismatch",
        default="",
        metavar="KEY=E,...",
        help="largest relative error of the plant against what the controller is told: the bar's "
        "mass, mu, nu and the camera's latency, camera_rate, e.g. mass=0.3,mu=0.2,latency=0.33",
    )
    parser.add_argument(
        "--toss-error",
        type=float,
        default=0.0,
        metavar="E",
        help="largest relative error of the released velocity (toss_scale = 1 + U(-E, E) per "
        "draw, on the plant: the controller is not told), e.g. 0.3",
    )
    parser.add_argument(
        "--noise-y",
        type=float,
        default=None,
        metavar="M",
        help="camera noise on y, m (model plant; default plant.camera_noise)",
    )
    parser.add_argument(
        "--camera-rate",
        type=float,
        default=None,
        metavar="HZ",
        help="camera rate, the plant's and the controller's (default: camera.rate)",
    )
    parser.add_argument(
        "--latency",
        type=float,
        default=None,
        metavar="S",
        help="camera latency, s, the plant's and the controller's (default: camera.latency)",
    )
    parser.add_argument(
        "--velocity-window",
        type=int,
        default=None,
        metavar="K",
        help="mean filter of the model camera's y_dot (default plant.velocity_window)",
    )
    parser.add_argument(
        "--plant", choices=PLANTS, default="model", help="1-D plant (fast) or simulator (slow)"
    )
    parser.add_argument(
        "--controllers",
        default=None,
        help=f"comma list of {', '.join(CONTROLLERS)} (default: all on the model, "
        "regrasp in the sim)",
    )
    parser.add_argument("--workers", type=int, default=1, metavar="K", help="worker processes")
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the draws on an existing Dask distributed cluster (tcp://HOST:PORT), or "
        "'local' for a local cluster of --workers workers bound to 127.0.0.1 (default: a "
        "process pool of --workers)",
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        default=0.002,
        metavar="M",
        help="success: |y_final - y_d| within this, m",
    )
    parser.add_argument(
        "--min-success",
        type=float,
        default=0.0,
        metavar="FRACTION",
        help="exit 1 when the regrasp controller's success rate is below this",
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override a config value for the controller and the model plant",
    )
    parser.add_argument(
        "--arm", default=None, help="sim plant: arm (default: sim.arm of the config)"
    )
    parser.add_argument("--no-plots", action="store_true", help="results.csv and summary.json only")
    parser.add_argument("--quiet", action="store_true", help="no progress line")
    parser.add_argument(
        "--inject",
        action="append",
        default=[],
        metavar="KIND=VALUE",
        help="inject a fault into every run (regrasp_common.inject: kill=NODE@PHASE and "
        "bus=... need --plant sim; toss_scale=X, frame_drop=P, frame_freeze=PHASE); repeatable",
    )
    parser.add_argument("--out", required=True, help="output directory")


def _positive(name, v, allow_zero=False, hi=None):
    if v is None:
        return
    ok = math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0) and (hi is None or v <= hi)
    if not ok:
        raise ConfigError(
            f"{name} {v!r}: must be a finite number {'>= 0' if allow_zero else '> 0'}"
            + (f" and <= {hi:g}" if hi is not None else "")
        )


def typed_overrides(cfg, overrides: dict) -> dict:
    """Each `section.key` override as the validated config `cfg` holds it, as plain YAML data
    (`--set loop.control_rate=250` is 250.0: a node's DOUBLE parameter refuses an INTEGER)."""
    from regrasp_common.spec import section_to_mapping

    out = {}
    for dotted in overrides:
        section, _, key = dotted.partition(".")
        out[dotted] = section_to_mapping(getattr(cfg, section))[key]
    return out


def write_effective_config(src, overrides: dict, dst) -> None:
    """The params file `src` with `section.key` overrides applied, written to `dst`."""
    import yaml

    from regrasp_common.config import ROS_PARAMETERS, WILDCARD

    data = read_yaml(src)
    for dotted, value in overrides.items():
        section, _, key = dotted.partition(".")
        data.setdefault(section, {})[key] = value
    Path(dst).write_text(
        yaml.safe_dump({WILDCARD: {ROS_PARAMETERS: data}}, sort_keys=False), encoding="utf-8"
    )


def run(args) -> int:
    from regrasp_bringup.sweep.draws import draw_runs, parse_mismatch
    from regrasp_bringup.sweep.plots import write_plots
    from regrasp_bringup.sweep.results import one_line, summarize, write_csv, write_summary
    from regrasp_bringup.sweep.workers import CONTROLLERS, SIM_MAX_WORKERS, Job, run_draws
    from regrasp_common.spec import show

    if not 1 <= args.n <= MAX_N:
        raise ConfigError(f"--n {show(args.n)}: must be in 1..{MAX_N}")
    top = SIM_MAX_WORKERS if args.plant == "sim" else MAX_WORKERS
    if not 1 <= args.workers <= top:
        raise ConfigError(f"--workers {show(args.workers)}: must be in 1..{top}")
    _positive("--noise-y", args.noise_y, allow_zero=True, hi=MAX_NOISE_M)
    _positive("--camera-rate", args.camera_rate, hi=MAX_CAMERA_RATE_HZ)
    _positive("--latency", args.latency, allow_zero=True, hi=MAX_LATENCY_S)
    _positive("--tolerance", args.tolerance, hi=MAX_TOLERANCE_M)
    if not 0.0 <= args.min_success <= 1.0:
        raise ConfigError(f"--min-success {args.min_success}: must be a fraction in [0, 1]")
    if args.velocity_window is not None and not 1 <= args.velocity_window <= MAX_VELOCITY_WINDOW:
        raise ConfigError(
            f"--velocity-window {show(args.velocity_window)}: must be in 1..{MAX_VELOCITY_WINDOW}"
        )
    mismatch = parse_mismatch(args.mismatch)
    from regrasp_common.inject import check_for_run, parse_injections

    injection = parse_injections(args.inject)
    check_for_run(injection, plant=args.plant)
    default_ctl = "regrasp" if args.plant == "sim" else ",".join(CONTROLLERS)
    controllers = tuple(
        c.strip() for c in (args.controllers or default_ctl).split(",") if c.strip()
    )
    bad = [c for c in controllers if c not in CONTROLLERS]
    if bad or not controllers:
        raise ConfigError(
            f"--controllers {args.controllers!r}: each must be one of {', '.join(CONTROLLERS)}"
        )
    if args.plant == "sim" and args.noise_y:
        raise ConfigError(
            "--noise-y: the simulator's camera renders images; its noise is the tracker's own "
            "(set camera.pixel_noise in the config instead)"
        )

    cfg = load_config(args.config)  # ConfigError on a bad file: exit 2 before anything runs
    overrides = dict(parse_override(o) for o in args.overrides)
    cfg = with_overrides(cfg, overrides)
    # One camera for the plant and the controller (camera.rate, camera.latency): --camera-rate
    # and --latency change the fact for both, as a --set of those keys would.
    rate = args.camera_rate if args.camera_rate is not None else cfg.camera.rate
    latency = args.latency if args.latency is not None else cfg.camera.latency
    camera = {"camera.rate": rate, "camera.latency": latency}
    cfg = with_overrides(cfg, camera)
    overrides.update(camera)
    # Each value as the config took it (250 for a float key is 250.0): the nodes' parameters are
    # typed, and an INTEGER for a DOUBLE parameter is refused by rclpy.
    overrides = typed_overrides(cfg, overrides)
    noise = (
        args.noise_y
        if args.noise_y is not None
        else (cfg.plant.camera_noise if args.plant == "model" else 0.0)
    )
    if args.plant == "model" and args.velocity_window is None and cfg.plant.velocity_window < 1:
        raise ConfigError("plant.velocity_window must be >= 1")
    from regrasp_bringup.outdir import check_out_dir, prepare_out_dir

    out = check_out_dir(args.out)  # refused (exit 2) before the campaign: regrasp_bringup.outdir

    if args.scheduler is not None and not (
        args.scheduler.startswith(("tcp://", "tls://", "inproc://")) or args.scheduler == "local"
    ):
        raise ConfigError(
            f"--scheduler {args.scheduler!r}: give a Dask scheduler address (tcp://HOST:PORT) "
            "or 'local'"
        )
    scheduler = f"local:{args.workers}" if args.scheduler == "local" else args.scheduler
    draws = draw_runs(cfg, args.n, args.seed, mismatch, noise, rate, latency, args.toss_error)
    prepare_out_dir(out, "sweep")
    config_path = os.path.abspath(args.config)
    if args.plant == "sim":
        # Every node of the graph (the supervisor too) reads the file with --set and the camera's
        # rate applied; the true bar of each draw goes to the simulator alone.
        config_path = str((out / "config.yaml").resolve())
        write_effective_config(args.config, overrides, config_path)
    job = Job(
        config_path=config_path,
        plant=args.plant,
        controllers=controllers,
        velocity_window=args.velocity_window,
        tolerance_m=args.tolerance,
        arm=args.arm,
        config_overrides=overrides,
        inject=injection.specs,
    )
    t0 = time.monotonic()
    rows = run_draws(job, draws, workers=args.workers, progress=not args.quiet, scheduler=scheduler)
    wall = time.monotonic() - t0
    meta = {
        "config": str(args.config),
        "plant": args.plant,
        "n": args.n,
        "seed": args.seed,
        "mismatch": dataclasses.asdict(mismatch),
        "toss_error": args.toss_error,
        "noise_y_m": noise,
        "camera_rate_hz": rate,
        "latency_s": latency,
        "velocity_window": args.velocity_window or cfg.plant.velocity_window,
        "overrides": list(args.overrides),
        "inject": list(injection.specs),
        "workers": args.workers,
        "scheduler": args.scheduler or "",
        "wall_time_s": wall,
    }
    summary = summarize(rows, args.tolerance, meta)
    write_csv(rows, out / "results.csv")
    write_summary(summary, out / "summary.json")
    if not args.no_plots:
        write_plots(rows, args.tolerance, out / "plots")
    print(
        f"regrasp sweep: {args.n} draws on the {args.plant} plant in {wall:.0f} s: "
        f"{one_line(summary)}"
    )
    main = "regrasp" if "regrasp" in controllers else controllers[0]
    return (
        EXIT_OK if summary["controllers"][main]["success_rate"] >= args.min_success else EXIT_FAILED
    )
