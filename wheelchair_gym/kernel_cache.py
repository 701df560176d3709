"""Where numba caches the package's compiled kernels, keyed so that it never runs stale code.

numba checks a cached function against its own source file only, yet a compiled caller holds
the kernels it calls from other modules and the module constants it read. :func:`install`
registers a cache locator that files every kernel of this package under
``<root>/<key>/<subpackage>``, the key a hash of all the package's ``.py`` sources, so that any
edit recompiles; the root is the first writable of ``$NUMBA_CACHE_DIR/wheelchair_gym`` (when
set) or the package's ``__pycache__/kernels`` and the user's numba cache, else a temporary
directory. A corrupt cache file reads as a miss, so its kernel recompiles. Each process
refreshes its key folder's time and removes the other key folders of its root that no process
has opened for :data:`STALE_AFTER` (earlier versions of the sources, about 2.5 MB each)
(docs/architecture.md, "The compiled-kernel cache").
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import os
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path

from numba.core import caching, config
from numba.misc.appdirs import AppDirs

PACKAGE = Path(__file__).resolve().parent
STALE_AFTER = 7 * 24 * 3600.0
"""s: a key folder that no process has opened for this long is removed by the next process."""
HEX = frozenset("0123456789abcdef")
FIRST_RUN = (
    "wheelchair_gym: first run of these sources: each simulation kernel compiles on its first "
    "use (about 30 s in all, once) into {path}"
)
"""The one line a process prints when it makes its key folder."""


class KernelCacheWarning(RuntimeWarning):
    """The kernel cache fell back to a temporary directory, or met a corrupt file."""


@functools.cache
def source_key() -> str:
    """16 hex digits of a SHA-256 over the path and content of every ``.py`` file of the
    package: the same sources give the same key."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        content = hashlib.sha256(path.read_bytes()).hexdigest()
        digest.update(f"{path.relative_to(PACKAGE).as_posix()} {content}\n".encode())
    return digest.hexdigest()[:16]


def _candidate_roots() -> list[Path]:
    """``$NUMBA_CACHE_DIR/wheelchair_gym`` when set, else the package's ``__pycache__/kernels``
    and then ``wheelchair_gym`` in the user's numba cache (e.g. ``~/.cache/numba``)."""
    if config.CACHE_DIR:
        return [Path(config.CACHE_DIR) / "wheelchair_gym"]
    user = Path(AppDirs(appname="numba", appauthor=False).user_cache_dir)
    return [PACKAGE / "__pycache__" / "kernels", user / "wheelchair_gym"]


def _writable(path: Path) -> bool:
    """Whether ``path`` can be made and written to (numba's own test of a cache folder)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


@functools.cache
def cache_dir() -> Path:
    """This process's ``<root>/<key>``: the first writable candidate root, else a temporary
    directory of this process, removed at exit, with one warning."""
    tried = [root / source_key() for root in _candidate_roots()]
    for path in tried:
        fresh = not path.exists()
        if _writable(path):
            _prune_stale(path)
            if fresh:
                print(FIRST_RUN.format(path=path), file=sys.stderr)
            return path
    path = Path(tempfile.mkdtemp(prefix="wheelchair_gym-kernels-"))
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    warnings.warn(
        f"wheelchair_gym: no writable kernel cache ({', '.join(map(str, tried))}); compiling "
        f"into {path} for this process only (set NUMBA_CACHE_DIR to keep the kernels)",
        KernelCacheWarning,
        stacklevel=1,
    )
    return path


def _prune_stale(current: Path) -> None:
    """Refresh the time of the key folder ``current`` and remove its siblings, the key folders
    of other source versions, that are older than :data:`STALE_AFTER` (best effort)."""
    now = time.time()
    try:
        os.utime(current)
        siblings = list(current.parent.iterdir())
    except OSError:
        return
    for path in siblings:
        name = path.name
        if name == current.name or len(name) != 16 or not all(c in HEX for c in name):
            continue
        try:
            if now - path.stat().st_mtime > STALE_AFTER:
                shutil.rmtree(path, ignore_errors=True)
        except OSError:
            continue


class PackageLocator(caching._CacheLocator):
    """numba's cache locator for this package's kernels: :func:`cache_dir`, then the kernel's
    subpackage folder; the source stamp is :func:`source_key`."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file  # numba names it in its cannot-cache warning
        self._lineno = py_func.__code__.co_firstlineno
        folder = Path(py_file).resolve().parent.relative_to(PACKAGE)
        self._cache_path = str(cache_dir() / folder)

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return source_key()

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        """A locator for a function defined in a file of this package, else None (numba then
        asks its own locators)."""
        if os.path.isfile(py_file) and Path(py_file).resolve().is_relative_to(PACKAGE):
            return cls(py_func, py_file)
        return None


def _miss_when_corrupt(read, miss):
    """numba's cache-file reader ``read``, except that an undecodable file of this package's
    cache warns and returns ``miss()`` (the kernel then recompiles and overwrites it)."""

    @functools.wraps(read)
    def tolerant(self, *args):
        try:
            return read(self, *args)
        except OSError:
            raise  # numba's own handling: a missing file is a miss, a locked one an error
        except Exception as error:  # unpickling a damaged file can raise almost any type
            if self._source_stamp != source_key():
                raise  # not this package's cache
            _warn_corrupt(self._cache_path, repr(error))
            return miss()

    return tolerant


@functools.cache
def _warn_corrupt(folder: str, error: str) -> None:
    """Warn, once per process for each folder and error, that a kernel recompiles over a corrupt
    cache file (numba reads a corrupt index twice: to load and to save)."""
    warnings.warn(
        f"wheelchair_gym: recompiling over a corrupt kernel cache file in {folder} ({error})",
        KernelCacheWarning,
        stacklevel=1,
    )


def install() -> None:
    """Put :class:`PackageLocator` first among numba's cache locators and let numba read a
    corrupt cache file of this package as a miss; call before any kernel module is imported
    (numba picks a function's locator when it is decorated). Idempotent."""
    if PackageLocator in caching.CacheImpl._locator_classes:
        return
    caching.CacheImpl._locator_classes.insert(0, PackageLocator)
    files = caching.IndexDataCacheFile
    files._load_index = _miss_when_corrupt(files._load_index, dict)
    files._load_data = _miss_when_corrupt(files._load_data, lambda: None)
