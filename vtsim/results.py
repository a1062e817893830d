"""Results of a run: time histories with units, contact patches and metadata, in one self-describing file.

File format
-----------
One HDF5 file (``.h5``, written with h5py: chunked, compressed, self-describing, readable from Matlab, pandas and
any language with an HDF5 library):

* root attributes ``format = "vtsim-results"`` and ``format_version = 2``, ``n_steps`` and ``status``;
* dataset ``metadata``: one JSON string (scenario, parameter values, versions, status, units and labels);
* datasets ``time`` (s) and ``distance`` (m), shape ``(n_steps,)``;
* one group per channel group (``contact``, ``wheel``, ``body``) holding one dataset per quantity, shape
  ``(n_steps, n_items)`` (channel ``contact.normal_force`` is dataset ``contact/normal_force``);
* group ``patch`` with the contact patch distributions, where stored (see below).

Every dataset carries its SI unit as attribute ``units``; the datasets of a group carry the item labels as
attribute ``labels`` (the group too). Datasets are chunked along time (chunks of about 256 kB) and compressed
with gzip level 4 and the shuffle filter, so reading one channel or a window of samples reads only those chunks.
Measured on the main job's file (18 s at 1 ms, the leading wheelset's patches every 10th step in the curve):
17 MB, against 20 MB with lzf and shuffle, 29 MB with gzip without shuffle and 16 MB with gzip level 6, at the
same read time (5-10 ms for ``contact.normal_force``); gzip is built into every HDF5 library (Matlab's too), lzf
only into h5py.

Number types: ``time``, ``distance`` and ``body.s`` are float64 (a track position of some kilometres resolved to
the micrometre needs more than float32's 7 significant digits). Every other channel is stored as float32: forces
(N), creepages, spin, contact positions on the profiles, semi-axes, rolling radii (m), angles (rad), pressures
(Pa), displacements of the bodies from the track centre line: their magnitudes over their resolution stay well
within 7 digits, and they are computed from inputs (profiles, parameters) known to far fewer. ``contact.active``
and ``contact.kind`` are stored as int8. :meth:`Results.load` gives the channels back as float64 arrays; patch
distributions keep float32 (their size matters, their accuracy is that of the contact grid).

Reading a file without vtsim (h5py and numpy, and pandas)::

    import json
    import h5py
    import pandas as pd

    with h5py.File("run.h5", "r") as f:
        assert f.attrs["format"] == "vtsim-results"
        meta = json.loads(f["metadata"][()])                  # scenario, parameter values, versions, status
        t = f["time"][:]                                      # (n_steps,), s
        Q = f["contact/normal_force"]                         # a dataset, shape (n_steps, n_contacts)
        print(Q.attrs["units"], list(Q.attrs["labels"]))      # N ['ws1.left.0', ...]
        first_second = Q[: int(1.0 / (t[1] - t[0]))]          # reads only the chunks of that window
        frame = pd.DataFrame(f["wheel/Q"][:], index=t, columns=list(f["wheel/Q"].attrs["labels"]))
    print(frame.max())                                        # the largest wheel load of each wheel, N

In Matlab, ``h5read("run.h5", "/wheel/Q")`` gives the transpose (``n_items x n_steps``: HDF5 stores row-major).

Older files in NumPy's ``.npz`` format are read as before, and a results file whose name ends in ``.npz`` is still
written in that format.

Channel naming
--------------
``time`` (s) and ``distance`` (m, travelled along the track by the vehicle reference point) have shape
``(n_steps,)``. Every other channel is ``group.quantity`` with shape ``(n_steps, n_items)``; the labels of the
items of a group are ``metadata["labels"][group]``:

* ``contact.*`` per contact slot that was in contact at least once during the run (the others are not stored;
  label ``"ws1.left.0"``, the wheel and its slot: 0 tread, 1 flange, 2 flange back): ``normal_force``,
  ``force_x``, ``force_y``, ``spin_moment``, ``Y`` and ``Q`` (lateral and vertical force of the wheel on the rail
  in the track frame), ``creepage_x``, ``creepage_y``, ``spin``, ``y_wheel``, ``y_rail``, ``z_rail`` (contact
  position on the profiles), ``contact_angle``, ``rolling_radius``, ``semi_axis_a``, ``semi_axis_b``,
  ``peak_pressure``, ``friction``, ``speed``, ``active`` (1 where in contact), ``kind`` (0 tread, 1 flange,
  2 flange back).
* ``wheel.*`` per wheel (label ``"ws1.left"``): ``Y``, ``Q``, ``Y_over_Q``, ``unloading`` (1 - Q/Q_static),
  ``lift``, ``lateral_displacement``.
* ``body.*`` per body (label ``"carbody"``, ``"bogie1"``, ``"ws1"``): ``s`` (track position), ``y``, ``z``,
  ``roll``, ``pitch``, ``yaw`` in the track-following frame.

Contact patch distributions, where asked (scenario keys ``[output] patch_every``, ``patch_distance``,
``patch_wheels``), are stored as ``patch.<field>`` arrays of shape ``(n_saved, n_patch_slots, ...)`` (the fields
of :class:`vtsim.contact.patch.PatchSet`), with the saved step indices in ``patch.step`` and the contact slots they
belong to in ``patch.slot`` (indices into the ``contact`` labels; :attr:`Results.patch_labels` names them).

Lazy reading
------------
:meth:`Results.load` of an HDF5 file reads the metadata and the ``time`` and ``distance`` columns only; a channel
is read when it is first asked for (``results["wheel.Q"]``, then kept), one item of it with
``results.channel("wheel.Q", "ws1.right")``, and a patch step with :meth:`Results.patch_set`. A stretch of the run
is :meth:`Results.window` (by distance or time): a `Results` of those samples that reads only their chunks::

    curve = Results.load("run.h5").window(distance=(110.0, 230.0))
    curve["wheel.Y_over_Q"].max()
"""
from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# vtsim.contact (the patch type) is imported where a patch is built: reading a file's channels does not load the
# contact package and its compiled kernels (about 2 s)

METADATA_KEY = "__metadata__"
#: Value of the root attribute ``format`` of a vtsim results file, and the version of its layout.
FORMAT = "vtsim-results"
FORMAT_VERSION = 2
#: Suffixes written as HDF5.
HDF5_SUFFIXES = (".h5", ".hdf5")
#: Channels whose values need float64 in the file (magnitude over resolution beyond float32's 7 digits).
FLOAT64_CHANNELS = frozenset({"time", "distance", "body.s"})
#: Channels of small integers, stored as int8.
INT8_CHANNELS = frozenset({"contact.active", "contact.kind"})
#: gzip level of the datasets (with the shuffle filter).
COMPRESSION_LEVEL = 4
#: Target size of one chunk, bytes: large enough that a whole channel reads in few chunks, small enough that a
#: window of a few seconds does not read much more than itself.
CHUNK_BYTES = 256 * 1024

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
_ZIP_SIGNATURE = b"PK\x03\x04"


def _h5py():
    try:
        import h5py
    except ImportError:  # h5py is a dependency of vtsim; say so where it is needed
        raise ImportError("vtsim results files are HDF5: pip install h5py") from None
    return h5py


def _dataset_path(name: str) -> str:
    """HDF5 path of a channel or patch array: ``"contact.normal_force"`` -> ``"contact/normal_force"``."""
    return name.replace(".", "/", 1)


class _FileArrays(Mapping):
    """Channels (or patch arrays) of an HDF5 results file, read on first access and then kept.

    The file is opened for each read: no handle stays open, so the file is not locked and can be written over (by
    :meth:`Results.save` of this very object too); a read after it was replaced by another run's file is refused
    (:meth:`_Store.open`). ``rows`` restricts every array to a range of its first axis (a window of samples).
    """

    def __init__(self, store, names, rows=slice(None), as_float64=True):
        self._store = store
        self._names = list(names)
        self._rows = rows
        self._float64 = as_float64
        self._cache: dict = {}

    def __iter__(self):
        return iter(self._names)

    def __len__(self):
        return len(self._names)

    def __contains__(self, name):
        return name in self._names

    def __getitem__(self, name):
        if name not in self._names:
            raise KeyError(name)
        if name not in self._cache:
            self._cache[name] = self.read(name)
        return self._cache[name]

    def read(self, name, index=()):
        """Array ``name`` (its window), or ``[rows][index]`` of it, from the file (not cached)."""
        if name in self._cache:
            return self._cache[name][(slice(None), *index)] if index else self._cache[name]
        with self._store.open() as f:
            data = f[_dataset_path(name)][(self._rows, *index)]
        return _from_file(name, data, self._float64)

    def window(self, rows: slice) -> "_FileArrays":
        start = (self._rows.start or 0) + rows.start
        return _FileArrays(self._store, self._names, slice(start, start + (rows.stop - rows.start)), self._float64)


def _from_file(name, data, as_float64):
    if name == "patch.stick":
        return np.asarray(data, dtype=bool)
    if as_float64 and np.issubdtype(np.asarray(data).dtype, np.number) and not name.startswith("patch."):
        return np.asarray(data, dtype=float)
    return np.asarray(data)


@dataclass
class _Store:
    """Where a lazily read `Results` reads from, and the identity of the run that wrote it."""

    path: Path
    run_id: str

    def open(self):
        h5py = _h5py()
        f = h5py.File(self.path, "r")
        if str(f.attrs.get("run_id", "")) != self.run_id:
            f.close()
            raise ValueError(f"{self.path}: the results file was replaced by another one since it was loaded; "
                             "load it again")
        return f


@dataclass
class Results:
    """Time histories of a run, with units, labels and metadata.

    Parameters
    ----------
    time : ndarray, s
        Output times, shape ``(n_steps,)``.
    channels : dict of str to ndarray
        ``"group.quantity"`` to arrays of shape ``(n_steps, n_items)`` (or ``(n_steps,)`` for ``distance``).
    units : dict of str to str
        Unit of each channel (SI), e.g. ``{"contact.normal_force": "N"}``.
    labels : dict of str to list of str
        Item labels of each group, e.g. ``{"contact": ["ws1.left.0", ...]}``.
    metadata : dict
        Anything JSON-serialisable: scenario, parameter values, versions, status of the run.
    patches : dict of str to ndarray, optional
        ``"patch.<field>"`` arrays of shape ``(n_saved, n_patch_slots, ...)``, ``"patch.step"`` (n_saved,) and
        ``"patch.slot"`` (n_patch_slots,: indices into ``labels["contact"]``; all contact slots when left out).

    A `Results` read by :meth:`load` from an HDF5 file holds lazy mappings in ``channels`` and ``patches``: an
    array is read from the file when it is first asked for.
    """

    time: np.ndarray
    channels: Mapping = field(default_factory=dict)
    units: dict = field(default_factory=dict)
    labels: dict = field(default_factory=dict)
    metadata: dict = field(default_factory=dict)
    patches: Mapping = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.time
        try:
            return self.channels[name]
        except KeyError:
            raise KeyError(f"Results has no channel {name!r}; available: {sorted(self.channels)}") from None

    def __contains__(self, name: str) -> bool:
        return name == "time" or name in self.channels

    @property
    def n_steps(self) -> int:
        """Number of output steps."""
        return int(len(self.time))

    @property
    def status(self) -> str:
        """``"completed"`` or the reason the run stopped early."""
        return str(self.metadata.get("status", "completed"))

    def group_labels(self, group: str) -> list[str]:
        """Item labels of a channel group (``"contact"``, ``"wheel"``, ``"body"``)."""
        return list(self.labels.get(group, []))

    def channel(self, name: str, label: str | None = None) -> np.ndarray:
        """One channel, or the column of one item when ``label`` is given (read alone from a loaded file)."""
        if label is None:
            return self[name]
        if name not in self:
            self[name]  # raises with the available channels
        group = name.split(".", 1)[0]
        labels = self.group_labels(group)
        if label not in labels:
            raise KeyError(f"no item {label!r} in group {group!r}; available: {labels}")
        j = labels.index(label)
        if isinstance(self.channels, _FileArrays):
            return self.channels.read(name, (j,))
        return self[name][:, j]

    def window(self, distance=None, time=None) -> "Results":
        """The samples of a stretch of the run, as a `Results` (lazy on a loaded file: only their chunks are read).

        Parameters
        ----------
        distance : (float, float), m, optional
            Range of the ``distance`` channel (inclusive).
        time : (float, float), s, optional
            Range of ``time`` (inclusive). Exactly one of ``distance`` and ``time``.

        Returns
        -------
        Results
            With the channels, and the saved patch steps, of the samples in the range (``patch.step`` counted
            from the window's first sample); ``metadata["window"]`` says which samples of the run they are.
        """
        if (distance is None) == (time is None):
            raise ValueError("Results.window: give exactly one of distance=(from, to) in m or time=(from, to) in s")
        key, bounds = ("distance", distance) if distance is not None else ("time", time)
        try:
            lo, hi = (float(v) for v in bounds)
        except (TypeError, ValueError):
            raise ValueError(f"Results.window: {key}={bounds!r}, expected two numbers (from, to)") from None
        if not hi >= lo:
            raise ValueError(f"Results.window: {key}=({lo:g}, {hi:g}), expected from <= to")
        axis = np.asarray(self[key], dtype=float)
        inside = np.flatnonzero((axis >= lo) & (axis <= hi))
        start, stop = (int(inside[0]), int(inside[-1]) + 1) if inside.size else (0, 0)
        rows = slice(start, stop)
        if isinstance(self.channels, _FileArrays):
            channels = self.channels.window(rows)
        else:
            channels = {k: np.asarray(v)[rows] for k, v in self.channels.items()}
        patches = self.patches
        if self.n_saved_patches:
            step = np.asarray(self.patches["patch.step"], dtype=int)
            k0, k1 = np.searchsorted(step, start), np.searchsorted(step, stop)
            keep = slice(int(k0), int(k1))
            if isinstance(self.patches, _PatchArrays):
                patches = self.patches.window(keep, start)
            else:
                patches = {k: (np.asarray(v)[keep] if k not in ("patch.slot", "patch.step") else v)
                            for k, v in self.patches.items()}
                patches["patch.step"] = step[keep] - start
        meta = dict(self.metadata)
        meta["window"] = {key: [lo, hi], "first_sample": start, "samples": stop - start}
        return Results(time=np.asarray(self.time)[rows], channels=channels, units=dict(self.units),
                       labels={k: list(v) for k, v in self.labels.items()}, metadata=meta, patches=patches)

    # ----------------------------------------------------------------------------------------------- patches
    @property
    def n_saved_patches(self) -> int:
        """Number of output steps at which full patch distributions were stored."""
        step = self.patches.get("patch.step")
        return 0 if step is None else int(len(step))

    @property
    def patch_slots(self) -> np.ndarray:
        """Indices (into the ``contact`` labels) of the contact slots whose patches are stored."""
        slot = self.patches.get("patch.slot")
        if slot is not None:
            return np.asarray(slot, dtype=int)
        if not self.n_saved_patches:
            return np.zeros(0, dtype=int)
        first = next(v for k, v in self.patches.items() if k not in ("patch.step", "patch.slot"))
        return np.arange(np.shape(first)[1])

    @property
    def patch_labels(self) -> list[str]:
        """Labels of the contact slots whose patches are stored (the patches of :meth:`patch_set`, in order)."""
        labels = self.group_labels("contact")
        return [labels[j] if j < len(labels) else str(j) for j in self.patch_slots]

    def patch_arrays(self, k: int) -> dict:
        """The ``patch.<field>`` arrays of saved patch step ``k`` (0-based), shape ``(n_patch_slots, ...)``."""
        if not 0 <= k < self.n_saved_patches:
            raise IndexError(f"saved patch step {k} out of range 0..{self.n_saved_patches - 1}")
        if isinstance(self.patches, _PatchArrays):
            return self.patches.step_arrays(k)
        return {key: np.asarray(value[k]) for key, value in self.patches.items()
                if key not in ("patch.step", "patch.slot")}

    def patch_set(self, k: int):
        """The :class:`vtsim.contact.patch.PatchSet` of the stored contact slots (:attr:`patch_labels`) at saved
        patch step ``k``."""
        from vtsim.contact.patch import PatchSet

        return PatchSet.from_arrays(self.patch_arrays(k))

    # ------------------------------------------------------------------------------------------------- files
    def save(self, path) -> Path:
        """Write one results file; returns the path.

        ``.h5`` (or ``.hdf5``) is HDF5, the format of the module docstring; ``.npz`` the NumPy archive of earlier
        versions; any other suffix (or none) is replaced by ``.h5``.
        """
        path = Path(path)
        if path.suffix.lower() not in (*HDF5_SUFFIXES, ".npz"):
            path = path.with_suffix(".h5")
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = dict(self.metadata)
        meta["units"] = dict(self.units)
        meta["labels"] = {k: list(v) for k, v in self.labels.items()}
        channels = {name: np.asarray(self.channels[name]) for name in self.channels}
        patches = {name: np.asarray(self.patches[name]) for name in self.patches}
        if patches and "patch.slot" not in patches:
            patches["patch.slot"] = self.patch_slots
        # written next to the target and moved over it when complete: an interrupted save leaves no half file,
        # and a file this Results was lazily loaded from is read to the end before it is replaced
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        try:
            if path.suffix.lower() == ".npz":
                _write_npz(tmp, self.time, channels, patches, meta)
            else:
                _write_hdf5(tmp, np.asarray(self.time), channels, patches, meta, self.units, self.labels)
            os.replace(tmp, path)
        finally:
            if tmp.exists():
                tmp.unlink()
        return path

    @classmethod
    def load(cls, path) -> "Results":
        """Read a file written by :meth:`save`: an HDF5 file lazily (metadata, time and distance now, every other
        array when asked for), an ``.npz`` file whole.

        Raises
        ------
        FileNotFoundError
            When there is no such file.
        ValueError
            When the file is not a vtsim results file (saying what it is instead).
        """
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"results file {path} does not exist")
        with open(path, "rb") as fh:
            head = fh.read(8)
        if head == _HDF5_SIGNATURE:
            return _load_hdf5(cls, path)
        if head[:4] == _ZIP_SIGNATURE:
            return _load_npz(cls, path)
        raise ValueError(f"{path}: not a vtsim results file (neither HDF5 nor a NumPy .npz archive; a vtsim "
                         "results file is written by 'vtsim run' or Results.save)")


class _PatchArrays(_FileArrays):
    """The ``patch.*`` arrays of an HDF5 results file: ``patch.step`` and ``patch.slot`` read at load, the
    distributions one saved step at a time (:meth:`step_arrays`) or whole on access."""

    def __init__(self, store, names, rows=slice(None), step=None, slot=None):
        super().__init__(store, names, rows, as_float64=False)
        self._cache["patch.step"] = step
        self._cache["patch.slot"] = slot

    def window(self, keep: slice, first_sample: int) -> "_PatchArrays":
        start = (self._rows.start or 0) + keep.start
        rows = slice(start, start + (keep.stop - keep.start))
        return _PatchArrays(self._store, self._names, rows, self._cache["patch.step"][keep] - first_sample,
                            self._cache["patch.slot"])

    def step_arrays(self, k: int) -> dict:
        names = [n for n in self._names if n not in ("patch.step", "patch.slot")]
        out = {}
        cached = [n for n in names if n in self._cache]
        for n in cached:
            out[n] = self._cache[n][k]
        missing = [n for n in names if n not in self._cache]
        if missing:
            row = (self._rows.start or 0) + k
            with self._store.open() as f:
                for n in missing:
                    out[n] = _from_file(n, f[_dataset_path(n)][row], False)
        return out


# ------------------------------------------------------------------------------------------------- writing
def _file_dtype(name, array):
    if name in FLOAT64_CHANNELS:
        return np.float64
    if name in INT8_CHANNELS:
        return np.int8
    if name == "patch.stick" or array.dtype == bool:
        return np.uint8
    if np.issubdtype(array.dtype, np.floating):
        return np.float32
    return array.dtype


def _chunks(shape, itemsize):
    """Chunk shape along the first axis (time, or saved patch step) of about :data:`CHUNK_BYTES`."""
    if not shape or shape[0] == 0:
        return None
    row = int(np.prod(shape[1:], dtype=np.int64)) * itemsize if len(shape) > 1 else itemsize
    rows = max(1, min(shape[0], CHUNK_BYTES // max(row, 1)))
    return (rows, *shape[1:])


def _put(parent, key, name, array, attrs):
    array = np.asarray(array)
    dtype = _file_dtype(name, array)
    data = array.astype(dtype, copy=False)
    if data.ndim == 0 or data.size == 0:
        ds = parent.create_dataset(key, data=data)
    else:
        ds = parent.create_dataset(key, data=data, chunks=_chunks(data.shape, data.dtype.itemsize),
                                   compression="gzip", compression_opts=COMPRESSION_LEVEL, shuffle=True)
    for k, v in attrs.items():
        ds.attrs[k] = v
    return ds


def _write_hdf5(path, time, channels, patches, meta, units, labels):
    h5py = _h5py()
    import uuid

    string = h5py.string_dtype()
    with h5py.File(path, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["n_steps"] = int(len(time))
        f.attrs["status"] = str(meta.get("status", "completed"))
        f.attrs["run_id"] = uuid.uuid4().hex
        f.create_dataset("metadata", data=json.dumps(meta, default=_json_default), dtype=string)
        _put(f, "time", "time", time, {"units": "s"})
        groups = {}
        for name, array in channels.items():
            group_name, _, quantity = name.partition(".")
            attrs = {"units": units.get(name, "")}
            item_labels = labels.get(group_name)
            if np.ndim(array) == 2 and item_labels is not None and len(item_labels) == np.shape(array)[1]:
                attrs["labels"] = np.array(list(item_labels), dtype=object)
            if not quantity:
                _put(f, name, name, array, attrs)
                continue
            if group_name not in groups:
                groups[group_name] = f.require_group(group_name)
                if item_labels is not None:
                    groups[group_name].attrs["labels"] = np.array(list(item_labels), dtype=object)
            _put(groups[group_name], quantity, name, array, attrs)
        if patches:
            g = f.require_group("patch")
            slot = patches.get("patch.slot")
            contact = list(labels.get("contact", []))
            if slot is not None and contact:
                g.attrs["labels"] = np.array([contact[j] for j in np.asarray(slot, dtype=int)], dtype=object)
            from vtsim.contact.patch import GRID_FIELDS, SCALAR_FIELDS

            for name, array in patches.items():
                field_name = name.partition(".")[2]
                unit = {**SCALAR_FIELDS, **GRID_FIELDS}.get(field_name, "1")
                _put(g, field_name, name, array, {"units": unit if unit != "bool" else "1"})


def _write_npz(path, time, channels, patches, meta):
    meta.setdefault("format", "vtsim-results-1")
    arrays = {"time": np.asarray(time)}
    arrays.update(channels)
    arrays.update(patches)
    arrays[METADATA_KEY] = np.array(json.dumps(meta, default=_json_default))
    with open(path, "wb") as fh:  # a file object: np.savez would append .npz to the temporary name
        np.savez_compressed(fh, **arrays)


# ------------------------------------------------------------------------------------------------- reading
def _load_hdf5(cls, path: Path) -> Results:
    h5py = _h5py()
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ValueError(f"{path}: not a readable HDF5 file ({exc})") from None
    with f:
        fmt = f.attrs.get("format")
        if isinstance(fmt, bytes):
            fmt = fmt.decode()
        if fmt != FORMAT or "metadata" not in f or "time" not in f:
            raise ValueError(f"{path}: an HDF5 file, but not a vtsim results file (no root attribute "
                             f"format = {FORMAT!r} with 'metadata' and 'time' datasets)")
        version = int(f.attrs.get("format_version", 0))
        if version > FORMAT_VERSION:
            raise ValueError(f"{path}: vtsim results format version {version}; this vtsim reads up to version "
                             f"{FORMAT_VERSION} (a newer vtsim wrote it)")
        raw = f["metadata"][()]
        meta = json.loads(raw.decode() if isinstance(raw, bytes) else raw)
        time = np.asarray(f["time"][:], dtype=float)
        names, patch_names = [], []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name not in ("metadata", "time"):
                dotted = name.replace("/", ".", 1)
                (patch_names if dotted.startswith("patch.") else names).append(dotted)

        f.visititems(visit)
        store = _Store(path, str(f.attrs.get("run_id", "")))
        channels = _FileArrays(store, names)
        if "distance" in names:
            channels._cache["distance"] = np.asarray(f["distance"][:], dtype=float)
        patches = {}
        if "patch.step" in patch_names:
            step = np.asarray(f["patch/step"][:], dtype=int)
            slot = np.asarray(f["patch/slot"][:], dtype=int) if "patch.slot" in patch_names else None
            if slot is None:
                patch_names.append("patch.slot")
                slot = np.arange(len(meta.get("labels", {}).get("contact", [])))
            patches = _PatchArrays(store, patch_names, step=step, slot=slot)
    units = meta.pop("units", {})
    labels = meta.pop("labels", {})
    return cls(time=time, channels=channels, units=units, labels=labels, metadata=meta, patches=patches)


def _load_npz(cls, path: Path) -> Results:
    try:
        with np.load(path, allow_pickle=False) as f:
            data = {k: f[k] for k in f.files}
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a vtsim results file ({exc})") from None
    if METADATA_KEY not in data or "time" not in data:
        raise ValueError(f"{path}: not a vtsim results file (no '{METADATA_KEY}' or 'time' array)")
    meta = json.loads(str(data.pop(METADATA_KEY)))
    units = meta.pop("units", {})
    labels = meta.pop("labels", {})
    time = data.pop("time")
    patches = {k: v for k, v in data.items() if k.startswith("patch.")}
    channels = {k: v for k, v in data.items() if not k.startswith("patch.")}
    return cls(time=time, channels=channels, units=units, labels=labels, metadata=meta, patches=patches)


def _json_default(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON-serialisable: {type(obj).__name__}")


__all__ = ["Results", "METADATA_KEY", "FORMAT", "FORMAT_VERSION"]
