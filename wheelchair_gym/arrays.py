"""Array helpers for the step loop, where numpy's per-call cost on one- or few-robot arrays
outweighs the arithmetic."""

from __future__ import annotations

import numpy as np


def columns(*cols: np.ndarray) -> np.ndarray:
    """The (n,) float arrays ``cols`` side by side, (n, k): ``np.stack(cols, -1)`` at a quarter
    of its cost for small n."""
    out = np.empty((len(cols[0]), len(cols)))
    for k, col in enumerate(cols):
        out[:, k] = col
    return out
