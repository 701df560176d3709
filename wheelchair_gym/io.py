"""Writing result files: atomically (a crash mid-write never leaves a truncated file behind), into
a folder checked for writability before any work, under names that are safe path components."""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

SAFE_NAME = re.compile(r"[A-Za-z0-9_+-][A-Za-z0-9._+-]*")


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


def save_atomic(path: Path, save: Callable[[Path], object]) -> Path:
    """Call ``save(tmp)`` for a temporary path beside ``path`` (same suffix, so that writers
    which infer the format from it still work), then rename it over ``path``: readers never see
    a partial file. The file is made readable by others (0644)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(fd)
    try:
        save(Path(tmp))
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results are meant to be read by others
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_text_atomic(path: Path, text: str) -> Path:
    """Atomically write ``text`` (UTF-8) to ``path``."""
    return save_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def write_json_atomic(path: Path, obj: Any) -> Path:
    """Atomically write ``obj`` as indented JSON."""
    return write_text_atomic(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")
