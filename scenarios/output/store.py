"""A run's time series in one HDF5 file, written segment by segment.

Why HDF5 (through h5py): a long run appends each segment to the same file as
it is computed, and HDF5 datasets grow in place (chunked, resizable), each
compressed (gzip with byte shuffle) and checksummed per chunk (Fletcher-32),
with the unit as an attribute of every column and the run's metadata on the
file. The response is stored as float32 (seven significant digits, finer
than any measurement of a vehicle; half the file), the columns the run's
own results are selected from again (time, chainage, the band-passed
accelerations) as float64. Any slice reads back without reading the rest,
and one line opens it (``h5py.File(path)["timeseries/acceleration_centre"][:]``, or
:func:`read_timeseries`). Parquet (pyarrow) writes its footer only when the
file is closed, so appending segments means a writer held open or one file
per segment, and the library is ten times larger.

Layout::

    /                       attrs: format, format_version, railride_version,
                            complete (bool), samples (rows written), metadata
                            (JSON), interrupted_at (s, if it stopped early)
    /timeseries/<column>    float32, or float64 where asked [samples], attr unit
    /<group>/<name>         further arrays written at the end (attr unit)

A file is marked complete only when the run finished; a run interrupted
midway leaves ``complete = False`` and the rows up to its last segment.
:func:`read_timeseries` refuses an incomplete, truncated or corrupt file
with a one-line error, never returning short data as if it were whole.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ...errors import InputError

__all__ = ["TimeSeriesStore", "read_timeseries", "FORMAT"]

#: Value of the file attribute ``format``.
FORMAT = "railride-timeseries"
_VERSION = 1
_CHUNK = 1 << 14  # samples per HDF5 chunk of a column


def _h5py():
    try:
        import h5py
    except ImportError:  # pragma: no cover - a base dependency
        raise InputError("reading or writing HDF5 time series needs h5py; "
                         "install railride with its dependencies") from None
    return h5py


class TimeSeriesStore:
    """An HDF5 file of time series, appended to segment by segment.

    Parameters
    ----------
    path : str or pathlib.Path
        The file; it must not exist (nothing is overwritten).
    units : dict
        Column name -> unit, in the order of the columns.
    metadata : dict
        JSON-serialisable facts about the run (scenario, coach, speed, ...).
    double : iterable of str
        Columns stored as float64 (the others as float32).

    Notes
    -----
    Use as a context manager: on leaving by an exception the file stays
    marked incomplete with the rows of the segments already appended.
    """

    def __init__(self, path, units: dict, metadata: dict, double=("time",)) -> None:
        from ... import __version__

        h5py = _h5py()
        self.path = Path(path)
        self.units = dict(units)
        try:
            self.file = h5py.File(self.path, "x")
        except (OSError, FileExistsError) as error:
            raise InputError(f"{self.path}: cannot create the time series file: "
                             f"{error}") from None
        self.file.attrs.update({"format": FORMAT, "format_version": _VERSION,
                                "railride_version": __version__, "complete": False,
                                "samples": 0,
                                "metadata": json.dumps(metadata, default=str)})
        group = self.file.create_group("timeseries")
        double = set(double)
        for name, unit in self.units.items():
            data = group.create_dataset(
                name, shape=(0,), maxshape=(None,), dtype="f8" if name in double
                else "f4", chunks=(_CHUNK,),
                compression="gzip", compression_opts=1, shuffle=True,
                fletcher32=True)
            _units(data, unit)
        _index(group, "time")
        self.samples = 0  # rows in the file
        self._pending = {name: [] for name in self.units}
        self._pending_rows = 0

    def __enter__(self) -> TimeSeriesStore:
        return self

    def __exit__(self, kind, error, traceback) -> None:
        self.close(complete=kind is None)

    def append(self, columns: dict) -> None:
        """Append one segment: an array per column, all of one length.

        Rows are written in whole HDF5 chunks (a chunk written in parts is
        decompressed and compressed again at every part: measured, segments
        of 15 000 rows took 1.6 times as long); the rows of a last, partial
        chunk wait in memory until more come or :meth:`write_pending` or
        :meth:`close`. A run killed outright loses at most those (fewer than
        a chunk, 65 s at 250 Hz).
        """
        sizes = {np.asarray(v).size for v in columns.values()}
        if set(columns) != set(self.units) or len(sizes) != 1:
            raise InputError("a segment must give every column of the store, "
                             "all of one length")
        for name, values in columns.items():
            self._pending[name].append(np.asarray(values, dtype=float))
        self._pending_rows += sizes.pop()
        whole = self._pending_rows // _CHUNK * _CHUNK
        if whole:
            self._write(whole)

    @property
    def appended(self) -> int:
        """Rows appended so far, written or waiting [-]."""
        return self.samples + self._pending_rows

    def write_pending(self) -> None:
        """Write the rows still waiting (before reading the file back)."""
        if self._pending_rows:
            self._write(self._pending_rows)

    def _write(self, rows: int) -> None:
        """Write the first ``rows`` waiting rows of every column.

        They leave memory only once every column is written: a stop between
        two columns (Ctrl-C, SIGTERM) leaves the store as it was, and
        :meth:`close` writes them again, whole.
        """
        group = self.file["timeseries"]
        joined = {name: np.concatenate(parts) for name, parts in self._pending.items()}
        for name, values in joined.items():
            data = group[name]
            data.resize((self.samples + rows,))
            data[self.samples:] = values[:rows]
        left = {name: [values[rows:]] if values.size > rows else []
                for name, values in joined.items()}
        # one statement without a call: no signal handler runs inside it
        self._pending, self.samples, self._pending_rows = \
            left, self.samples + rows, self._pending_rows - rows
        self.file.attrs["samples"] = self.samples
        self.file.flush()

    def read(self, name: str, start: int = 0, stop: int | None = None,
             block: int = 1 << 18):
        """Iterate over rows ``start`` to ``stop`` of a column written, in blocks.

        Call :meth:`write_pending` first to read every row appended.
        """
        data = self.file["timeseries"][name]
        stop = self.samples if stop is None else min(stop, self.samples)
        for first in range(start, stop, block):
            yield data[first:min(first + block, stop)]

    def write_arrays(self, group: str, arrays: dict, units: dict,
                     index: str | None = None) -> None:
        """Arrays written once (e.g. the section table, Cc(t)), with units.

        ``index`` names the array the others are along (a dimension scale:
        "time", "section").
        """
        target = self.file.require_group(group)
        for name, values in arrays.items():
            data = target.create_dataset(name, data=np.asarray(values, dtype=float),
                                         compression="gzip", shuffle=True,
                                         fletcher32=True)
            _units(data, units[name])
        if index is not None:
            _index(target, index)

    def close(self, complete: bool, interrupted_at: float | None = None) -> None:
        """Mark the file complete (or not) and close it."""
        if not self.file:
            return
        self.write_pending()
        self.file.attrs["complete"] = bool(complete)
        if interrupted_at is not None:
            self.file.attrs["interrupted_at"] = float(interrupted_at)
        self.file.close()


def _units(data, unit: str) -> None:
    """A dataset's unit: railride's ``unit``, and CF's ``units`` ("1" for "-")."""
    data.attrs["unit"] = unit
    data.attrs["units"] = "1" if unit == "-" else unit


def _index(group, name: str) -> None:
    """Make ``name`` the dimension scale of every dataset of ``group``.

    netCDF readers (xarray with h5netcdf) then see one dimension named after
    it, with it as the coordinate, instead of a nameless one per dataset.
    """
    if name not in group:
        return
    scale = group[name]
    scale.make_scale(name)
    for other in group.values():
        if other.name != scale.name:
            other.dims[0].attach_scale(scale)


def read_timeseries(path, columns=None, allow_incomplete: bool = False):
    """Read a run's HDF5 time series as a pandas DataFrame indexed by time.

    Parameters
    ----------
    path : str or pathlib.Path
        A ``timeseries.h5`` a line run wrote.
    columns : str or sequence of str, optional
        Columns to read (default all), by quantity or as the DataFrame names
        them, e.g. ["acceleration_centre"] or ["acceleration_centre [m/s^2]"].
    allow_incomplete : bool
        Read a file whose run did not finish (interrupted): the rows of its
        completed segments, with a warning.

    Returns
    -------
    pandas.DataFrame
        Columns named "quantity [unit]", indexed by "time [s]"; the run's
        metadata in ``DataFrame.attrs``, with "complete" (whether the run
        finished) and, for a run interrupted, "interrupted_at [s]".

    Raises
    ------
    InputError
        For a file that is missing, not HDF5, truncated or corrupt (a chunk
        fails its checksum, a header or attribute is damaged, the time is not
        the uniform grid it was written on), not railride's, shorter than it
        says, or incomplete (unless allowed).
    """
    from ...frames import frame

    h5py = _h5py()
    path = Path(path)
    try:
        handle = h5py.File(path, "r")
    except FileNotFoundError:
        raise InputError(f"{path}: no such time series file") from None
    except OSError as error:
        if "unable to lock file" in str(error) and "errno = 11" in str(error):
            # HDF5's lock held by another process (EAGAIN), not damage
            raise InputError(f"{path}: in use: a process writing it holds its lock "
                             "(a line run still going?); allowed: a file no "
                             "process is writing") from None
        raise InputError(f"{path}: not a readable HDF5 file (truncated or corrupt: "
                         f"{_first_line(error)})") from None
    try:
        with handle:
            out, metadata = _read(handle, path, columns, allow_incomplete)
    except InputError:
        raise
    except (KeyError, OSError, RuntimeError, ValueError, TypeError) as error:
        # h5py's errors for damaged headers, attributes or metadata
        raise InputError(f"{path}: corrupt time series file ({type(error).__name__}: "
                         f"{_first_line(error)})") from None
    time = out["time [s]"]
    step = metadata.get("output_step [s]")
    if time.size > 1 and (not np.all(np.isfinite(time)) or (
            step is not None and np.max(np.abs(np.diff(time) - step)) > 1e-6 * step)):
        raise InputError(f"{path}: corrupt time series file (its time is not the "
                         f"uniform {step} s grid it was written on)")
    table = frame(out, "time [s]")
    table.attrs.update(metadata)
    return table


def _first_line(error) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


def _column_name(given) -> tuple[str, str | None]:
    """A column asked for as "quantity" or "quantity [unit]": (quantity, unit)."""
    text = str(given)
    if text.endswith("]") and " [" in text:
        name, unit = text[:-1].rsplit(" [", 1)
        return name, unit
    return text, None


def _read(handle, path: Path, columns, allow_incomplete: bool) -> tuple[dict, dict]:
    """The columns and metadata of an open store, every check made."""
    import warnings

    from ...errors import RailrideWarning

    attrs = handle.attrs
    if attrs.get("format") != FORMAT or "timeseries" not in handle:
        raise InputError(f"{path}: not a railride time series file")
    samples = int(attrs["samples"])
    if not attrs["complete"]:
        where = attrs.get("interrupted_at")
        message = (f"{path}: incomplete: the run stopped"
                   + (f" at t = {float(where):g} s" if where is not None else "")
                   + f" after {samples} samples")
        if not allow_incomplete:
            raise InputError(message + "; pass allow_incomplete=True to read what "
                             "was written")
        warnings.warn(message, RailrideWarning, stacklevel=3)
    group = handle["timeseries"]
    names = list(group) if columns is None else \
        [columns] if isinstance(columns, str) else list(columns)
    out = {}
    for given in ["time", *[n for n in names if n != "time"]]:
        name, unit = _column_name(given)
        if name not in group or unit not in (None, group[name].attrs["unit"]):
            raise InputError(f"{path}: no column {given!r}; columns: "
                             + ", ".join(group) + " (with or without their units, "
                             "as the DataFrame names them)")
        data = group[name]
        if data.shape[0] < samples:
            raise InputError(f"{path}: column {name!r} holds {data.shape[0]} of "
                             f"{samples} samples: truncated or corrupt")
        try:
            values = data[:samples]
        except OSError as error:
            raise InputError(f"{path}: column {name!r} is corrupt "
                             f"({_first_line(error)})") from None
        out[f"{name} [{data.attrs['unit']}]"] = values
    metadata = json.loads(attrs["metadata"])
    if not isinstance(metadata, dict):
        raise InputError(f"{path}: corrupt time series file (its metadata)")
    # what it is, beside what it was run with: a DataFrame read with
    # allow_incomplete carries it
    metadata["complete"] = bool(attrs["complete"])
    if not attrs["complete"] and attrs.get("interrupted_at") is not None:
        metadata["interrupted_at [s]"] = float(attrs["interrupted_at"])
    return out, metadata
