"""A disk cache of contact tables: a run loads the table of its wheel–rail pair instead of building it again.

Building the run's :class:`~vtsim.geometry.table.ContactTable` (401 x 41 nodes of the direct trace-line search)
takes a few seconds; a study runs the same vehicle on the same track many times. :func:`cached_table` keeps each
table in a file named by a hash (:func:`table_key`) of everything the table depends on:

* the wheel and rail profiles as the pair holds them (every field: points, smoothing, flange back, inclination,
  name), the rail already canted into the track;
* the pair's parameters (nominal radius, gauge, back-to-back distance, rail inclination, strips, search step,
  flange angle, gauge depth: every argument of :class:`~vtsim.geometry.pair.WheelRailPair`);
* the grid of the table;
* the source of the code that computes it (:mod:`vtsim.geometry` and :mod:`vtsim.profiles.profile`) and the
  numpy and scipy versions.

A change of any of them gives another file, so a stale table is never read. The files live in
``$VTSIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/vtsim``, else ``~/.cache/vtsim`` (:func:`cache_dir`). A file is
written to a temporary name and renamed into place, so runs of a study that start together (and may build the
same table at the same time) never read a half-written file; a file that cannot be read (truncated, corrupt, of
another format) is built again and replaced. The least recently used tables are deleted when the folder holds
more than ``VTSIM_CACHE_MAX_MB`` megabytes (default :data:`DEFAULT_MAX_MB`); ``vtsim cache clear`` empties it and
``VTSIM_TABLE_CACHE=0`` turns the cache off.
"""
from __future__ import annotations

import dataclasses
import hashlib
import inspect
import json
import os
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from vtsim.geometry.table import _FORMAT, _PACK, ContactTable

#: Version of the cache files' layout (part of every key).
CACHE_FORMAT = "vtsim.table_cache.v1"
#: Default size limit of the cache folder, MB (a table of the run's grid is about 72 MB).
DEFAULT_MAX_MB = 2000.0
_PREFIX = "contact-table-"
_SUFFIX = ".npz"

#: Sources whose content is part of every key: the code that builds a table from the two profiles.
CODE_SOURCES = ("geometry", "profiles/profile.py")


def cache_dir() -> Path:
    """The folder of vtsim's cache files: ``$VTSIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/vtsim``, else
    ``~/.cache/vtsim``."""
    explicit = os.environ.get("VTSIM_CACHE_DIR", "").strip()
    if explicit:
        return Path(explicit).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME", "").strip()
    if xdg:
        return Path(xdg).expanduser() / "vtsim"
    return Path.home() / ".cache" / "vtsim"


def enabled() -> bool:
    """False when ``VTSIM_TABLE_CACHE`` is ``0`` (or ``no``, ``false``, ``off``)."""
    return os.environ.get("VTSIM_TABLE_CACHE", "1").strip().lower() not in ("0", "no", "false", "off")


def max_bytes() -> int:
    """The size limit of the cache folder (``VTSIM_CACHE_MAX_MB``, default :data:`DEFAULT_MAX_MB`), bytes."""
    raw = os.environ.get("VTSIM_CACHE_MAX_MB", "").strip()
    try:
        mb = float(raw) if raw else DEFAULT_MAX_MB
    except ValueError:
        warnings.warn(f"VTSIM_CACHE_MAX_MB={raw!r} is not a number of megabytes; using {DEFAULT_MAX_MB:g}",
                      stacklevel=2)
        mb = DEFAULT_MAX_MB
    return int(max(mb, 0.0) * 1e6)


def _code_hash() -> str:
    from vtsim._jit import sources_hash

    return sources_hash(CODE_SOURCES)


_CODE_HASH: str | None = None
# The process's umask (read once, on import: setting it back and forth later could race with other threads).
_UMASK = os.umask(0o022)
os.umask(_UMASK)


def _update(h, value) -> None:
    """Feed ``value`` into the hash ``h`` unambiguously: dtype, shape and bytes of an array, else type and repr
    (the repr of a float is the shortest string that reads back as the same float)."""
    if isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        h.update(f"array {a.dtype.str} {a.shape}|".encode())
        h.update(a.tobytes())
    else:
        h.update(f"{type(value).__name__} {value!r}|".encode())


def _profile_items(profile):
    # the public fields; the private ones (the spline) are computed from them
    return [(f.name, getattr(profile, f.name)) for f in dataclasses.fields(profile) if not f.name.startswith("_")]


def table_key(pair, dy_range, n_dy, yaw_range, n_yaw, *, roll_range=None, n_roll=1, chunk=2000) -> str:
    """Hex SHA-256 of everything the contact table of ``pair`` on this grid depends on (see the module docstring).

    Parameters
    ----------
    pair : WheelRailPair
    dy_range, n_dy, yaw_range, n_yaw, roll_range, n_roll, chunk
        The arguments of :meth:`ContactTable.build <vtsim.geometry.table.ContactTable.build>`.

    Returns
    -------
    str
    """
    global _CODE_HASH
    if _CODE_HASH is None:
        _CODE_HASH = _code_hash()
    import scipy

    from vtsim.geometry.pair import WheelRailPair

    h = hashlib.sha256()
    for item in (CACHE_FORMAT, _FORMAT, _PACK, _CODE_HASH, np.__version__, scipy.__version__):
        _update(h, item)
    for side in ("wheel", "rail"):
        for name, value in _profile_items(getattr(pair, side)):
            _update(h, f"{side}.{name}")
            _update(h, value)
    # every argument of the pair besides the profiles, by the name under which the pair keeps it
    for name in inspect.signature(WheelRailPair.__init__).parameters:
        if name in ("self", "wheel", "rail"):
            continue
        _update(h, f"pair.{name}")
        _update(h, getattr(pair, name))
    grid = dict(dy_range=tuple(map(float, dy_range)), n_dy=int(n_dy), yaw_range=tuple(map(float, yaw_range)),
                n_yaw=int(n_yaw), roll_range=None if roll_range is None else tuple(map(float, roll_range)),
                n_roll=int(n_roll), chunk=int(chunk))
    for name, value in grid.items():
        _update(h, f"grid.{name}")
        _update(h, value)
    return h.hexdigest()


def table_path(key: str) -> Path:
    """The cache file of the table with hash ``key``."""
    return cache_dir() / f"{_PREFIX}{key}{_SUFFIX}"


def _read(path: Path, key: str) -> ContactTable:
    with np.load(path, allow_pickle=False) as z:
        if str(z["key"]) != key:
            raise ValueError("the file holds another table")
        meta = json.loads(str(z["meta"]))
        arrays = {k: z[k] for k in ("dy", "yaw", "roll", "packed", "strips")}
    n_nodes = arrays["dy"].size * arrays["yaw"].size * arrays["roll"].size
    if arrays["packed"].shape[0] != n_nodes or arrays["strips"].shape[0] != n_nodes:
        raise ValueError("the arrays do not match the grid")
    return ContactTable(arrays["dy"], arrays["yaw"], arrays["roll"], arrays["packed"], arrays["strips"], meta)


def _write(path: Path, key: str, table: ContactTable) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            # mkstemp makes the file private; a folder shared by a group (VTSIM_CACHE_DIR) needs the umask's mode
            os.fchmod(f.fileno(), 0o666 & ~_UMASK)
            # uncompressed: loading is a plain read, 0.13 s for the run's table of 72 MB; compressed it would be
            # 21 MB but take 0.5 s to load and 2 s more to write
            np.savez(f, key=np.array(key), meta=np.array(json.dumps(table.meta)), dy=table.dy, yaw=table.yaw,
                     roll=table.roll, packed=table._packed, strips=table._strips)
        os.replace(tmp, path)  # atomic: a concurrent reader sees the old file or the complete new one
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def cached_table(pair, dy_range, n_dy, yaw_range, n_yaw, *, roll_range=None, n_roll=1, chunk=2000,
                 use_cache: bool | None = None) -> ContactTable:
    """The contact table of ``pair`` on this grid: from the cache when it holds it, else built (and stored).

    Parameters
    ----------
    pair : WheelRailPair
    dy_range, n_dy, yaw_range, n_yaw, roll_range, n_roll, chunk
        As for :meth:`ContactTable.build <vtsim.geometry.table.ContactTable.build>`.
    use_cache : bool, optional
        Read and write the cache; default: unless ``VTSIM_TABLE_CACHE=0``.

    Returns
    -------
    ContactTable
        Equal, array for array, to ``ContactTable.build(pair, ...)``.

    Notes
    -----
    A cache that cannot be read or written (no space, no permission) only costs the build: the run goes on with
    the table it built, with a warning.
    """
    build = lambda: ContactTable.build(pair, dy_range, n_dy, yaw_range, n_yaw, roll_range=roll_range,  # noqa: E731
                                       n_roll=n_roll, chunk=chunk)
    from vtsim.geometry.pair import WheelRailPair

    # the key covers the parameters and the code of WheelRailPair itself, not those of a subclass or look-alike
    if not (enabled() if use_cache is None else use_cache) or type(pair) is not WheelRailPair:
        return build()
    key = table_key(pair, dy_range, n_dy, yaw_range, n_yaw, roll_range=roll_range, n_roll=n_roll, chunk=chunk)
    try:
        path = table_path(key)
    except RuntimeError as exc:  # no home folder to put the cache in
        warnings.warn(f"vtsim: the contact table is not cached ({exc}); set VTSIM_CACHE_DIR", stacklevel=2)
        return build()
    try:
        table = _read(path, key)
    except Exception:  # noqa: BLE001 - missing, unreadable, corrupt or another table: it is built (again)
        pass
    else:
        try:
            os.utime(path)  # marks it recently used, for the size limit
        except OSError:
            pass
        return table
    table = build()
    try:
        _write(path, key, table)
        prune(keep=path)
    except OSError as exc:
        warnings.warn(f"vtsim: the contact table was not cached in {path.parent} ({exc})", stacklevel=2)
    return table


def cache_files() -> list[Path]:
    """The contact table files in :func:`cache_dir`."""
    d = cache_dir()
    if not d.is_dir():
        return []
    return sorted(p for p in d.glob(f"{_PREFIX}*{_SUFFIX}") if p.is_file())


def prune(limit: int | None = None, keep: Path | None = None) -> int:
    """Delete the least recently used tables until the cache holds at most ``limit`` bytes (default
    :func:`max_bytes`), and temporary files of interrupted writes older than an hour.

    Parameters
    ----------
    limit : int, optional
        Bytes.
    keep : Path, optional
        A file that stays (the table just written).

    Returns
    -------
    int
        Number of files deleted.
    """
    limit = max_bytes() if limit is None else int(limit)
    d = cache_dir()
    if not d.is_dir():
        return 0
    deleted = 0
    now = time.time()
    for tmp in d.glob(f"{_PREFIX}*.tmp"):
        try:
            if now - tmp.stat().st_mtime > 3600.0:
                tmp.unlink()
                deleted += 1
        except OSError:
            pass
    entries = []
    for p in cache_files():
        try:
            st = p.stat()
        except OSError:
            continue
        entries.append((st.st_mtime, st.st_size, p))
    total = sum(size for _, size, _ in entries)
    for _, size, p in sorted(entries, key=lambda e: e[0]):
        if total <= limit:
            break
        if keep is not None and p == keep:
            continue
        try:
            p.unlink()
        except OSError:
            continue
        total -= size
        deleted += 1
    return deleted


def clear() -> tuple[int, int]:
    """Delete every cached contact table (and leftover temporary files).

    Returns
    -------
    (int, int)
        Number of files and bytes deleted.
    """
    d = cache_dir()
    n = size = 0
    if not d.is_dir():
        return 0, 0
    for p in [*d.glob(f"{_PREFIX}*{_SUFFIX}"), *d.glob(f"{_PREFIX}*.tmp")]:
        try:
            s = p.stat().st_size
            p.unlink()
        except OSError:
            continue
        n += 1
        size += s
    return n, size


def info() -> dict:
    """Folder, state, number of tables, their size and the limit (bytes) of the cache."""
    files = cache_files()
    size = 0
    for p in files:
        try:
            size += p.stat().st_size
        except OSError:
            pass
    return dict(folder=str(cache_dir()), enabled=enabled(), tables=len(files), bytes=size, limit=max_bytes())

