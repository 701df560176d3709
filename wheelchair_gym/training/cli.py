"""The ``train`` subcommand of ``wheelchair-gym`` (wired in by :mod:`wheelchair_gym.cli`)."""

from __future__ import annotations

import argparse

from rich.console import Console
from rich.markup import escape


def cmd_train(args: argparse.Namespace, console: Console) -> int:
    """Train (or resume) the agent of ``--config`` into ``--out``; ValueError on a bad config.
    Ctrl-C ends it with exit status 130 and says where a rerun resumes."""
    from wheelchair_gym.training.trainer import Interrupted, train

    try:
        result = train(
            args.config, args.out, timesteps=args.timesteps, seed=args.seed, progress=not args.quiet
        )
    except KeyboardInterrupt as exc:
        console.print(escape(str(exc) if isinstance(exc, Interrupted) else "interrupted"))
        console.print("run the same command again to resume")
        return 130
    if result.resumed_from == result.num_timesteps:
        console.print(
            f"nothing to train: {args.out} holds {result.num_timesteps} env steps already "
            f"(asked {result.requested}); agent: {result.agent}"
        )
        return 0
    resumed = (
        f" (resumed from step {result.resumed_from})" if result.resumed_from is not None else ""
    )
    rounded = (
        f" ({result.requested} asked, rounded up to whole rollouts)"
        if result.num_timesteps > result.requested
        else ""
    )
    console.print(
        f"trained {result.num_timesteps} env steps{rounded}{resumed} in {result.wall_s:.1f} s; "
        f"agent: {result.agent}"
    )
    return 0


def register_cli(subparsers: argparse._SubParsersAction) -> None:
    """Add ``train --config FILE [--timesteps N] [--seed S] --out DIR [--quiet]``."""
    from wheelchair_gym.training.config import config_names

    parser = subparsers.add_parser(
        "train",
        help="train an RL agent from a YAML config (resumes a run found in --out; needs the rl "
        'extra: pip install "wheelchair-gym[rl]")',
    )
    parser.add_argument(
        "--config",
        required=True,
        help=f"a shipped config ({', '.join(config_names())}) or a YAML file",
    )
    parser.add_argument("--out", required=True, help="output folder (checkpoints, tensorboard)")
    parser.add_argument("--timesteps", type=int, help="replace the config's total_timesteps")
    parser.add_argument("--seed", type=int, help="replace the config's first seed")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=cmd_train)
