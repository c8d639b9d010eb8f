"""`drillsim run --results results.parquet` against the same run into results.csv, read with
pyarrow (an independent Parquet reader): the same columns under the same names, every value
as the run's precision rule keeps it (time exact; metres and radians on a grid of 2^-30 of the
unit; the rest single precision, within 2^-24 of the value); and what drillsim makes from the
record after the run (the drilling log, the MWD channels and their summary, the copy in field
units, `drillsim plot`) the same from either file to that precision. Bad names are refused
with a message, not a panic."""

import json
import subprocess

import numpy as np
import pyarrow.parquet as pq
import pytest

from drillsim_run import ROOT, UNITS, drillsim, require, table

GRID = 2.0 ** -30
SINGLE = 2.0 ** -24  # f32's rounding, relative to the value
ARGS = dict(stop=5.0, record=1e-3, extra=["--mwd", "100 Hz", "--units", "field"])


@pytest.fixture(scope="module")
def runs(fmu_dir, tmp_path_factory):
    require(fmu_dir, *UNITS)
    csv = drillsim(fmu_dir, tmp_path_factory.mktemp("csv"), **ARGS)
    parquet = drillsim(fmu_dir, tmp_path_factory.mktemp("parquet"), results="results.parquet", **ARGS)
    return csv, parquet


def header(path):
    with open(path) as f:
        return f.readline().strip().split(",")


def kept(unit):
    """How a column in `unit` is kept: 'double', 'grid' or 'single'."""
    return {"s": "double", "m": "grid", "rad": "grid"}.get(unit, "single")


def unit_of(column):
    return column.rsplit(" [", 1)[1][:-1] if column.endswith("]") else ""


def assert_kept(name, unit, x, exact, roundings=1, factor=1.0):
    """`x` (from Parquet) is `exact` (from CSV) as the rule for `unit` keeps it, rounded
    `roundings` times (the second after a conversion by `factor`)."""
    how = kept(unit)
    error = np.abs(x - exact)
    if how == "double":
        assert np.array_equal(x, exact), name
    elif how == "grid":
        # Half the grid, once in SI and once after the conversion, plus the conversion's own
        # rounding (in the last place of the value).
        bound = 0.5 * GRID * (factor if roundings > 1 else 0) + 0.5 * GRID + 4e-16 * np.abs(exact)
        assert np.all(error <= bound), (name, error.max())
    else:
        bound = roundings * SINGLE * np.abs(exact) * (1 + 1e-9)
        assert np.all(error <= bound), (name, np.max(error / np.abs(exact)))


def test_the_parquet_file_holds_the_csv_columns_at_their_precision(runs):
    csv, parquet = runs
    names = header(csv.results)
    f = pq.ParquetFile(parquet.results)
    data = f.read()
    assert data.column_names == names, "the same columns, named `name [unit]` as in the CSV"
    assert f.metadata.num_rows == len(csv["time"]) == 5001
    exact = np.genfromtxt(csv.results, delimiter=",", skip_header=1)
    kinds = {}
    for i, name in enumerate(names):
        unit = unit_of(name)
        column = data.column(i)
        assert str(column.type) == ("float" if kept(unit) == "single" else "double"), name
        x = column.to_numpy().astype(np.float64)
        assert_kept(name, unit, x, exact[:, i])
        kinds[kept(unit)] = kinds.get(kept(unit), 0) + 1
        if kept(unit) == "single":
            # Within 1e-7 of the column's scale. (The grid is finer than that wherever a
            # length or angle is above 8 mm or 8 mrad; below, the grid's 0.5 nm is the bound.)
            scale = np.max(np.abs(exact[:, i]))
            assert np.max(np.abs(x - exact[:, i])) <= 1.2e-7 * scale, name
    assert kinds["double"] >= 1 and kinds["grid"] >= 10 and kinds["single"] >= 50, kinds
    # The hole depth (4345 m) keeps its nanometres; f32 there would step in 0.49 mm.
    depth = data.column("bitrock.hole_depth [m]").to_numpy()
    assert np.count_nonzero(np.diff(depth)) > 2000
    assert np.count_nonzero(np.diff(depth.astype(np.float32))) < 10
    assert parquet.results.stat().st_size * 5 < csv.results.stat().st_size


def test_the_run_itself_is_the_same(runs):
    csv, parquet = runs
    a, b = csv.summary, parquet.summary
    for timing in ("wall_time_s", "real_time_factor"):
        a.pop(timing), b.pop(timing)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def columns_agree(a, b, name, tolerance):
    """Two tables from drillsim, one made from each file: the same columns, each within
    `tolerance` of its scale (its largest magnitude)."""
    assert a.dtype.names == b.dtype.names, name
    for c in a.dtype.names:
        scale = max(np.max(np.abs(a[c])), 1e-300)
        assert np.max(np.abs(a[c] - b[c])) <= tolerance * scale, (name, c, np.max(np.abs(a[c] - b[c])) / scale)


def test_the_mwd_files_are_the_same_from_either_file(runs):
    csv, parquet = runs
    for name in ("mwd.csv", "mwd_summary.csv"):
        a, b = table(csv.out / name), table(parquet.out / name)
        assert len(a) == len(b) > 0, name
        # Means, peaks and RMS of single-precision values: f32's 6e-8 of the channel's scale.
        columns_agree(a, b, name, 1.2e-7)
    s = table(csv.out / "mwd_summary.csv")
    shocks = [c for c in s.dtype.names if "shock" in c]
    for c in shocks:
        assert np.array_equal(s[c], table(parquet.out / "mwd_summary.csv")[c]), c


def test_the_depth_log_is_the_same_from_either_file(runs):
    csv, parquet = runs
    a, b = table(csv.out / "depth_log.csv"), table(parquet.out / "depth_log.csv")
    assert len(a) == len(b) >= 10
    # The bins' edges: the hole depth kept to the grid (in ft here, --units field).
    for c in ("md_top", "md_bottom"):
        assert np.max(np.abs(a[c] - b[c])) <= GRID / 0.3048, c
    # Where the hole bottom starts to move, it moves by less than the grid in a record: the
    # first bin may begin one record later from the Parquet file (measured: the default run's
    # first bin, 6215 records against 6214). Every other bin holds the same records.
    first, rest = slice(0, 1), slice(1, None)
    assert np.abs(a["records"][first] - b["records"][first]).max() <= 1
    assert np.abs(a["time_top"][first] - b["time_top"][first]).max() <= 1e-3 + 1e-12
    assert np.array_equal(a["records"][rest], b["records"][rest])
    a, b = a[rest], b[rest]
    # A bin's edges are crossed between two records, found by interpolating the depth: half
    # the grid in depth is GRID / 2 / ROP in time, and the ROP (its length over that time) is
    # off by as much relative to the bin's time. The bins of a 5 s run are 27 µm (1e-4 ft) and
    # 0.1-0.2 s long, so this is up to 1e-5.
    rop = a["rop"] * 0.3048 / 3600  # m/s
    for c in ("time_top", "time_bottom"):
        assert np.all(np.abs(a[c] - b[c]) <= GRID / rop), c
    took = a["time_bottom"] - a["time_top"]
    assert np.all(np.abs(a["rop"] - b["rop"]) <= a["rop"] * 2 * GRID / rop / took)
    # (max - min) / (2 mean) of f32 values: within f32's rounding of 1, absolutely.
    assert np.max(np.abs(a["stick_slip_severity"] - b["stick_slip_severity"])) <= 2 * SINGLE
    others = [c for c in a.dtype.names if c not in ("time_top", "time_bottom", "rop", "stick_slip_severity")]
    # Means, least and largest of the bin's f32 values.
    columns_agree(a[others], b[others], "depth_log.csv", 1.2e-7)


def test_the_field_copy_is_made_in_the_format_of_the_record(runs):
    csv, parquet = runs
    names = header(csv.out / "results-field.csv")
    data = pq.read_table(parquet.out / "results-field.parquet")
    assert data.column_names == names
    assert "bitrock.hole_depth [ft]" in names and "bitrock.bit_speed [rpm]" in names
    exact = np.genfromtxt(csv.out / "results-field.csv", delimiter=",", skip_header=1)
    si, exact_si = header(csv.results), np.genfromtxt(csv.results, delimiter=",", skip_header=1)
    for i, name in enumerate(names):
        # Kept at the precision of the column's SI unit, in the field unit.
        x = data.column(i).to_numpy().astype(np.float64)
        # Rounded in the record, then again after the conversion.
        moved = exact_si[:, i] != 0
        factor = np.max(np.abs(exact[moved, i] / exact_si[moved, i])) if moved.any() else 1.0
        assert_kept(name, unit_of(si[i]), x, exact[:, i], roundings=2, factor=factor)


def plot(results, out):
    cmd = ["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "plot", "--run", f"run={results}",
           "--signal", "bitrock.bit_speed", "--signal", "bitrock.hole_depth", "--out", str(out)]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out.read_bytes()


def test_drillsim_plot_draws_the_same_picture_from_either_file(runs, tmp_path):
    csv, parquet = runs
    # Differences of f32's rounding are far below a pixel.
    assert plot(csv.results, tmp_path / "a.png") == plot(parquet.results, tmp_path / "b.png")


@pytest.mark.parametrize("name, message", [
    ("results.xlsx", "--results results.xlsx: "),
    ("results", "without an extension"),
    ("missing/results.parquet", "cannot create "),
])
def test_a_results_file_that_cannot_be_is_refused_with_why(fmu_dir, tmp_path, name, message):
    require(fmu_dir, *UNITS)
    done = drillsim(fmu_dir, tmp_path / "out", stop=0.01, results=name, check=False)
    assert done.returncode == 1, done.stderr
    assert message in done.stderr and "panicked" not in done.stderr, done.stderr
    if "extension" in message or "xlsx" in message:
        assert ".csv" in done.stderr and ".parquet" in done.stderr, done.stderr
