"""The compiled-kernel cache (docs/architecture.md, "The compiled-kernel cache"): an edited kernel
recompiles the cached callers that inline it from other modules, a read-only install compiles
into a temporary directory, a corrupt cache file is recompiled and rewritten, the first run of
a version says that it compiles, and old versions' folders go once stale. Each test runs
a copy of the package in fresh interpreters, so that every run starts from the cache on disk."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

import wheelchair_gym

PACKAGE = Path(wheelchair_gym.__file__).parent

PROBE = """
import json
import numpy as np
from wheelchair_gym.control.dynamic import _sliding_mode_torque
from wheelchair_gym.control.factory import make_controller
from wheelchair_gym.robots import get_robot
controller = make_controller("lsm", get_robot("lab_ddmr"), 0.01, switching_gain=(1.0, 1.0))
torque = controller(np.array([[0.3, 0.1]]), np.array([[0.35, 0.05]]), np.array([[0.2, -0.1]]))
stats = _sliding_mode_torque.stats
print(json.dumps({"torque": torque.tolist(), "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values())}))
"""
"""The LSM torque, unclipped, from the compiled law in control/dynamic.py, which inlines
``_multiply``, ``_coriolis`` and ``_wheel_torque`` from dynamics/model.py; and whether the law
came from the cache."""

STEP = """
import gymnasium as gym, numpy as np
import wheelchair_gym
env = gym.make("wheelchair_gym/DDMRTrack-v0", backend="analytic")
env.reset(seed=0)
obs, reward, *_ = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
assert np.isfinite(obs).all() and np.isfinite(reward)
print("stepped")
"""


def _copy_package(site: Path) -> Path:
    """The package's sources, without caches, copied into ``site``; returns ``site``."""
    shutil.copytree(PACKAGE, site / "wheelchair_gym", ignore=shutil.ignore_patterns("__pycache__"))
    return site


def _run(code: str, site: Path, **env: str) -> subprocess.CompletedProcess:
    """``code`` run by a fresh interpreter that imports the package from ``site``, with
    ``NUMBA_CACHE_DIR`` and ``XDG_CACHE_HOME`` unset unless given; it must succeed."""
    environ = {
        k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME")
    }
    environ.update(PYTHONPATH=str(site), **env)
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=site,
        env=environ,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    return out


def _probe(site: Path, **env: str) -> tuple[dict, str]:
    """:data:`PROBE`'s result and the run's stderr."""
    out = _run(PROBE, site, **env)
    return json.loads(out.stdout.splitlines()[-1]), out.stderr


def _read_only(root: Path) -> None:
    """Take the write permission off ``root`` and everything in it."""
    for path in (root, *root.rglob("*")):
        path.chmod(path.stat().st_mode & ~0o222)


def test_an_edited_kernel_recompiles_its_cached_caller_in_another_module(tmp_path):
    site = _copy_package(tmp_path)
    first, _ = _probe(site)
    assert first["misses"] == 1
    assert _probe(site)[0] == {**first, "hits": 1, "misses": 0}  # the caller from the cache
    model = site / "wheelchair_gym" / "dynamics" / "model.py"
    source = model.read_text()
    assert source.count("t / L) / 2") == 2  # _wheel_torque's right and left wheel
    model.write_text(source.replace("t / L) / 2", "t / L) / 4"))
    edited, _ = _probe(site)
    assert edited["misses"] == 1
    # the law is linear in _wheel_torque's output: halving it halves the torque, bit for bit
    assert np.array_equal(edited["torque"], np.array(first["torque"]) / 2)
    keys = list((site / "wheelchair_gym" / "__pycache__" / "kernels").iterdir())
    assert len(keys) == 2  # one cache folder per state of the sources


def test_a_read_only_install_compiles_into_a_temporary_directory(tmp_path):
    site = _copy_package(tmp_path / "site")
    home, scratch = tmp_path / "home", tmp_path / "tmp"
    home.mkdir()
    scratch.mkdir()
    # modes stop a user; root ignores them, so a file also stands where each cache would go
    (site / "wheelchair_gym" / "__pycache__").touch()
    (home / ".cache").touch()
    _read_only(site)
    _read_only(home)
    out = _run(STEP, site, HOME=str(home), TMPDIR=str(scratch))
    assert out.stdout.split() == ["stepped"]
    notes = [line for line in out.stderr.splitlines() if "KernelCacheWarning" in line]
    assert len(notes) == 1, out.stderr
    assert "no writable kernel cache" in notes[0] and f"compiling into {scratch}" in notes[0]
    assert not list(scratch.iterdir())  # removed at exit


def test_a_corrupt_cache_file_is_recompiled_and_rewritten(tmp_path):
    site = _copy_package(tmp_path / "site")
    cache = tmp_path / "numba-cache"
    first, stderr = _probe(site, NUMBA_CACHE_DIR=str(cache))
    assert stderr.count("first run of these sources") == 1, stderr  # says it compiles, once
    assert not (site / "wheelchair_gym" / "__pycache__" / "kernels").exists()
    pattern = "wheelchair_gym/*/control/dynamic._sliding_mode_torque-*"
    (index,) = cache.glob(pattern + ".nbi")
    (data,) = cache.glob(pattern + ".nbc")
    for damaged, size in ((data, data.stat().st_size // 2), (index, 0)):
        os.truncate(damaged, size)
        result, stderr = _probe(site, NUMBA_CACHE_DIR=str(cache))
        assert result == {**first, "misses": 1}
        assert stderr.count("recompiling over a corrupt kernel cache file") == 1, stderr
    healed, stderr = _probe(site, NUMBA_CACHE_DIR=str(cache))
    assert healed == {**first, "hits": 1, "misses": 0} and "corrupt" not in stderr
    assert "first run" not in stderr


def test_key_folders_of_old_sources_are_removed_once_stale(tmp_path):
    from wheelchair_gym.kernel_cache import STALE_AFTER, _prune_stale

    current, recent, stale = (tmp_path / k for k in ("a" * 16, "b" * 16, "c" * 16))
    other = tmp_path / "not-a-key"  # anything else in the root is left alone
    for folder in (current, recent, stale, other):
        (folder / "control").mkdir(parents=True)
    old = os.stat(stale).st_mtime - STALE_AFTER - 60
    for folder in (current, stale, other):
        os.utime(folder, (old, old))
    _prune_stale(current)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [current.name, recent.name, other.name]
    )
    assert os.stat(current).st_mtime > old + STALE_AFTER  # refreshed: in use
