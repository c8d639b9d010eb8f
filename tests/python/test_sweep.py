"""`drillsim sweep` on a Dask cluster whose scheduler and two workers are separate processes
started here, as on a real cluster (README "Sweeps"): every case ends up in sweep.csv, a case
the units refuse is recorded with its error while the others complete, a rerun skips what is
there, and bad grids are refused before any case runs. And a sweep loses nothing (issue 22): a
worker killed mid-run, a full disk, a torn row, a rerun over other axes, an empty sweep.csv, an
unreachable scheduler. Cases are 20 ms of the default scenario on the exported FMUs: the test
is about the engine, not the physics."""

import csv
import hashlib
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT

PYTHON_BIN = Path(sys.executable).parent


def drillsim(*args, **kw):
    return subprocess.run(
        ["cargo", "run", "--release", "-q", "-p", "drillsim", "--", *args],
        cwd=ROOT, capture_output=True, text=True, **kw,
    )


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path_factory.mktemp("dask")
    procs = [subprocess.Popen(
        [str(PYTHON_BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
         "--dashboard-address", ":0"],
        stdout=open(logs / "scheduler.log", "w"), stderr=subprocess.STDOUT)]
    for k in range(2):
        procs.append(subprocess.Popen(
            [str(PYTHON_BIN / "dask"), "worker", address, "--nthreads", "1", "--nworkers", "1",
             "--dashboard-address", ":0", "--local-directory", str(logs / f"w{k}")],
            stdout=open(logs / f"worker{k}.log", "w"), stderr=subprocess.STDOUT))
    from distributed import Client
    deadline = time.time() + 60
    while True:
        try:
            with Client(address, timeout=5) as c:
                if len(c.scheduler_info()["workers"]) == 2:
                    break
        except OSError:
            pass
        assert time.time() < deadline, "the Dask cluster did not come up: " + (logs / "scheduler.log").read_text()
        time.sleep(0.5)
    yield address
    for p in procs:
        p.terminate()
    for p in procs:
        p.wait(timeout=30)


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_sweep_on_a_separate_scheduler_and_workers(cluster, fmu_dir, tmp_path):
    out = tmp_path / "sweep"
    args = ["sweep", "--fmus", str(fmu_dir), "--stop", "0.02", "--record", "0.01", "--out", str(out),
            "--scheduler", cluster,
            # 1000 V of boost is fine with the 2300 V motor, and 500 V is a fine rated voltage
            # with the 46 V boost, so each value passes the check alone; together the unit
            # refuses the case when it runs: recorded, and the other cases complete.
            "--grid", "topdrive.vfd_boost_voltage=46:1000:2",
            "--grid", "topdrive.motor_rated_voltage=2300,500"]
    done = drillsim(*args, timeout=600)
    assert done.returncode == 0, done.stderr
    rows = read(out / "sweep.csv")
    assert len(rows) == 4
    by = {(float(r["topdrive.vfd_boost_voltage"]), float(r["topdrive.motor_rated_voltage"])): r for r in rows}
    assert set(by) == {(46.0, 2300.0), (1000.0, 2300.0), (46.0, 500.0), (1000.0, 500.0)}
    bad = by.pop((1000.0, 500.0))
    assert bad["status"] == "failed" and "vfd_boost_voltage" in bad["error"], bad
    for ok in by.values():
        assert ok["status"] == "ok" and ok["error"] == "", ok
        # 20 ms in: the bit is still off bottom, turning with the string at rest.
        assert 0.0 <= float(ok["severity"]) < 0.01 and float(ok["stuck_fraction"]) == 0.0
        assert float(ok["case_wall_s"]) > 0
    assert (out / "stability_map.png").stat().st_size > 1000
    assert "2 workers" in done.stderr and "4 to run" in done.stderr

    # Again: the three good cases are skipped, the failed one runs (and fails) again.
    again = drillsim(*args, timeout=600)
    assert again.returncode == 0, again.stderr
    assert "3 already in" in again.stderr and "1 to run" in again.stderr, again.stderr
    assert len(read(out / "sweep.csv")) == 4


@pytest.mark.parametrize("grid, says", [
    ("topdrive.no_such_thing=1,2", "unit 'topdrive' has no variable 'no_such_thing'"),
    ("topdrive.wob_setpoint=1:2:0", "empty range"),
    ("topdrive.motor_inertia=11,-1", "topdrive.motor_inertia=-1: the unit refuses it: topdrive: fmi2SetReal"),
    ("topdrive.quill_speed=1,2", "only inputs and parameters can be set, this is an output"),
    ("rig.top_drive.x=1,2", "no unit 'rig'"),
    ("topdrive.control=stiff,gentle", "'gentle' is not one of stiff, soft_torque, z_torque"),
    ("topdrive.drive_mode=1,2", "topdrive.drive_mode=2: the unit refuses it"),
])
def test_bad_grids_are_refused_before_any_case_runs(fmu_dir, tmp_path, grid, says):
    out = tmp_path / "bad"
    done = drillsim("sweep", "--fmus", str(fmu_dir), "--stop", "0.02", "--out", str(out),
                    "--grid", grid, timeout=600)
    assert done.returncode != 0
    assert says in done.stderr, done.stderr
    assert not (out / "sweep.csv").exists()
    assert not (out / "sweep_cases.json").exists()


SHORT = ["--stop", "0.02", "--record", "0.01"]


def sweep(fmu_dir, out, *grid, scheduler=None, workers=2, env=None):
    where = ["--scheduler", scheduler] if scheduler else ["--workers", str(workers)]
    args = ["sweep", "--fmus", str(fmu_dir), *SHORT, "--out", str(out), *where]
    for g in grid:
        args += ["--grid", g]
    return drillsim(*args, timeout=600, env=None if env is None else {**os.environ, **env})


def once_each(out, keys):
    """sweep.csv has every case exactly once, each row whole and ok."""
    with open(out / "sweep.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert all(len(r) == len(header) for r in body), body
    assert sorted(r[0] for r in body) == sorted(keys), body
    status = header.index("status")
    assert all(r[status] == "ok" for r in body), body


WOB = "topdrive.wob_setpoint=50e3:100e3:4"
WOB_KEYS = [f"topdrive.wob_setpoint={v}" for v in ("50000", "66666.6666667", "83333.3333333", "100000")]


def test_a_worker_killed_mid_run_loses_no_case(fmu_dir, tmp_path):
    """Issue 22: with a worker killed, the sweep ended in a traceback: the FMUs were scattered
    to the workers, and the restarted worker had none. Here the first case to start kills the
    cluster's only worker (the process running it) once; its nanny restarts it, the scheduler
    runs the case again, and every case is there once."""
    marker = tmp_path / "killed"
    wrapper = tmp_path / "drillsim-killing-its-worker"
    wrapper.write_text(
        "#!/bin/sh\n"
        'if mkdir "$SWEEP_TEST_MARKER" 2>/dev/null; then kill -9 "$PPID"; exit 1; fi\n'
        'exec "$SWEEP_TEST_DRILLSIM" "$@"\n'
    )
    wrapper.chmod(0o755)
    env = {
        "DRILLSIM": str(wrapper),
        "SWEEP_TEST_MARKER": str(marker),
        "SWEEP_TEST_DRILLSIM": str(ROOT / "target" / "release" / "drillsim"),
    }
    out = tmp_path / "sweep"
    done = sweep(fmu_dir, out, WOB, workers=1, env=env)
    assert done.returncode == 0, done.stderr
    assert marker.exists(), "no worker was killed"
    once_each(out, WOB_KEYS)
    assert "Traceback" not in done.stderr, done.stderr


SITECUSTOMIZE = """
import errno, os, sys
_fsync, _records = os.fsync, [0]
def fsync(fd):
    # The N-th record sweep.py writes finds the disk full.
    if sys.argv[0].endswith("sweep.py") and "/cases/." in os.readlink(f"/proc/self/fd/{fd}"):
        _records[0] += 1
        if _records[0] == int(os.environ["SWEEP_TEST_FULL_AT"]):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    _fsync(fd)
os.fsync = fsync
"""


def test_a_full_disk_stops_the_sweep_in_one_line_and_the_rerun_completes(cluster, fmu_dir, tmp_path):
    """Issue 22: a full disk left sweep.csv empty, and every rerun then refused it as "another
    grid ()". Here the third record's write fails with ENOSPC (os.fsync, patched in sweep.py's
    process): one line names the file, the two records before stay, and the rerun runs the rest."""
    patch = tmp_path / "patch"
    patch.mkdir()
    (patch / "sitecustomize.py").write_text(SITECUSTOMIZE)
    out = tmp_path / "sweep"
    full = sweep(fmu_dir, out, WOB, scheduler=cluster, env={"PYTHONPATH": str(patch), "SWEEP_TEST_FULL_AT": "3"})
    assert full.returncode != 0
    said = [l for l in full.stderr.splitlines() if l.startswith("sweep.py:")]
    assert len(said) == 1 and "/cases/" in said[0] and "No space left on device" in said[0], full.stderr
    assert "Traceback" not in full.stderr, full.stderr
    assert len(list((out / "cases").glob("*.json"))) == 2
    assert not list((out / "cases").glob(".*")), "a temporary file was left"
    again = sweep(fmu_dir, out, WOB, scheduler=cluster)
    assert again.returncode == 0, again.stderr
    assert "2 already in" in again.stderr and "2 to run" in again.stderr, again.stderr
    once_each(out, WOB_KEYS)


TWO = ["topdrive.wob_setpoint=50e3,100e3", "topdrive.speed_setpoint=5.2"]
TWO_KEYS = [f"topdrive.wob_setpoint={w};topdrive.speed_setpoint=5.2" for w in ("50000", "100000")]


def test_a_torn_row_is_named_and_its_case_run_again_and_other_axes_are_refused(cluster, fmu_dir, tmp_path):
    """Issue 22: a half-written last row of sweep.csv was read back as done and the next row
    glued onto it (one case lost, one malformed row, exit 0); a rerun over a subset of the axes
    mixed rows of 13 and 14 columns, exit 0."""
    out = tmp_path / "sweep"
    first = sweep(fmu_dir, out, *TWO, scheduler=cluster)
    assert first.returncode == 0, first.stderr
    table = (out / "sweep.csv").read_bytes()

    subset = sweep(fmu_dir, out, TWO[0], scheduler=cluster)
    assert subset.returncode != 0
    assert (
        "holds a sweep over (topdrive.wob_setpoint, topdrive.speed_setpoint), "
        "this grid is over (topdrive.wob_setpoint)" in subset.stderr
    ), subset.stderr
    assert "Traceback" not in subset.stderr, subset.stderr
    assert (out / "sweep.csv").read_bytes() == table

    # A crash mid-write, as the old sweep.py could leave it: the last case's row half written
    # and no record of it.
    lines = table.decode().splitlines(keepends=True)
    (out / "sweep.csv").write_text("".join(lines[:-1]) + lines[-1][: len(lines[-1]) // 2])
    last = lines[-1].split(",")[0]
    (out / "cases" / (hashlib.sha1(last.encode()).hexdigest() + ".json")).unlink()
    again = sweep(fmu_dir, out, *TWO, scheduler=cluster)
    assert again.returncode == 0, again.stderr
    assert "its last line is torn" in again.stderr and "1 to run" in again.stderr, again.stderr
    once_each(out, TWO_KEYS)


def test_an_empty_sweep_csv_is_a_new_sweep(cluster, fmu_dir, tmp_path):
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "sweep.csv").write_bytes(b"")
    done = sweep(fmu_dir, out, TWO[0], scheduler=cluster)
    assert done.returncode == 0, done.stderr
    once_each(out, [f"topdrive.wob_setpoint={w}" for w in ("50000", "100000")])


def test_an_unreachable_scheduler_is_one_line(fmu_dir, tmp_path):
    nobody = f"tcp://127.0.0.1:{free_port()}"
    done = sweep(fmu_dir, tmp_path / "sweep", TWO[0], scheduler=nobody,
                 env={"DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "2s"})
    assert done.returncode != 0
    assert f"sweep.py: cannot reach the Dask scheduler at {nobody}" in done.stderr, done.stderr
    assert "Traceback" not in done.stderr, done.stderr
