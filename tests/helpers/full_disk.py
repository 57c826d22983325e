"""A filesystem that fills up, for the tests of what a full disk does to each command.

Where the test may mount (root, as on these machines) it is a real tmpfs of a few MB:
writes past it fail with ENOSPC, as on a full disk. Elsewhere the commands run with
RLIMIT_FSIZE (SIGXFSZ ignored), so a write past the size fails with EFBIG instead: the same
path through the code, another errno. Either way the filesystem is unmounted afterwards.
"""

from __future__ import annotations

import contextlib
import resource
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from tests.helpers.cli import REPO


@dataclass
class SmallDisk:
    """``path``: a directory on the small filesystem; ``run``: the CLI under its limits."""

    path: Path
    size_bytes: int
    mounted: bool

    def preexec(self) -> Callable[[], None] | None:
        if self.mounted:
            return None
        size = self.size_bytes

        def limit() -> None:
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))

        return limit

    def run(self, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "planetary_ros", *args],
            cwd=REPO,
            capture_output=True,
            text=True,
            timeout=timeout,
            preexec_fn=self.preexec(),
            check=False,
        )

    def popen(self, *args: str) -> subprocess.Popen:
        return subprocess.Popen(
            [sys.executable, "-m", "planetary_ros", *args],
            cwd=REPO,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=self.preexec(),
        )

    def fill(self) -> None:
        """Leave almost nothing free (a few kB)."""
        with contextlib.suppress(OSError), (self.path / "filler").open("wb") as f:
            chunk = b"\0" * 65536
            while True:
                f.write(chunk)
                f.flush()


@contextlib.contextmanager
def small_disk(tmp_path: Path, size_mb: float) -> Iterator[SmallDisk]:
    mount = tmp_path / "small"
    mount.mkdir()
    size = int(size_mb * 1024 * 1024)
    ok = (
        subprocess.run(
            ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mount)],
            capture_output=True,
            check=False,
        ).returncode
        == 0
    )
    try:
        yield SmallDisk(mount, size, ok)
    finally:
        if ok:
            subprocess.run(["umount", "-l", str(mount)], capture_output=True, check=False)
