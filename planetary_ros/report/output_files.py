"""Writing the figures and reports a user asked for: never over a file they did not mean to
replace, and never a half file.

A report or figure is written to a temporary file beside its target and renamed onto it, so a
full disk or a killed process leaves the target as it was (absent, or the old file) rather
than a 0-byte or truncated one; an existing target is refused unless ``force``, so a report
asked for at ``BAG/metadata.yaml`` cannot replace a bag's metadata with HTML. ``where`` names
what the path is for (``report``, ``plots``): a command says it as its option.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from planetary_ros.report.errors import ReportError


def check_new(path: Path, where: str, force: bool) -> None:
    """Refuse an existing ``path`` (unless ``force``) and a directory in its place.

    Raises:
        ReportError: naming ``where`` and the path.
    """
    if path.is_dir():
        raise ReportError.at(where, path, "is a directory")
    if path.exists() and not force:
        raise ReportError.at(where, path, "already exists; refusing to overwrite it unless forced")


def write_file(path: Path, data: bytes, where: str) -> Path:
    """Write ``data`` to ``path`` whole or not at all, its folders made.

    Raises:
        ReportError: the folder or the file cannot be written (a full disk: ENOSPC).
    """
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    except OSError as exc:
        raise ReportError.at(where, path, f"cannot write ({exc.strerror or exc})") from exc
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        # mkstemp makes it owner-only: give it the mode a plain new file would have.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise ReportError.at(where, path, f"cannot write ({exc.strerror or exc})") from exc
    return path


def write_pngs(
    named: list[tuple[str, bytes]], directory: str | Path, where: str, force: bool = False
) -> list[Path]:
    """Each (file name, PNG) in ``directory`` (made if missing), none written if one would
    replace a file and not ``force``; ``where`` names what they are for in messages.

    Raises:
        ReportError: an existing file (without ``force``), or one that cannot be written.
    """
    out = Path(directory)
    paths = [out / name for name, _ in named]
    for path in paths:
        check_new(path, where, force)
    return [write_file(p, png, where) for p, (_, png) in zip(paths, named, strict=True)]
