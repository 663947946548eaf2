"""`regrasp model --config FILE [--y0 M] [--yd M] [--controller V] [--set section.key=value] --out
DIR`.

The reference run: the control core on the 1-D hybrid plant, no ROS. Writes DIR/summary.json and
DIR/plots/ (the paper's Figs. 4, 5 and 6: heights, energy, acceleration and normal force). Prints
one line; exit 0 when the regrasp succeeded, 1 when it ran and failed, 2 on bad input.
"""

from __future__ import annotations

import json
import math

from regrasp_bringup.outdir import check_out_dir, prepare_out_dir
from regrasp_common.config import load_config, parse_override, with_overrides
from regrasp_common.variants import VARIANTS

EXIT_OK, EXIT_FAILED = 0, 1


def add_arguments(parser) -> None:
    parser.add_argument("--config", required=True, help="params file, e.g. config/sim_paper.yaml")
    parser.add_argument(
        "--y0", type=float, default=None, help="initial grasp y_o, m (default: task.y0)"
    )
    parser.add_argument(
        "--yd", type=float, default=None, help="goal grasp y_d, m (default: task.yd)"
    )
    parser.add_argument(
        "--controller",
        default=None,
        choices=VARIANTS,
        help="controller variant (default: controller.variant of the config)",
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override a config value, e.g. --set energy.release_tolerance=3.5e-8",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the camera noise")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--no-plots", action="store_true", help="write summary.json only")


def _json_safe(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_json_safe(v) for v in x]
    return x


def run(args) -> int:
    cfg = load_config(args.config)
    if args.overrides:
        cfg = with_overrides(cfg, dict(parse_override(o) for o in args.overrides))
    overrides = {}
    if args.y0 is not None:
        overrides["task.y0"] = args.y0
    if args.yd is not None:
        overrides["task.yd"] = args.yd
    if overrides:
        cfg = with_overrides(cfg, overrides)  # refuses y0 / yd outside [0, L] like the file would
    variant = args.controller or (cfg.controller.variant if cfg.controller else "regrasp")
    out = check_out_dir(args.out)  # refused (exit 2) before the run: see regrasp_bringup.outdir

    from regrasp_bringup.model_runner import run_regrasp

    prepare_out_dir(out, "model")
    res = run_regrasp(cfg, controller=variant, seed=args.seed)
    summary = res.summary()
    summary["config"] = str(args.config)
    summary["overrides"] = list(args.overrides)
    (out / "summary.json").write_text(json.dumps(_json_safe(summary), indent=2) + "\n")
    if not args.no_plots:
        from regrasp_bringup.plots_model import write_model_plots

        write_model_plots(res, cfg, out / "plots")
    status = "success" if res.success else "FAILED"
    print(
        f"regrasp model: {status}: {variant} y0={res.y0:.4f} m -> y_d={res.y_goal:.4f} m, "
        f"y_final={res.y_final:.4f} m, error={res.error * 1e3:+.2f} mm, "
        f"time={res.regrasp_time:.3f} s, {res.outcome_phase}: {res.reason}"
    )
    return EXIT_OK if res.success else EXIT_FAILED
