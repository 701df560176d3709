"""The baselines' tuning commands (docs/baselines.md): ``tune`` (the same Optuna budget per
controller) and ``servo`` (the straight-line and velocity-step checks of the tuned gains)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from rich.console import Console
from rich.table import Table

from wheelchair_gym.cli.arguments import list_arg, workers_arg
from wheelchair_gym.io import write_json_atomic


def _seed_arg(text: str) -> int:
    """A random seed: an integer >= 0."""
    try:
        seed = int(text)
    except ValueError:
        seed = -1
    if seed < 0:
        raise argparse.ArgumentTypeError(f"--seed must be an integer >= 0, got {text!r}")
    return seed


def cmd_tune(args: argparse.Namespace, console: Console) -> int:
    """``tune``: each ``--controller``'s gains, tuned with the same Optuna budget
    (docs/baselines.md §4)."""
    from wheelchair_gym.evaluation.tuning import tune, write_defaults

    results = []
    for name in args.controller:
        with console.status(f"tuning {name}: {args.trials} trials on the {args.suite} suite..."):
            result = tune(
                name, args.trials, Path(args.out), suite=args.suite, seed=args.seed,
                workers=args.workers or 1, warm_start=args.warm_start,
            )  # fmt: skip
        results.append(result)
        console.print(
            f"{name}: best trial {result.best_trial} of {result.trials}, objective "
            f"{result.best_value:.2f}, gains {result.gains}"
        )
    if args.write_defaults:
        command = (
            f"wheelchair-gym tune --controller {','.join(args.controller)} --trials "
            f"{args.trials} --seed {args.seed} --suite {args.suite} --write-defaults"
            + (" --warm-start" if args.warm_start else "")
        )
        path = write_defaults(results, command)
        console.print(f"wrote the tuned defaults to {path}")
    return 0


def cmd_servo(args: argparse.Namespace, console: Console) -> int:
    """``servo``: the straight-line and velocity-step checks (docs/baselines.md §1)."""
    from wheelchair_gym.evaluation.servo_checks import LineLost, straight_line, velocity_step

    table = Table(
        title="Servo checks: power chair, real plant, 75 kg centred, straight line at 1 m/s and "
        "velocity step [0.3, 0.5]"
    )
    cols = ("controller", "backend", "yaw_rate_std", "torque_std", "energy_wh_km",
            "lateral_rmse_mm", "step_w_1s", "step_w_2s")  # fmt: skip
    for col in (*cols, "targets met"):
        table.add_column(col, justify="right")
    rows = []
    gains = "defaults" if args.untuned else None
    real_plant = json.loads(args.real_plant) if args.real_plant else {}
    for backend in args.backend:
        for name in args.controller:
            step = velocity_step(name, backend, real_plant, gains)
            row = {"controller": name, "backend": backend}
            try:
                line = straight_line(name, backend, real_plant, gains)
            except LineLost as lost:  # a row of its own, the other rows still run
                row |= dict.fromkeys(cols[2:6]) | {"line_lost": str(lost), "line_met": False}
                console.print(f"[yellow]{lost}[/yellow]")
            else:
                row |= {
                    "yaw_rate_std": line.yaw_rate_std, "torque_std": line.torque_std,
                    "energy_wh_km": line.energy_wh_per_km,
                    "lateral_rmse_mm": 1000 * line.rmse_lateral,
                    "line_met": line.shortfall() == 0.0,
                }  # fmt: skip
            row |= {"step_w_1s": step.share_1s, "step_w_2s": step.share_2s}
            row["step_met"] = step.shortfall() == 0.0
            rows.append(row)
            cells = ("lost" if row[c] is None else f"{row[c]:.3f}" for c in cols[2:])
            met = "/".join(k for k in ("line", "step") if row[f"{k}_met"]) or "none"
            table.add_row(name, backend, *cells, met)
    console.print(table)
    if args.json:
        write_json_atomic(Path(args.json), rows)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``tune`` and ``servo``."""
    tun = sub.add_parser(
        "tune", help="tune controllers' gains with the same Optuna budget each (resumable)"
    )
    tun.add_argument("--controller", type=list_arg, required=True, help="e.g. pid,2tsm")
    tun.add_argument("--trials", type=int, default=30, help="finished trials per controller")
    tun.add_argument(
        "--warm-start", action="store_true",
        help="a new study's first trial is the stored tuning's best (every controller alike)",
    )  # fmt: skip
    tun.add_argument("--seed", type=_seed_arg, default=0, help="the TPE sampler's seed (default 0)")
    tun.add_argument("--suite", default="tune", help="the tuning suite (default: tune)")
    tun.add_argument("--out", default="reports/tune", help="study folder (run again to resume)")
    tun.add_argument("--workers", type=workers_arg, help="episode processes (default 1)")
    tun.add_argument(
        "--write-defaults",
        action="store_true",
        help="store the best gains as the plant's defaults (control/tuned/<robot>-<plant>.yaml)",
    )
    tun.set_defaults(func=cmd_tune)

    srv = sub.add_parser("servo", help="straight-line and velocity-step checks of controllers")
    srv.add_argument("--controller", type=list_arg, default=("2tsm", "lsm-bl", "pid"))
    srv.add_argument("--backend", type=list_arg, default=("pybullet", "analytic"))
    srv.add_argument("--untuned", action="store_true", help="the classes' default gains")
    srv.add_argument(
        "--real-plant", help='real_plant overrides as JSON, e.g. \'{"localization": "true"}\''
    )
    srv.add_argument("--json", help="also write the rows as JSON to this file")
    srv.set_defaults(func=cmd_servo)
