"""`regrasp report BAG --out DIR [--tolerance M]`: summary.json and plots of a recorded run,
offline."""

from __future__ import annotations

import json
from pathlib import Path


def add_arguments(parser) -> None:
    from regrasp_bringup.reporting import DEFAULT_TOLERANCE_M

    parser.add_argument("bag", help="bag directory (or a bare .mcap / .db3 file)")
    parser.add_argument("--out", required=True, help="directory for summary.json and plots/")
    parser.add_argument(
        "--tolerance",
        type=float,
        default=DEFAULT_TOLERANCE_M,
        help=f"success when |y_final - y_goal| <= this, m (default {DEFAULT_TOLERANCE_M})",
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="exit 1 when the run did not succeed (for scripts and CI)",
    )


def run(args) -> int:
    from regrasp_bringup.bags.reader import check_readable
    from regrasp_bringup.outdir import check_out_dir, prepare_out_dir
    from regrasp_bringup.reporting import write_report

    check_out_dir(args.out)
    check_readable(args.bag)  # BagError (exit 2, with a pointer to --recover) before DIR moves
    prepare_out_dir(args.out, "report")
    summary = write_report(args.bag, args.out, tolerance_m=args.tolerance)
    keys = (
        "success",
        "y_source",
        "y0",
        "y_goal",
        "y_final",
        "error_m",
        "dropped",
        "final_phase",
        "regrasp_time_s",
        "max_normal_force_n",
    )
    print(json.dumps({k: summary[k] for k in keys}, indent=2))
    print(f"wrote {Path(args.out) / 'summary.json'} and {Path(args.out) / 'plots'}/")
    # Without --check the exit code says whether the report was written, not how the run went.
    return 1 if args.check and not summary["success"] else 0
