"""The HDF5 time-series store: round trip, and every damaged file refused.

Issue 13: "a truncated or corrupt binary file is detected, never read as short
data; a run interrupted midway leaves a file that says it is incomplete".
"""

import h5py
import numpy as np
import pytest

import railride
from railride.errors import InputError
from railride.scenarios.output.store import TimeSeriesStore, read_timeseries


def _write(path, segments=3, complete=True, n=5000):
    rng = np.random.default_rng(0)
    store = TimeSeriesStore(path, {"time": "s", "acceleration_centre": "m/s^2",
                                   "filtered_centre": "m/s^2"},
                            {"scenario": "s", "speed [m/s]": 44.4},
                            double=["time", "filtered_centre"])
    written = []
    for k in range(segments):
        t = (k * n + np.arange(n)) * 4e-3
        a = rng.standard_normal(n)
        store.append({"time": t, "acceleration_centre": a, "filtered_centre": a})
        written.append((t, a))
    store.close(complete=complete, interrupted_at=None if complete else t[-1])
    return written


def test_round_trip_with_units_and_metadata(tmp_path):
    path = tmp_path / "t.h5"
    written = _write(path)
    table = read_timeseries(path)
    t = np.concatenate([w[0] for w in written])
    a = np.concatenate([w[1] for w in written])
    np.testing.assert_array_equal(table.index.to_numpy(), t)
    np.testing.assert_array_equal(table["filtered_centre [m/s^2]"], a)  # float64
    np.testing.assert_allclose(table["acceleration_centre [m/s^2]"], a, rtol=1e-7)
    assert table.attrs == {"scenario": "s", "speed [m/s]": 44.4, "complete": True}
    # a column asked for as the DataFrame names it, or by its quantity alone
    for columns in (["filtered_centre [m/s^2]"], "filtered_centre"):
        one = read_timeseries(path, columns)
        assert list(one.columns) == ["filtered_centre [m/s^2]"]
    with pytest.raises(InputError, match="no column 'filtered_centre \\[m/s\\]'"):
        read_timeseries(path, ["filtered_centre [m/s]"])  # the wrong unit
    # one line of h5py opens it too
    with h5py.File(path) as handle:
        assert handle["timeseries/time"].attrs["unit"] == "s"
        assert handle.attrs["complete"]


def test_netcdf_readers_see_time_as_the_dimension_and_cf_units(tmp_path):
    """Every column is along the dimension scale "time" (xarray with
    h5netcdf opens the group as one dataset indexed by time); each dataset
    carries CF's ``units`` beside railride's ``unit``."""
    path = tmp_path / "t.h5"
    _write(path)
    with TimeSeriesStore(tmp_path / "a.h5", {"time": "s"}, {}) as store:
        store.write_arrays("sections", {"section": [0, 1], "piece": [0, 0],
                                        "n": [3, 4]},
                           {"section": "-", "piece": "-", "n": "-"}, "section")
    with h5py.File(path) as handle:
        group = handle["timeseries"]
        assert group["time"].is_scale
        for name in ("acceleration_centre", "filtered_centre"):
            (scale,) = group[name].dims[0].values()
            assert scale.name == "/timeseries/time"
        assert group["acceleration_centre"].attrs["units"] == "m/s^2"
    with h5py.File(tmp_path / "a.h5") as handle:
        sections = handle["sections"]
        assert sections["section"].is_scale and not sections["piece"].is_scale
        assert sections["n"].dims[0].values()[0].name == "/sections/section"
        assert sections["n"].attrs["units"] == "1"  # CF's dimensionless
    assert read_timeseries(path).shape == (15000, 2)


def test_an_incomplete_file_says_so(tmp_path):
    path = tmp_path / "t.h5"
    _write(path, segments=2, complete=False)
    with pytest.raises(InputError, match="incomplete: the run stopped at t = 39.996 s "
                       "after 10000 samples"):
        read_timeseries(path)
    with pytest.warns(railride.RailrideWarning):
        table = read_timeseries(path, allow_incomplete=True)
    assert len(table) == 10000  # and the table says what it is
    assert table.attrs["complete"] is False
    assert table.attrs["interrupted_at [s]"] == pytest.approx(39.996)
    _write(path.with_name("c.h5"))
    assert read_timeseries(path.with_name("c.h5")).attrs["complete"] is True


def test_a_truncated_file_is_refused(tmp_path):
    path = tmp_path / "t.h5"
    _write(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="truncated or corrupt"):
        read_timeseries(path)


def test_a_file_another_process_writes_is_said_in_use(tmp_path):
    """Read while its run went on, the file was called truncated or corrupt
    (HDF5's lock); it is only in use."""
    import os
    import subprocess
    import sys

    if os.environ.get("HDF5_USE_FILE_LOCKING", "").upper() == "FALSE":
        pytest.skip("HDF5 file locking is off here")
    path = tmp_path / "t.h5"
    _write(path)
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, h5py; f = h5py.File(sys.argv[1], 'a'); "
         "print('open', flush=True); sys.stdin.read()", str(path)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "open"
        with pytest.raises(InputError, match="t.h5: in use: a process writing it "
                           "holds its lock"):
            read_timeseries(path)
    finally:
        holder.communicate("")
    assert read_timeseries(path).shape[0] == 15000  # released: read


def test_a_corrupt_chunk_fails_its_checksum(tmp_path):
    path = tmp_path / "t.h5"
    _write(path)
    with h5py.File(path) as handle:
        offset = handle["timeseries/filtered_centre"].id.get_chunk_info(0).byte_offset
    data = bytearray(path.read_bytes())
    for i in range(offset + 100, offset + 140):
        data[i] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(InputError, match="corrupt"):
        read_timeseries(path)


def test_a_file_shorter_than_it_says_is_refused(tmp_path):
    path = tmp_path / "t.h5"
    _write(path)
    with h5py.File(path, "a") as handle:
        handle["timeseries/acceleration_centre"].resize((100,))
    with pytest.raises(InputError, match="holds 100 of 15000 samples"):
        read_timeseries(path)


def test_not_hdf5_and_not_railride(tmp_path):
    text = tmp_path / "t.h5"
    text.write_text("time,a\n0,1\n")
    with pytest.raises(InputError, match="not a readable HDF5 file"):
        read_timeseries(text)
    other = tmp_path / "o.h5"
    with h5py.File(other, "w") as handle:
        handle["x"] = [1.0]
    with pytest.raises(InputError, match="not a railride time series file"):
        read_timeseries(other)
    with pytest.raises(InputError, match="no such time series file"):
        read_timeseries(tmp_path / "none.h5")


def test_nothing_is_overwritten_and_segments_are_checked(tmp_path):
    path = tmp_path / "t.h5"
    _write(path)
    before = path.read_bytes()
    with pytest.raises(InputError, match="cannot create"):
        TimeSeriesStore(path, {"time": "s"}, {})
    assert path.read_bytes() == before
    store = TimeSeriesStore(tmp_path / "u.h5", {"time": "s", "a": "m"}, {})
    with pytest.raises(InputError, match="every column of the store"):
        store.append({"time": np.zeros(3), "a": np.zeros(2)})
    with pytest.raises(InputError, match="every column of the store"):
        store.append({"time": np.zeros(3)})
    store.close(complete=False)


def test_damaged_metadata_and_a_broken_time_grid_are_refused(tmp_path):
    path = tmp_path / "t.h5"
    store = TimeSeriesStore(path, {"time": "s", "a": "m"}, {"output_step [s]": 4e-3})
    t = np.arange(100) * 4e-3
    t[50:] += 1e-3  # off the grid it says it was written on
    store.append({"time": t, "a": np.zeros(100)})
    store.close(complete=True)
    with pytest.raises(InputError, match="not the uniform 0.004 s grid"):
        read_timeseries(path)
    with h5py.File(path, "a") as handle:
        handle.attrs["metadata"] = '{"output_step [s]": 0.004'  # cut short
    with pytest.raises(InputError, match="corrupt time series file") as error:
        read_timeseries(path)
    assert "\n" not in str(error.value)
    with h5py.File(path, "a") as handle:
        del handle.attrs["samples"]
    with pytest.raises(InputError, match="corrupt time series file"):
        read_timeseries(path)
    with pytest.raises(InputError) as error:
        read_timeseries(tmp_path)  # a folder
    assert "\n" not in str(error.value)


def test_a_stop_between_two_columns_loses_no_row(tmp_path, monkeypatch):
    # Ctrl-C or SIGTERM landing between the columns of one write: the rows
    # stay waiting until all are written, and closing the store (as an
    # interrupted line run does) writes them whole; it used to write the
    # columns again from half-consumed buffers and fail (TypeError).
    from railride.interrupts import Stop

    path = tmp_path / "t.h5"
    store = TimeSeriesStore(path, {"time": "s", "a": "m/s^2"}, {}, double=["time"])
    t = np.arange(7000) * 4e-3
    store.append({"time": t, "a": np.sin(t)})
    original, calls = h5py.Dataset.__setitem__, []

    def second_column_stopped(self, key, value):
        calls.append(self.name)
        if len(calls) == 2:
            raise Stop
        original(self, key, value)

    monkeypatch.setattr(h5py.Dataset, "__setitem__", second_column_stopped)
    with pytest.raises(Stop):
        store.write_pending()
    monkeypatch.setattr(h5py.Dataset, "__setitem__", original)
    store.close(complete=False, interrupted_at=float(t[-1]))
    with pytest.warns(railride.RailrideWarning):
        table = read_timeseries(path, allow_incomplete=True)
    np.testing.assert_array_equal(table.index.to_numpy(), t)
    np.testing.assert_allclose(table["a [m/s^2]"], np.sin(t), rtol=1e-6)
