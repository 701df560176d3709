"""Recording and scoring of closed-loop runs (README: evaluation and metrics)."""
