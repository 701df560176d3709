"""Publishing trained agents: the best seed of each agent's runs, copied as ``<name>.zip`` etc.

Run folders are named ``<name>_s<seed>`` (``train --out runs/training/<name>_s<seed>``). For each
name the seed whose final agent scored best in its last periodic evaluation (the trainer's
criterion, :func:`wheelchair_gym.training.callbacks.best_key`) is copied to
``<dest>/<name>.zip``, ``<name>_vecnormalize.pkl`` and ``<name>.json`` (the sidecar gains the
run folder, the seeds trained and the final evaluation)::

    python -m wheelchair_gym.training.agents runs/training wheelchair_gym/agents
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from collections import defaultdict
from pathlib import Path

from wheelchair_gym.io import save_atomic, write_json_atomic
from wheelchair_gym.training.callbacks import best_key
from wheelchair_gym.training.curves import RUN_NAME


def final_evaluation(run: Path) -> dict:
    """The last entry of ``run/eval_history.json`` (the final agent's evaluation)."""
    history = json.loads((run / "eval_history.json").read_text())
    if not history or not (run / "agent.zip").exists():
        raise ValueError(f"{run} holds no finished run (agent.zip and eval_history.json)")
    return history[-1]


def publish(run: Path, dest: Path, name: str, extra: dict) -> Path:
    """Copy the agent of ``run`` to ``dest/<name>.*``; the sidecar gains ``extra``."""
    for src, dst in (
        (run / "agent.zip", dest / f"{name}.zip"),
        (run / "agent_vecnormalize.pkl", dest / f"{name}_vecnormalize.pkl"),
    ):
        save_atomic(dst, lambda tmp, src=src: shutil.copyfile(src, tmp))
    meta = json.loads((run / "agent.json").read_text())
    write_json_atomic(dest / f"{name}.json", {**meta, **extra})
    return dest / f"{name}.zip"


def publish_best(runs_root: Path, dest: Path) -> list[Path]:
    """Publish the best seed of every agent name under ``runs_root``."""
    if not Path(runs_root).is_dir():
        raise ValueError(f"{runs_root} is not a folder: give the folder that holds the run folders")
    groups: dict[str, list[Path]] = defaultdict(list)
    for run in sorted(Path(runs_root).iterdir()):
        match = RUN_NAME.match(run.name)
        if run.is_dir() and match and (run / "agent.zip").exists():
            groups[match["agent"]].append(run)
    if not groups:
        raise ValueError(
            f"no finished run folders <agent>_s<seed> (with agent.zip) in {runs_root}: give the "
            "folder that holds the folders of `train --out`, each named <agent>_s<seed>"
        )
    published = []
    for name, runs in sorted(groups.items()):
        best = min(runs, key=lambda r: best_key(final_evaluation(r)))
        extra = {
            "run": best.name,
            "seeds_trained": [int(RUN_NAME.match(r.name)["seed"]) for r in runs],
            "final_eval": final_evaluation(best),
        }
        published.append(publish(best, Path(dest), name, extra))
    return published


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m wheelchair_gym.training.agents")
    parser.add_argument("runs", help="folder of run folders <agent>_s<seed>")
    parser.add_argument("dest", help="where the agents go, e.g. wheelchair_gym/agents")
    args = parser.parse_args(argv)
    try:
        published = publish_best(Path(args.runs), Path(args.dest))
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for path in published:
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
