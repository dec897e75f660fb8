"""One place for the numba settings of cspace's kernels, applied before numba is imported.

Every numba kernel of the project lives in ``cspace/`` (private ``_*.py`` modules) and is compiled
with ``@njit(cache=True)``: numba writes the machine code next to the source, in
``cspace/__pycache__``. From a read-only install (a system site-packages, a container image) it
cannot; it then tries its own user-wide folder, and when that is not writable either (a read-only
or missing home) importing a kernel module fails: ``cannot cache function ...: no locator
available``. So :mod:`cspace` imports this module before anything else: when cspace's directory is
not writable and the user has not set ``NUMBA_CACHE_DIR``, it sets ``NUMBA_CACHE_DIR`` to a writable
folder of ours (:func:`cache_dir_for`).

numba reads ``NUMBA_CACHE_DIR`` when :mod:`numba.core.config` is imported, and each ``@njit(cache=True)``
picks its cache folder when its module is imported; this module therefore runs first and imports
neither numba nor scipy (start-up time). Should numba have been imported already, its configuration
is reloaded from the environment.
"""

from __future__ import annotations

import os
import sys

__all__ = ["APP_NAME", "PACKAGE_DIR", "NUMBA_CACHE_DIR", "cache_dir_for", "configure_numba_cache", "kernels_cached"]

#: The folder name under the user's cache folder.
APP_NAME = "caging-verifier"
#: Where cspace's kernel modules (and so numba's in-tree cache, ``__pycache__``) live.
PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))


def _writable_dir(path: str) -> bool:
    """Whether ``path`` can be created (if missing) and written into.

    That is, its nearest existing ancestor is a writable directory.
    """
    path = os.path.abspath(path)
    while not os.path.exists(path):
        parent = os.path.dirname(path)
        if parent == path:
            return False
        path = parent
    return os.path.isdir(path) and os.access(path, os.W_OK | os.X_OK)


def _private_temp_dir() -> str | None:
    """``<tmp>/caging-verifier-numba-<uid>``, made ours and private (0o700), or a fresh private one.

    numba's cache holds pickled code: a folder in a shared temp dir is used only if it is a real
    directory owned by this user and not writable by others (someone else could plant a cache).
    """
    import tempfile  # here, not at the top: the common case (cspace writable) never needs it (start-up)

    uid = os.getuid() if hasattr(os, "getuid") else None
    base = tempfile.gettempdir()
    path = os.path.join(base, f"{APP_NAME}-numba-{uid if uid is not None else 'user'}")
    try:
        os.makedirs(path, mode=0o700, exist_ok=True)
        st = os.lstat(path)
        if (
            os.path.isdir(path)
            and not os.path.islink(path)
            and (uid is None or st.st_uid == uid)
            and not st.st_mode & 0o022
            and os.access(path, os.W_OK | os.X_OK)
        ):
            return path
        return tempfile.mkdtemp(prefix=f"{APP_NAME}-numba-")
    except OSError:
        return None


def cache_dir_for(package_dir: str) -> str | None:
    """The folder numba should cache ``package_dir``'s kernels in, or None when numba can cache in-tree.

    None when ``package_dir/__pycache__`` is writable (or can be created): numba's own choice then
    works. Otherwise the first writable of ``$XDG_CACHE_HOME/caging-verifier/numba``,
    ``~/.cache/caging-verifier/numba`` and a private folder of the temp dir; None when none is
    (nothing better to offer).
    """
    pycache = os.path.join(package_dir, "__pycache__")
    if _writable_dir(pycache if os.path.exists(pycache) else package_dir):
        return None
    candidates = []
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg and os.path.isabs(xdg):
        candidates.append(os.path.join(xdg, APP_NAME, "numba"))
    home = os.path.expanduser("~")
    if home != "~":
        candidates.append(os.path.join(home, ".cache", APP_NAME, "numba"))
    for path in candidates:
        if _writable_dir(path):
            return path
    return _private_temp_dir()


def configure_numba_cache(package_dir: str = PACKAGE_DIR, environ=os.environ) -> str | None:
    """Set ``environ["NUMBA_CACHE_DIR"]`` to :func:`cache_dir_for` ``(package_dir)`` unless the user set it.

    An empty ``NUMBA_CACHE_DIR`` counts as unset (numba ignores it too), and so does one that cannot be
    written (numba would fail on the first kernel): ours replaces it. Returns the folder set, or None.
    """
    given = environ.get("NUMBA_CACHE_DIR")
    if given and _writable_dir(given):
        return None
    path = cache_dir_for(package_dir)
    if path is None:
        if given:  # an unwritable folder of the user's: numba's in-tree cache works, so let it use that
            del environ["NUMBA_CACHE_DIR"]
        return None
    environ["NUMBA_CACHE_DIR"] = path
    numba_config = sys.modules.get("numba.core.config")
    if numba_config is not None and environ is os.environ:  # numba came first: make it re-read the environment
        numba_config.reload_config()
    return path


#: The cache folder this import set (None: numba's default, or the user's own NUMBA_CACHE_DIR).
NUMBA_CACHE_DIR = configure_numba_cache()


def kernels_cached(package_dir: str = PACKAGE_DIR, environ=os.environ) -> bool:
    """Whether numba's cache holds compiled kernels of ``package_dir`` (else the first check compiles them).

    Looks for numba's index files (``*.nbi``) of the main kernel module, in ``__pycache__`` or under
    ``NUMBA_CACHE_DIR``; a guess for a notice only (a stale cache counts as cached).
    """
    folders = [os.path.join(package_dir, "__pycache__")]
    if environ.get("NUMBA_CACHE_DIR"):
        folders.append(environ["NUMBA_CACHE_DIR"])
    for folder in folders:
        for _, _, files in os.walk(folder):
            if any(f.startswith("_kernels.") and f.endswith(".nbi") for f in files):
                return True
    return False
