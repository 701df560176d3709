"""The dry-floor ``slip_ratio`` of a suite's recorded episodes, over the whole episode and after
a start time (docs/baselines.md §5: the first 0.12 s are the chair settling onto its tyres).

    python tools/slip_after.py reports/standard [--after 1.0]
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from wheelchair_gym.evaluation.metrics import slip_ratio
from wheelchair_gym.evaluation.records import EpisodeRecord
from wheelchair_gym.evaluation.statistics import iqm

WET = ("wet", "ice")
"""Scenario names with these words are not dry floors."""


def after(record: EpisodeRecord, start: float) -> EpisodeRecord:
    """``record`` restricted to the control instants after ``start`` s."""
    keep = record.t > start
    fields = {f.name: getattr(record, f.name) for f in dataclasses.fields(record)}
    return EpisodeRecord(
        **{
            k: v[keep] if isinstance(v, np.ndarray) and v.shape[:1] == record.t.shape else v
            for k, v in fields.items()
        }
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report_dir", type=Path, help="an evaluate --out folder")
    parser.add_argument("--after", type=float, default=1.0, help="start time, s (default 1)")
    args = parser.parse_args(argv)
    for policy in sorted((args.report_dir / "episodes").iterdir()):
        files = [
            f
            for f in sorted(policy.glob("*/seed*.npz"))
            if not any(w in f.parent.name for w in WET)
        ]
        records = [EpisodeRecord.load(f) for f in files]
        whole = iqm(np.array([slip_ratio(r) for r in records]))
        late = iqm(np.array([slip_ratio(after(r, args.after)) for r in records]))
        print(
            f"{policy.name}: {len(records)} dry episodes, IQM {whole:.4f}, "
            f"after {args.after:g} s {late:.4f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
