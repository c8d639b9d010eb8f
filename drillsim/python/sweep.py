"""The worker side of `drillsim sweep`: run the cases `drillsim sweep` wrote on a Dask cluster.

    sweep.py CASES.json --out DIR [--workers N | --scheduler tcp://HOST:PORT]

Each case is one `drillsim run` on the FMUs, in a worker process. The FMUs and the scenario reach
the workers as a worker plugin: the scheduler keeps it and sets it up on every worker that joins,
a restarted one too, and it unpacks them once per host. So a worker needs no shared file system,
only a `drillsim` binary (DRILLSIM on the worker, else the client's path if it exists there, else
`drillsim` on PATH) and this Python with `distributed`; and nothing a case needs lives on one
worker only, so the cases of a worker lost mid-run are run by the others (the scheduler
reschedules them).

Every finished case is written as its own record, DIR/cases/<sha1 of its key>.json, and
DIR/sweep.csv is rebuilt from the records as cases finish and at the end, both to a temporary
name, synced and renamed: a crash or a full disk mid-write leaves every record written before and
never a half row that reads as done. A rerun skips the cases recorded with status ok; a torn or
malformed record or sweep.csv row is named and its case runs again; an empty sweep.csv is a new
sweep; records or a sweep.csv over other axes are refused. A case that fails (exit status,
timeout, no summary, or the workers it ran on died under it) is recorded with its error; the
others go on. A case that completes with a coupling that does not hold (summary.json
`coupling.holds` false) keeps its numbers with status "coupling". DIR/sweep.json gets the
throughput and the engine's overhead. What stops the sweep (an unreachable scheduler, a cluster
lost mid-run, a file that cannot be written) is said in one line, with a non-zero exit.
"""

import argparse
import contextlib
import csv
import hashlib
import io
import json
import logging
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from distributed import Client, LocalCluster, WorkerPlugin, as_completed, get_worker
from distributed.scheduler import KilledWorker
from tqdm import tqdm

RESULT_COLUMNS = [
    "status",
    "severity",
    "stuck_fraction",
    "wob_N",
    "rop_m_per_h",
    "surface_torque_N_m",
    "mse_Pa",
    "whirl",
    "case_wall_s",
    "case_cpu_s",
    "error",
]
STATUSES = ("ok", "failed", "coupling")
# How often one case is submitted again when the cluster, not the case, failed it.
ATTEMPTS = 3
# sweep.csv is rebuilt from the records at most this often while cases finish [s] (and at the end).
CSV_INTERVAL = 1.0


class Stop(Exception):
    """What ends the sweep: its one line for stderr."""


def say(message):
    print(f"sweep.py: {message}", file=sys.stderr)


def unpack(files):
    """Write {name: bytes} once per host into a directory named by their hash; return it."""
    digest = hashlib.sha256()
    for name in sorted(files):
        digest.update(name.encode())
        digest.update(files[name])
    target = Path(tempfile.gettempdir()) / f"drillsim-sweep-{digest.hexdigest()[:16]}"
    if not (target / ".complete").exists():
        staging = Path(tempfile.mkdtemp(prefix=target.name + "-", dir=target.parent))
        for name, data in files.items():
            (staging / name).write_bytes(data)
        (staging / ".complete").write_bytes(b"")
        try:
            staging.rename(target)
        except OSError:
            # Another worker process on this host got there first.
            shutil.rmtree(staging, ignore_errors=True)
    return target


class SweepFiles(WorkerPlugin):
    """The FMUs and the scenario on every worker. Scattered instead, they lived on the workers
    that held them, and a case whose worker died with them ended the sweep in a traceback."""

    idempotent = True

    def __init__(self, files):
        self.files = files
        digest = hashlib.sha256(b"".join(files[n] for n in sorted(files))).hexdigest()[:16]
        self.name = f"drillsim-sweep-{digest}"

    def setup(self, worker):
        unpack(self.files)

    def home(self):
        return unpack(self.files)


def run_case(case, files, options, with_args, client_drillsim, timeout):
    """One case on a worker: `drillsim run` on the unpacked FMUs; the row for sweep.csv."""
    started = time.perf_counter()
    cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    row = {"status": "failed", "error": ""}
    try:
        home = get_worker().plugins[files].home()
        drillsim = os.environ.get("DRILLSIM") or (
            client_drillsim if Path(client_drillsim).exists() else shutil.which("drillsim")
        )
        if not drillsim:
            raise RuntimeError("no drillsim binary on this worker (set DRILLSIM or put it on PATH)")
        with tempfile.TemporaryDirectory(prefix="drillsim-case-") as out:
            command = [drillsim, "run", str(home / "scenario.toml"), "--fmus", str(home)]
            command += ["--out", out, "--no-plots", *options]
            for w in with_args:
                command += ["--with", w]
            for s in case["set"]:
                command += ["--set", s]
            done = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
            if done.returncode != 0:
                lines = [l for l in done.stderr.splitlines() if l.strip()]
                raise RuntimeError(lines[-1] if lines else f"exit status {done.returncode}")
            summary = json.loads((Path(out) / "summary.json").read_text())
        stick = summary.get("stick_slip") or {}
        probes = summary.get("probes") or []
        row.update(
            status="ok",
            severity=stick.get("severity"),
            stuck_fraction=stick.get("stuck_fraction"),
            wob_N=summary.get("mean_wob"),
            rop_m_per_h=None if summary.get("mean_rop") is None else summary["mean_rop"] * 3600,
            surface_torque_N_m=summary.get("mean_surface_torque"),
            mse_Pa=summary.get("mean_mse"),
            # The bit's probe; a run without the BHA unit has none.
            whirl=probes[0].get("whirl") if probes else "",
        )
        coupling = summary.get("coupling") or {}
        if coupling.get("holds") is False:
            # The run completed but its numbers are the coupling's, not the model's: kept, and
            # marked so the map leaves the cell out (docs/PORTS.md §6.4).
            row.update(
                status="coupling",
                error=f"the coupling does not hold at this step: {coupling.get('signal')} alternates "
                f"(step alternation {coupling.get('step_alternation'):.3g}); use a smaller --step",
            )
    except subprocess.TimeoutExpired:
        row["error"] = f"timed out after {timeout} s"
    except Exception as e:  # any failure is the case's, recorded, not the sweep's
        row["error"] = str(e)
    row["case_wall_s"] = time.perf_counter() - started
    # The run's own CPU time (its process, reaped): on a loaded machine wall time per case
    # grows with the other load, CPU time does not, so it tells the engine from the machine.
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    row["case_cpu_s"] = (cpu.ru_utime - cpu_before.ru_utime) + (cpu.ru_stime - cpu_before.ru_stime)
    return case["key"], row


def write_whole(path, data):
    """`data` as `path`, whole or not at all: written to a temporary name beside it, synced and
    renamed over it, the directory synced. A crash or a full disk mid-write leaves the old file
    (or none), never a torn one; the error names `path`."""
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(temporary, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, path)
        directory = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(directory)
        finally:
            os.close(directory)
    except OSError as e:
        try:
            temporary.unlink(missing_ok=True)
        except OSError:
            pass
        raise Stop(f"cannot write {path}: {e.strerror or e}") from None


def record_name(key):
    return hashlib.sha1(key.encode()).hexdigest() + ".json"


def axes_text(axes):
    return f"({', '.join(axes)})"


def other_grid(where, held, axes):
    return Stop(
        f"{where} holds a sweep over {axes_text(held)}, this grid is over {axes_text(axes)}; "
        "use another --out, or remove it to start again"
    )


def read_records(cases, axes):
    """The records in DIR/cases by key. A torn or malformed one is named and set aside as
    NAME.torn (its case runs again); a temporary file a crash left is removed; records over
    other axes are refused."""
    records = {}
    if not cases.is_dir():
        return records
    for path in sorted(cases.iterdir()):
        if path.name.startswith(".") and path.name.endswith(".tmp"):
            path.unlink(missing_ok=True)
            continue
        if path.suffix != ".json":
            continue
        try:
            record = json.loads(path.read_bytes())
            whole = (
                isinstance(record.get("key"), str)
                and path.name == record_name(record["key"])
                and isinstance(record.get("axes"), list)
                and isinstance(record.get("inputs"), dict)
                and record.get("row", {}).get("status") in STATUSES
            )
        except (ValueError, AttributeError):
            whole = False
        if not whole:
            path.replace(path.with_name(path.name + ".torn"))
            say(f"{path} is torn or malformed: set aside as {path.name}.torn, its case runs again")
            continue
        if record["axes"] != axes:
            raise other_grid(cases, record["axes"], axes)
        records[record["key"]] = record
    return records


def read_table(path, axes):
    """The rows of an existing sweep.csv, as records (for a sweep.csv written before there were
    records, or rows whose records are gone). An empty file is a new sweep; a torn last row or a
    malformed row is named and its case runs again; a header over other axes is refused."""
    if not path.exists():
        return {}
    text = path.read_bytes().decode(errors="replace")
    if not text.endswith("\n"):
        cut = text.rfind("\n") + 1
        torn, text = text[cut:], text[:cut]
        if not text:
            say(f"{path} has no whole line ({torn[:60]!r}): a new sweep")
        else:
            say(f"{path}: its last line is torn ({torn[:60]!r}): its case runs again")
    rows = csv.reader(io.StringIO(text))
    header = next(rows, None)
    if not header:
        return {}
    if header[0] != "key" or header[-len(RESULT_COLUMNS) :] != RESULT_COLUMNS:
        raise Stop(f"{path} is not a sweep's table (its header is {','.join(header)[:200]})")
    held = header[1 : -len(RESULT_COLUMNS)]
    if held != axes:
        raise other_grid(path, held, axes)
    records = {}
    line = 1
    try:
        for row in rows:
            line += 1
            if len(row) != len(header) or row[1 + len(axes)] not in STATUSES:
                say(f"{path}: row {line} ({','.join(row)[:60]!r}) is malformed: its case runs again")
                continue
            records[row[0]] = {
                "key": row[0],
                "axes": axes,
                "inputs": dict(zip(axes, row[1 : 1 + len(axes)])),
                "row": dict(zip(RESULT_COLUMNS, row[1 + len(axes) :])),
            }
    except csv.Error as e:
        say(f"{path}: from row {line} on it is malformed ({e}): those cases run again")
    return records


def write_table(path, records, axes, order):
    """sweep.csv from the records: the grid's cases in its order, then any other case kept."""
    rank = {key: i for i, key in enumerate(order)}
    keys = sorted(records, key=lambda k: (rank.get(k, len(rank)), k))
    text = io.StringIO()
    writer = csv.writer(text)
    writer.writerow(["key", *axes, *RESULT_COLUMNS])
    for key in keys:
        r = records[key]
        row = r["row"]
        writer.writerow([key, *(r["inputs"].get(x, "") for x in axes), *(row.get(c, "") for c in RESULT_COLUMNS)])
    write_whole(path, text.getvalue().encode())


def connect(a):
    """The client, and what to close at the end; an unreachable scheduler or a local cluster
    that cannot start is one line."""
    if a.scheduler:
        try:
            return Client(a.scheduler), None
        except (OSError, TimeoutError) as e:
            raise Stop(f"cannot reach the Dask scheduler at {a.scheduler}: {e}") from None
    try:
        # One case per worker process at a time: a case is one single-threaded drillsim run.
        cluster = LocalCluster(
            n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
    except Exception as e:
        raise Stop(f"cannot start a local Dask cluster of {a.workers} workers: {e}") from None
    return Client(cluster), cluster


def sweep(a):
    plan = json.loads(Path(a.cases).read_text())
    out = Path(a.out)
    cases_dir = out / "cases"
    csv_path = out / "sweep.csv"
    axes = plan["axes"]
    order = [c["key"] for c in plan["cases"]]
    records = read_records(cases_dir, axes)
    cases_dir.mkdir(parents=True, exist_ok=True)
    for key, record in read_table(csv_path, axes).items():
        if key not in records:
            write_whole(cases_dir / record_name(key), json.dumps(record).encode())
            records[key] = record
    write_table(csv_path, records, axes, order)
    done = {k for k, r in records.items() if r["row"]["status"] == "ok"}
    todo = [c for c in plan["cases"] if c["key"] not in done]
    print(
        f"sweep: {len(plan['cases'])} cases, {len(done & set(order))} already in {cases_dir}, {len(todo)} to run",
        file=sys.stderr,
    )

    files = {p.name: p.read_bytes() for p in Path(plan["fmus"]).glob("*.fmu")}
    files["scenario.toml"] = plan["scenario_text"].encode()
    shipped = SweepFiles(files)
    client, cluster = connect(a)
    address = client.scheduler.address
    go_on = f"the cases done are recorded in {cases_dir}: run the sweep again to go on"
    lost = False
    try:
        workers = len(client.scheduler_info()["workers"])
        print(f"sweep: Dask cluster at {address}, {workers} workers", file=sys.stderr)
        client.register_plugin(shipped)
        stats = run_all(client, shipped, plan, todo, records, axes, order, out, workers)
    except (Stop, OSError, TimeoutError) as e:
        lost = client.status != "running"
        # sweep.csv as the records have it, if it can still be written (the disk may be full).
        try:
            write_table(csv_path, records, axes, order)
        except Stop:
            pass
        if isinstance(e, Stop):
            raise Stop(f"{e}; {go_on}") from None
        first = str(e).splitlines()[0] if str(e) else ""
        raise Stop(f"lost the Dask cluster at {address} ({type(e).__name__}: {first}); {go_on}") from None
    finally:
        if lost:
            # Closing, the client gives up reconnecting with a logged traceback: said above.
            logging.getLogger("distributed").setLevel(logging.CRITICAL)
        else:
            # The FMUs off a cluster that stays up for other sweeps (if they got on it).
            with contextlib.suppress(Exception):
                client.unregister_worker_plugin(shipped.name)
        client.close()
        if cluster is not None:
            cluster.close()
    write_whole(out / "sweep.json", json.dumps(stats, indent=1).encode())
    print(
        f"sweep: {len(todo)} cases in {stats['wall_s']:.1f} s on {workers} workers "
        f"({stats['cases_per_hour'] or 0:.0f} cases/h), {stats['cases_failed']} failed; "
        f"engine overhead {100 * (stats['engine_overhead_fraction'] or 0):.1f} % per case; {csv_path}",
        file=sys.stderr,
    )


def run_all(client, shipped, plan, todo, records, axes, order, out, workers):
    """Run `todo`, writing each case's record as it finishes and sweep.csv now and then."""
    started = time.perf_counter()
    cases_dir, csv_path = out / "cases", out / "sweep.csv"

    def submit(case, attempt):
        digest = hashlib.sha1(case["key"].encode()).hexdigest()
        return client.submit(
            run_case,
            case,
            shipped.name,
            plan["options"],
            plan["with"],
            plan["drillsim"],
            plan["case_timeout"],
            key=f"case-{digest}-{attempt}",
            pure=False,
        )

    running = {}
    for case in todo:
        running[submit(case, 0)] = (case, 0)
    pending = as_completed(list(running))
    failed, case_time, case_cpu, written = 0, 0.0, 0.0, time.monotonic()
    with tqdm(total=len(todo), unit="case", file=sys.stderr) as progress:
        for future in pending:
            case, attempt = running.pop(future)
            try:
                _, row = future.result()
            except KilledWorker as e:
                # The scheduler gave up on it: its workers died under it, time after time.
                row = {"status": "failed", "error": f"the Dask workers running it died ({e})"}
            except Exception as e:
                if client.status != "running":
                    raise Stop(f"lost the Dask scheduler at {client.scheduler.address}") from None
                if attempt + 1 < ATTEMPTS:
                    # Lost to the cluster, not failed: once more.
                    retry = submit(case, attempt + 1)
                    running[retry] = (case, attempt + 1)
                    pending.add(retry)
                    continue
                row = {"status": "failed", "error": f"the cluster did not run it: {type(e).__name__}: {e}"}
            failed += row["status"] != "ok"
            case_time += row.get("case_wall_s", 0.0)
            case_cpu += row.get("case_cpu_s", 0.0)
            record = {"key": case["key"], "axes": axes, "inputs": case["inputs"], "row": row}
            write_whole(cases_dir / record_name(case["key"]), json.dumps(record).encode())
            records[case["key"]] = record
            if time.monotonic() - written >= CSV_INTERVAL:
                write_table(csv_path, records, axes, order)
                written = time.monotonic()
            progress.update(1)
    write_table(csv_path, records, axes, order)
    wall = time.perf_counter() - started
    return {
        "cases_run": len(todo),
        "cases_failed": failed,
        "workers": workers,
        "wall_s": wall,
        "cases_per_hour": len(todo) / wall * 3600 if wall > 0 and todo else None,
        "case_wall_s_total": case_time,
        "case_cpu_s_total": case_cpu,
        # What the engine costs: worker time not spent inside a case's drillsim run, per case,
        # against the mean case (shipping the FMUs, scheduling, transfer, idle workers at the end).
        "engine_overhead_fraction": (wall * workers - case_time) / case_time if case_time > 0 else None,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases")
    ap.add_argument("--out", required=True)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler")
    try:
        sweep(ap.parse_args())
    except Stop as e:
        say(str(e))
        sys.exit(1)
    except KeyboardInterrupt:
        say("interrupted; the cases done are recorded, run the sweep again to go on")
        sys.exit(130)


if __name__ == "__main__":
    main()
