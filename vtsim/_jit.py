"""The one decorator of vtsim's compiled kernels, and a numba disk cache that cannot go stale across files.

Every compiled kernel of vtsim is declared with :func:`kernel` (``numba.njit`` with the project's options and
``cache=True``). numba's on-disk cache checks only the source file of the function it compiled: a kernel that
calls a kernel of another module keeps the machine code of the old callee after that module was edited, and
silently computes with it (a known limitation of numba, its GitHub report no. 1833). vtsim therefore stamps the cache of every kernel with one hash of
*all* the source files of the package that hold kernels (:data:`KERNEL_PACKAGES`): editing any of them recompiles
every kernel on the next import (about 40 s), so a developer can never run stale machine code.

Set ``NUMBA_DISABLE_JIT=1`` to run the very same kernels as plain Python (slow, but every line can be stepped
through in a debugger).
"""
from __future__ import annotations

import hashlib
import os
from functools import lru_cache
from pathlib import Path

try:
    import numba
    from numba.core import caching as _caching
except ImportError:  # numba is a dependency; the error names it where a kernel is first declared
    numba = None
    _caching = None

#: Sub-packages (and modules) of vtsim whose source files make up the stamp of every compiled kernel.
KERNEL_PACKAGES = ("contact", "engine", "geometry", "track/rail_tables.py", "_jit.py")

_ROOT = Path(__file__).resolve().parent

#: Options of every kernel: cached on disk, numpy's error model (division by zero gives inf/nan as in numpy,
#: no exceptions), the GIL released.
JIT_OPTIONS = dict(cache=True, error_model="numpy", nogil=True)


@lru_cache(maxsize=1)
def source_stamp() -> str:
    """SHA-256 of the source of every kernel module of vtsim (file names and contents, sorted)."""
    h = hashlib.sha256()
    for entry in KERNEL_PACKAGES:
        path = _ROOT / entry
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for f in files:
            h.update(str(f.relative_to(_ROOT)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def _is_vtsim_source(py_file: str) -> bool:
    try:
        return Path(py_file).resolve().is_relative_to(_ROOT)
    except (OSError, ValueError):
        return False


if _caching is not None:
    _IMPL = getattr(_caching, "CacheImpl", None) or getattr(_caching, "_CacheImpl")

    class PackageStampLocator:
        """A numba cache locator for vtsim's kernels: numba's own locator with the package-wide stamp.

        It wraps the locator numba would have chosen (the ``__pycache__`` next to the file, ``NUMBA_CACHE_DIR``
        or the user-wide cache), so the cache lives where numba's documentation says; only the source stamp,
        which decides whether the cached machine code is fresh, covers all kernel files.
        """

        def __init__(self, inner):
            self._inner = inner

        def __getattr__(self, name):
            return getattr(self._inner, name)

        def get_source_stamp(self):
            return ("vtsim", source_stamp(), self._inner.get_source_stamp())

        @classmethod
        def from_function(cls, py_func, py_file):
            if not _is_vtsim_source(py_file):
                return None
            for other in _IMPL._locator_classes:
                if other is cls:
                    continue
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner)
            return None

    if PackageStampLocator not in _IMPL._locator_classes:
        _IMPL._locator_classes.insert(0, PackageStampLocator)


def kernel(func=None, **options):
    """Compile ``func`` with numba (``njit``) and the options of :data:`JIT_OPTIONS`.

    Usable as ``@kernel`` or ``@kernel(inline="always")``.
    """
    if numba is None:
        raise ImportError("vtsim needs numba for its contact kernels: pip install numba")
    opts = {**JIT_OPTIONS, **options}
    if func is None:
        return lambda f: numba.njit(**opts)(f)
    return numba.njit(**opts)(func)


def jit_disabled() -> bool:
    """True when ``NUMBA_DISABLE_JIT`` asks numba to run the kernels as Python."""
    return os.environ.get("NUMBA_DISABLE_JIT", "0").strip() not in ("", "0")
