"""A read-only install: numba caches cspace's kernels in a user folder instead of failing on import.

numba writes the compiled code of an ``@njit(cache=True)`` kernel next to its source; when that
folder and numba's user-wide cache folder are both unwritable, importing the kernel's module raises
``cannot cache function ...: no locator available``. :mod:`cspace.config` (imported first by
:mod:`cspace`) then sets ``NUMBA_CACHE_DIR`` to a writable folder.

Root ignores permission bits, so ``chmod`` alone proves nothing when the tests run as root. The
end-to-end test therefore also runs its subprocess under a simulated read-only file system: the
calls by which numba and :mod:`cspace.config` probe and create folders (``os.access``,
``os.makedirs``, ``tempfile.TemporaryFile``) are refused under the copied packages and the fake
home, as the kernel refuses them without root. A control run with :mod:`cspace.config` stubbed out
must fail, so the simulation really reproduces the failure.
"""

import os
import shutil
import stat
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import pytest

from cspace import config
from tests.helpers import REPO

PACKAGES = ("cspace", "conditions", "verify")


def _deny_writes_under(monkeypatch, *roots):
    """Make ``config``'s writability probe see every folder under ``roots`` as read-only."""
    roots = [os.path.abspath(r) for r in roots]
    real = os.access

    def access(path, mode, *args, **kwargs):
        p = os.path.abspath(path)
        if mode & os.W_OK and any(p == r or p.startswith(r + os.sep) for r in roots):
            return False
        return real(path, mode, *args, **kwargs)

    monkeypatch.setattr(config.os, "access", access)


def test_writable_package_needs_nothing(tmp_path):
    """Numba can cache in-tree: no folder is proposed."""
    assert config.cache_dir_for(str(tmp_path)) is None


def test_readonly_package_uses_the_user_cache(tmp_path, monkeypatch):
    pkg = tmp_path / "site" / "cspace"
    pkg.mkdir(parents=True)
    pkg.chmod(0o555)
    _deny_writes_under(monkeypatch, pkg)  # also when root ignores the mode
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    try:
        assert config.cache_dir_for(str(pkg)) == str(tmp_path / "xdg" / "caging-verifier" / "numba")
        monkeypatch.delenv("XDG_CACHE_HOME")
        monkeypatch.setenv("HOME", str(tmp_path / "home"))
        assert config.cache_dir_for(str(pkg)) == str(tmp_path / "home" / ".cache" / "caging-verifier" / "numba")
    finally:
        pkg.chmod(0o755)


def test_readonly_package_and_home_fall_back_to_a_private_temp_dir(tmp_path, monkeypatch):
    pkg = tmp_path / "site" / "cspace"
    pkg.mkdir(parents=True)
    home = tmp_path / "home"
    home.mkdir()
    _deny_writes_under(monkeypatch, pkg, home)
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.setenv("XDG_CACHE_HOME", str(home / ".cache"))
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))  # cspace.config imports tempfile where it needs it
    got = Path(config.cache_dir_for(str(pkg)))
    assert got.parent == tmp and got.name.startswith("caging-verifier-numba-")
    assert stat.S_IMODE(got.stat().st_mode) & 0o077 == 0
    # A folder of that name that others can write is not trusted (a planted cache): a fresh one instead.
    got.chmod(0o777)
    other = Path(config.cache_dir_for(str(pkg)))
    assert other != got and other.parent == tmp and stat.S_IMODE(other.stat().st_mode) & 0o077 == 0


def test_users_numba_cache_dir_is_kept(tmp_path, monkeypatch):
    pkg = tmp_path / "cspace"
    pkg.mkdir()
    _deny_writes_under(monkeypatch, pkg)
    env = {"NUMBA_CACHE_DIR": "/somewhere/of/mine"}
    assert config.configure_numba_cache(str(pkg), env) is None
    assert env == {"NUMBA_CACHE_DIR": "/somewhere/of/mine"}
    env = {}
    assert config.configure_numba_cache(str(pkg), env) == env["NUMBA_CACHE_DIR"]


# The subprocess: a read-only file system under READONLY (see the module docstring), then the script.
_PRELUDE = textwrap.dedent("""
    import os, sys, tempfile
    READONLY = [os.path.abspath(p) for p in sys.argv[1].split(os.pathsep)]

    def _denied(path):
        p = os.path.abspath(os.fspath(path))
        return any(p == r or p.startswith(r + os.sep) for r in READONLY)

    _access, _makedirs, _tempfile = os.access, os.makedirs, tempfile.TemporaryFile

    def access(path, mode, *a, **k):
        return False if mode & os.W_OK and _denied(path) else _access(path, mode, *a, **k)

    def makedirs(name, mode=0o777, exist_ok=False):
        if _denied(name) and not os.path.isdir(name):
            raise PermissionError(13, "Read-only file system (simulated)", name)
        return _makedirs(name, mode, exist_ok)

    def TemporaryFile(*a, dir=None, **k):
        if dir is not None and _denied(dir):
            raise PermissionError(13, "Read-only file system (simulated)", dir)
        return _tempfile(*a, dir=dir, **k)

    os.access, os.makedirs, tempfile.TemporaryFile = access, makedirs, TemporaryFile
    if sys.argv[2] == "without-fix":
        import types
        sys.modules["cspace.config"] = types.ModuleType("cspace.config")
""")

_SCRIPT = textwrap.dedent("""
    import numpy as np
    import cspace
    assert cspace.__file__.startswith(READONLY[0]), cspace.__file__
    import cspace._kernels, cspace._jaw_kernels, cspace._loop_kernels, cspace.nbar  # every kernel module
    import cspace.nbar_search, cspace.paths, cspace._refine_kernels, verify.kinds.polygon.refine, verify.cli
    from types import SimpleNamespace
    from cspace.clearance import FREE
    from cspace.paths import escape_path
    grid = SimpleNamespace(xs=np.arange(3.0), ys=np.arange(3.0), thetas_deg=np.arange(4) * 90.0, cell_deg=90.0,
                           period_deg=360.0)
    assert escape_path(np.full((3, 3, 4), FREE), grid, (1, 1, 0)) is not None  # compiles _bfs, caches it
    print("CACHE", os.environ["NUMBA_CACHE_DIR"])
""")


@pytest.fixture
def readonly_site(tmp_path):
    """Copies of the packages, read-only (for root the permission bits are ignored: see the docstring)."""
    site = tmp_path / "site"
    for name in PACKAGES:
        shutil.copytree(REPO / name, site / name, ignore=shutil.ignore_patterns("__pycache__"))
    paths = sorted(site.rglob("*"), reverse=True) + [site]
    for p in paths:
        p.chmod(0o555 if p.is_dir() else 0o444)
    yield site
    for p in paths:
        p.chmod(0o755 if p.is_dir() else 0o644)


def _run(site, tmp_path, mode):
    home = tmp_path / "home"
    home.mkdir(exist_ok=True)
    tmp = tmp_path / "tmp"
    tmp.mkdir(exist_ok=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_") and k != "PYTHONPATH"}
    env.update(HOME=str(home), XDG_CACHE_HOME=str(home / ".cache"), TMPDIR=str(tmp), PYTHONDONTWRITEBYTECODE="1")
    return subprocess.run(
        [sys.executable, "-c", _PRELUDE + _SCRIPT, os.pathsep.join([str(site), str(home)]), mode],
        cwd=site,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_kernels_import_and_cache_from_a_readonly_install(readonly_site, tmp_path):
    control = _run(readonly_site, tmp_path, "without-fix")
    assert control.returncode != 0 and "no locator available" in control.stderr, (
        "the simulated read-only install no longer reproduces numba's failure:\n" + control.stderr[-2000:]
    )
    out = _run(readonly_site, tmp_path, "with-fix")
    assert out.returncode == 0, out.stderr[-3000:]
    cache = Path(out.stdout.split("CACHE ", 1)[1].strip())
    assert cache.parent == tmp_path / "tmp" and cache.name.startswith("caging-verifier-numba-")
    assert any(cache.rglob("_path_kernels._bfs*.nbi")), sorted(map(str, cache.rglob("*")))
