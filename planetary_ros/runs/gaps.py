"""The time ranges a live stream did not deliver: runs of missing sample positions, and
the ranges they make, each joined to the one before where it continues it (a loss that
spans blocks is one gap). The topic stream and the device stream keep their losses so."""

from __future__ import annotations

import numpy as np


def index_runs(missing: np.ndarray) -> list[tuple[int, int]]:
    """Runs of consecutive values in sorted ``missing``, as (first, last) pairs."""
    if missing.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(missing) > 1)
    starts = np.concatenate(([missing[0]], missing[breaks + 1]))
    ends = np.concatenate((missing[breaks], [missing[-1]]))
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


def add_gap(gaps: list[tuple[int, int]], first_ns: int, last_ns: int, step_ns: float) -> None:
    """Add the range ``first_ns`` .. ``last_ns`` (first and last sample lost) to ``gaps``,
    joined to the last range where it starts a sample (``step_ns``) after it ends."""
    if gaps and first_ns - gaps[-1][1] <= step_ns * 1.5:
        gaps[-1] = (gaps[-1][0], last_ns)
    else:
        gaps.append((first_ns, last_ns))
