"""One writer per output folder: a run or a long job holds an exclusive lock on ``<out>/.lock``
(``fcntl.flock``, released by the kernel when the process ends, even on SIGKILL) while it writes;
a second process on the same folder is refused with the first one's pid. And an ``--out`` that is a
file, or a folder that holds something other than a gaitstack run, is refused before anything is
written.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

from gaitstack.errors import GaitstackError

RUN_MARKERS = ("manifest.toml", "run.json", "metrics.json", ".lock")


def check_out_folder(out: Path, where: str = "--out") -> None:
    """Refuse an ``out`` that is a file, or a non-empty folder that is not a run folder."""
    if out.exists() and not out.is_dir():
        raise GaitstackError(f"'{out}' is a file, not a run folder", where=where, fix="Name a folder")
    if out.is_dir() and any(out.iterdir()) and not any((out / m).exists() for m in RUN_MARKERS):
        shown = sorted(p.name for p in out.iterdir())[:5]
        raise GaitstackError(
            f"'{out}' holds other files ({', '.join(shown)}), not a gaitstack run",
            where=where,
            fix="Name an empty or new folder, or a run folder gaitstack wrote",
        )


@contextlib.contextmanager
def exclusive(out: Path, where: str = "--out") -> Iterator[None]:
    """Hold ``out``'s lock for the ``with`` block, or raise if another process holds it."""
    import fcntl

    out.mkdir(parents=True, exist_ok=True)
    fd = os.open(out / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            other = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            raise GaitstackError(
                f"another gaitstack process (pid {other}) is writing '{out}'",
                where=where,
                fix="Wait for it to finish, or choose another --out",
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        yield
    finally:
        os.close(fd)  # closing releases the lock
