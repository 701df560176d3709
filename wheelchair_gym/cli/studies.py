"""The studies' commands: ``reproduce`` (the thesis comparison,
:mod:`wheelchair_gym.studies.reproduce`), ``design`` (the 2TSM design rule, thesis 3.8-3.9) and
``sim2sim`` (backend agreement, :mod:`wheelchair_gym.studies.sim_to_sim`)."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from rich.console import Console
from rich.table import Table

from wheelchair_gym import __version__
from wheelchair_gym.cli.arguments import list_arg
from wheelchair_gym.io import write_json_atomic


def _alpha_arg(text: str) -> float | tuple[int, int]:
    """``3/5`` -> (3, 5) (checked for odd integers by the design rule), ``0.6`` -> 0.6."""
    try:
        if "/" in text:
            q, p = text.split("/")
            return (int(q), int(p))
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--alpha must be a number in (0, 1) such as 0.6 or a ratio q/p such as 3/5, "
            f"got {text!r}"
        ) from None


def _fmt(x: float) -> str:
    """A table cell: 3 significant digits in scientific notation; inf and nan as they are."""
    return f"{x:.2e}" if math.isfinite(x) else str(x)


def cmd_reproduce(args: argparse.Namespace, console: Console) -> int:
    """``reproduce thesis``: the thesis comparison beside the thesis' Tables 4.1/4.2, and its
    figures."""
    from wheelchair_gym.evaluation.figures import plot_paths, plot_torques, plot_velocity_errors
    from wheelchair_gym.studies.reproduce import (
        METRIC_NAMES,
        THESIS_TABLE,
        reproduce_thesis,
    )

    kwargs = {}
    if args.controllers:
        kwargs["controllers"] = args.controllers
    if args.trajectories:
        kwargs["trajectories"] = args.trajectories
    if args.duration is not None:
        kwargs["duration"] = args.duration
    with console.status("simulating the thesis comparison on the analytic model..."):
        rows, records = reproduce_thesis(**kwargs)
    table = Table(title="Thesis comparison (analytic lab DDMR, 3.5 kg 5 cm left, disturbance)")
    for col in ("controller", "trajectory", *METRIC_NAMES, "thesis iae_v", "thesis iae_w"):
        table.add_column(col, justify="right")
    for row in rows:
        ref = THESIS_TABLE.get(row["controller"], {})
        thesis = [_fmt(ref[m]) if m in ref else "-" for m in ("iae_v", "iae_w")]
        table.add_row(
            row["controller"], row["trajectory"], *(_fmt(row[m]) for m in METRIC_NAMES), *thesis
        )
    console.print(table)
    out = Path(args.out)
    written = []
    for traj in dict.fromkeys(r["trajectory"] for r in rows):
        group = {c: rec for (c, t), rec in records.items() if t == traj}
        written.append(plot_paths(group, out / f"{traj}_path.png", f"{traj}: path vs reference"))
        written.append(plot_torques(group, out / f"{traj}_torque.png", f"{traj}: wheel torques"))
        written.append(plot_velocity_errors(group, out / f"{traj}_velocity_error.png", f"{traj}"))
    if args.json:
        write_json_atomic(
            Path(args.json), {"version": __version__, "rows": rows, "thesis": THESIS_TABLE}
        )
        written.append(Path(args.json))
    console.print("wrote: " + ", ".join(str(p) for p in written))
    return 0


def cmd_design(args: argparse.Namespace, console: Console) -> int:
    """``design``: the 2TSM gains for a wanted convergence time (thesis 3.8-3.9), with the
    convergence times simulated on the curve and from rest."""
    from wheelchair_gym.control.design import design_2tsm, simulate_convergence

    d = design_2tsm(args.alpha, args.t_conv, args.x0)
    on_curve = simulate_convergence(d.gamma1, d.gamma2, d.alpha, d.x0).time
    from_rest = simulate_convergence(d.gamma1, d.gamma2, d.alpha, d.x0, dx0=0.0).time
    result = {
        "alpha": d.alpha,
        "beta": d.beta,
        "gamma1": d.gamma1,
        "gamma2": d.gamma2,
        "x0": d.x0,
        "initial_velocity": d.dx0,
        "t_conv_analytic": d.t_conv,
        "t_conv_numeric_on_curve": on_curve,
        "t_conv_numeric_from_rest": from_rest,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    table = Table(title="2TSM design (thesis 3.8-3.9): s = x'' + g1 x'^a + g2 x^b")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for key, value in result.items():
        table.add_row(key, f"{value:.6g}")
    console.print(table)
    console.print(
        "The analytic time holds only when x'(0) is the initial_velocity above; from rest the "
        "state takes t_conv_numeric_from_rest."
    )
    return 0


def cmd_sim2sim(args: argparse.Namespace, console: Console) -> int:
    """``sim2sim``: every controller on both backends of ``--env``, against the stated
    tolerance."""
    from wheelchair_gym.control.factory import CONTROLLER_NAMES
    from wheelchair_gym.studies.sim_to_sim import (
        AGREEMENT_TOLERANCE,
        REAL_PLANT_IAE_RATIO,
        compare_backends,
    )

    kwargs = {"plant": args.plant}
    if args.seconds:
        kwargs["episode_length"] = args.seconds
    with console.status(f"running every controller on both backends of {args.env}..."):
        rows = compare_backends(args.env, args.controllers or CONTROLLER_NAMES, **kwargs)
    table = Table(
        title=f"Sim-to-sim: {args.env}, {args.plant} plant, PyBullet vs analytic "
        "(randomisation off)"
    )
    cols = (
        "controller",
        "iae_v_analytic",
        "iae_v_pybullet",
        "iae_ratio_v",
        "iae_w_analytic",
        "iae_w_pybullet",
        "iae_ratio_w",
        "max_gap_v",
        "max_gap_w",
    )
    for col in cols:
        table.add_column(col, justify="right")
    for row in rows:
        table.add_row(row["controller"], *(_fmt(row[c]) for c in cols[1:]))
    console.print(table)
    if args.plant == "ideal":
        stated = f"max_gap v {AGREEMENT_TOLERANCE['v']}, w {AGREEMENT_TOLERANCE['w']}"
    else:
        stated = "iae_ratio v and w within {} to {}".format(*REAL_PLANT_IAE_RATIO)
    console.print(
        "max_gap = max |velocity_pybullet - velocity_analytic| / peak reference; stated "
        f"tolerance for the thesis 2TSM (2tsm-thesis): {stated}"
    )
    if args.json:
        write_json_atomic(
            Path(args.json),
            {
                "version": __version__,
                "env": args.env,
                "plant": args.plant,
                "tolerance": AGREEMENT_TOLERANCE if args.plant == "ideal" else REAL_PLANT_IAE_RATIO,
                "rows": rows,
            },
        )
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``reproduce``, ``design`` and ``sim2sim``."""
    rep = sub.add_parser("reproduce", help="reproduce a published comparison")
    rep.add_argument("study", choices=["thesis"], help="which comparison")
    rep.add_argument("--out", default="reports/thesis", help="folder for the PNG figures")
    rep.add_argument("--json", help="also write the table as JSON to this file")
    rep.add_argument("--controllers", type=list_arg, help="comma-separated subset, e.g. 2tsm,ntsm")
    rep.add_argument("--trajectories", type=list_arg, help="comma-separated, e.g. circle,square")
    rep.add_argument("--duration", type=float, help="seconds per run (default: whole trajectory)")
    rep.set_defaults(func=cmd_reproduce)

    des = sub.add_parser("design", help="2TSM gains from a wanted convergence time")
    des.add_argument("--alpha", type=_alpha_arg, required=True, help="exponent, e.g. 3/5 or 0.6")
    des.add_argument("--t-conv", type=float, required=True, help="wanted convergence time, s")
    des.add_argument("--x0", type=float, required=True, help="initial error")
    des.add_argument("--json", action="store_true", help="print JSON instead of a table")
    des.set_defaults(func=cmd_design)

    s2s = sub.add_parser("sim2sim", help="compare the PyBullet and analytic backends")
    s2s.add_argument("--env", default="wheelchair_gym/DDMRTrack-v0", help="registered env id")
    s2s.add_argument("--controllers", type=list_arg, help="comma-separated subset")
    s2s.add_argument("--seconds", type=float, help="episode length (default: the env's)")
    s2s.add_argument(
        "--plant", choices=("real", "ideal"), default="real", help="the plant (default: real)"
    )
    s2s.add_argument("--json", help="also write the rows as JSON to this file")
    s2s.set_defaults(func=cmd_sim2sim)
