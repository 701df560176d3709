"""Writing result files: atomically and durably (a crash or power loss mid-write never leaves a
truncated or empty file behind, a full disk changes no file), into a folder checked for
writability before any work and held by one run at a time, under names that are safe path
components."""

from __future__ import annotations

import errno
import json
import os
import re
import shutil
import socket
import sys
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

try:
    import fcntl
except ImportError:  # Windows: no advisory locks, so folder_lock only names the run there
    fcntl = None

SAFE_NAME = re.compile(r"[A-Za-z0-9_+-][A-Za-z0-9._+-]*")
NO_SPACE = {errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC)}
LOCK_NAME = ".lock"


class NoSpaceError(OSError, ValueError):
    """No room left to write a result file. An OSError (errno ENOSPC) whose text names the file,
    the free space and what to do; a ValueError too, so that the CLI reports it as a clear
    error, not a traceback."""

    def __str__(self) -> str:
        return self.strerror


def check_name(name: str, what: str) -> str:
    """``name`` if it is safe as one folder or file name (it cannot climb out of the output folder
    or hide among temporary files); a ValueError naming ``what`` and the rule otherwise."""
    if not isinstance(name, str) or not SAFE_NAME.fullmatch(name) or len(name) > 200:
        raise ValueError(
            f"{what} {name!r} is not usable as a folder name: use letters, digits, '.', '_', '-' "
            "and '+' only (at most 200), not starting with '.'"
        )
    return name


def check_writable(folder: Path) -> Path:
    """Create ``folder`` if needed and prove that a file can be written in it; a ValueError that
    names the folder otherwise."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".write-test.")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ValueError(
            f"output folder {folder} is not writable ({exc.strerror or exc}); choose another --out "
            "or fix its permissions"
        ) from None
    return folder


def _fsync_path(path: Path) -> None:
    """Flush the file ``path`` to the disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_folder(folder: Path) -> None:
    """Flush ``folder``'s entries (a rename in it) to the disk; POSIX only, Windows cannot open
    a folder."""
    if os.name == "posix":
        _fsync_path(folder)


def _no_space(path: Path, partial: Path | None, exc: OSError) -> NoSpaceError:
    """The error of a write of ``path`` (through the temporary file ``partial``) that found the
    disk full."""
    written = partial.stat().st_size if partial is not None and partial.exists() else 0
    folder = next(p for p in path.parents if p.exists())
    free = shutil.disk_usage(folder).free
    return NoSpaceError(
        exc.errno,
        f"no space left on the device for {path} ({exc.strerror or exc}; {free / 1e6:.1f} MB "
        f"free in {folder}, and the disk filled after {written / 1e6:.1f} MB of the file): "
        "free some space or choose another folder, and run the same command again; "
        f"{path} is unchanged",
        str(path),
    )


def save_atomic(path: Path, save: Callable[[Path], object]) -> Path:
    """Call ``save(tmp)`` for a temporary path beside ``path`` (same suffix, so that writers
    which infer the format from it still work), flush it to the disk and rename it over
    ``path``, then flush the folder: readers never see a partial file, and a power loss leaves
    the old file or the new one. The file is made readable by others (0644). A full disk is a
    :class:`NoSpaceError` naming ``path``, which is then unchanged."""
    path = Path(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
        os.close(fd)
        tmp = Path(name)
        save(tmp)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results are meant to be read by others
        _fsync_path(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        if exc.errno not in NO_SPACE:
            raise
        raise _no_space(path, tmp, exc) from None
    finally:
        if tmp is not None:
            tmp.unlink(missing_ok=True)  # (nothing left after the rename)
    _fsync_folder(path.parent)
    return path


def write_text_atomic(path: Path, text: str) -> Path:
    """Atomically write ``text`` (UTF-8) to ``path``."""
    return save_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def write_json_atomic(path: Path, obj: Any) -> Path:
    """Atomically write ``obj`` as indented JSON."""
    return write_text_atomic(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")


def _try_lock(fd: int) -> bool:
    """Lock the open file ``fd`` for this process without waiting; False when another process
    holds it. The system drops the lock when the process ends, however it ends."""
    if fcntl is None:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


def _is_file_at(fd: int, path: Path) -> bool:
    """Whether the open file ``fd`` is still the file at ``path`` (a releasing run removes it)."""
    try:
        here, opened = os.stat(path), os.fstat(fd)
    except FileNotFoundError:
        return False
    return (here.st_dev, here.st_ino) == (opened.st_dev, opened.st_ino)


def _holder(path: Path) -> str:
    """Who holds the lock at ``path``, as its file names them."""
    try:
        info = json.loads(path.read_text())
        return f"pid {info['pid']} on {info['host']}, started {info['started']}: {info['command']}"
    except (OSError, ValueError, KeyError, TypeError):
        return "a process that has not named itself yet"


def _busy(folder: Path, path: Path) -> ValueError:
    return ValueError(
        f"{folder} is in use by another run ({_holder(path)}), which holds its lock {path}; wait "
        "for that run to finish (or stop it), or give another --out. The lock is released "
        "when that process ends, however it ends"
    )


@contextmanager
def folder_lock(folder: Path) -> Iterator[Path]:
    """Hold ``folder/.lock`` while the block runs: a second run into the same folder is a
    ValueError naming the lock and the process that holds it (pid, host, start time, command).
    The lock is the system's on the open file, so a lock file left by a run that was killed
    holds nothing and is taken over; the file is removed when the block ends."""
    folder = Path(folder)
    path = folder / LOCK_NAME
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        if not _try_lock(fd):
            os.close(fd)
            raise _busy(folder, path)
        if _is_file_at(fd, path):
            break
        os.close(fd)  # the run before removed the file between our open and our lock
    try:
        info = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "command": " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]),
        }
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps(info).encode())
        yield path
    finally:
        path.unlink(missing_ok=True)
        os.close(fd)
