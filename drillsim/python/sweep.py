"""The worker side of `drillsim sweep`: run the cases `drillsim sweep` wrote on a Dask cluster.

    sweep.py CASES.json --out DIR [--workers N | --scheduler tcp://HOST:PORT]

Each case is one `drillsim run` on the FMUs, in a worker process: the FMUs and the scenario go
to the workers as bytes (scattered once), so a worker needs no shared file system, only a
`drillsim` binary (DRILLSIM on the worker, else the client's path if it exists there, else
`drillsim` on PATH) and this Python with `distributed`. Rows are appended to DIR/sweep.csv as
cases finish, so an interrupted sweep keeps what it did and a rerun skips the cases that are
there with status ok. A case that fails (exit status, timeout, no summary) is recorded with its
error; the others go on. A case that completes with a coupling that does not hold (summary.json
`coupling.holds` false) keeps its numbers with status "coupling". DIR/sweep.json gets the throughput and the engine's overhead.
"""

import argparse
import csv
import hashlib
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from distributed import Client, LocalCluster, as_completed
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


def unpack(files):
    """Write {name: bytes} once per worker into a directory named by their hash; return it."""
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


def run_case(case, files, options, with_args, client_drillsim, timeout):
    """One case on a worker: `drillsim run` on the unpacked FMUs; the row for sweep.csv."""
    started = time.perf_counter()
    cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    row = {"status": "failed", "error": ""}
    try:
        home = unpack(files)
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


def read_done(path, axes):
    """Keys of the cases sweep.csv already has with status ok; refuse a CSV of another grid."""
    if not path.exists():
        return set()
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        if header[1 : 1 + len(axes)] != axes:
            sys.exit(
                f"sweep.py: {path} holds another grid ({', '.join(header[1:-len(RESULT_COLUMNS)])}); "
                "use another --out or remove it"
            )
        return {r["key"] for r in reader if r["status"] == "ok"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases")
    ap.add_argument("--out", required=True)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler")
    a = ap.parse_args()
    plan = json.loads(Path(a.cases).read_text())
    out = Path(a.out)
    csv_path = out / "sweep.csv"
    axes = plan["axes"]
    done = read_done(csv_path, axes)
    todo = [c for c in plan["cases"] if c["key"] not in done]
    print(
        f"sweep: {len(plan['cases'])} cases, {len(done)} already in {csv_path}, {len(todo)} to run",
        file=sys.stderr,
    )
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        # One case per worker process at a time: a case is one single-threaded drillsim run.
        cluster = LocalCluster(
            n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
    workers = len(client.scheduler_info()["workers"])
    print(f"sweep: Dask cluster at {client.scheduler.address}, {workers} workers", file=sys.stderr)

    fresh = not csv_path.exists()
    # Older rows of cases run again (failed before) are dropped when they succeed now: the
    # file is rewritten at the end from the rows kept.
    started = time.perf_counter()
    files = {p.name: p.read_bytes() for p in Path(plan["fmus"]).glob("*.fmu")}
    files["scenario.toml"] = plan["scenario_text"].encode()
    # Scattered as one object: a dict given to scatter would put each file on the cluster under
    # its name as the key, where another sweep's topdrive.fmu could alias it.
    [shipped] = client.scatter([files], broadcast=True)
    futures = [
        client.submit(
            run_case,
            case,
            shipped,
            plan["options"],
            plan["with"],
            plan["drillsim"],
            plan["case_timeout"],
            key=f"case-{hashlib.sha1(case['key'].encode()).hexdigest()}",
            pure=False,
        )
        for case in todo
    ]
    by_key = {c["key"]: c for c in plan["cases"]}
    failed = 0
    case_time = 0.0
    case_cpu = 0.0
    with csv_path.open("a", newline="") as f:
        writer = csv.writer(f)
        if fresh:
            writer.writerow(["key", *axes, *RESULT_COLUMNS])
        for future in tqdm(as_completed(futures), total=len(futures), unit="case", file=sys.stderr):
            key, row = future.result()
            failed += row["status"] != "ok"
            case_time += row["case_wall_s"]
            case_cpu += row["case_cpu_s"]
            inputs = by_key[key]["inputs"]
            writer.writerow([key, *(inputs[x] for x in axes), *(row.get(c, "") for c in RESULT_COLUMNS)])
            f.flush()
    wall = time.perf_counter() - started
    client.close()
    # Keep one row per case: the latest (a failed case run again and now ok replaces its row).
    with csv_path.open(newline="") as f:
        rows = list(csv.reader(f))
    latest = {}
    for r in rows[1:]:
        latest[r[0]] = r
    with csv_path.open("w", newline="") as f:
        csv.writer(f).writerows([rows[0], *latest.values()])
    stats = {
        "cases_run": len(todo),
        "cases_failed": failed,
        "workers": workers,
        "wall_s": wall,
        "cases_per_hour": len(todo) / wall * 3600 if wall > 0 and todo else None,
        "case_wall_s_total": case_time,
        "case_cpu_s_total": case_cpu,
        # What the engine costs: worker time not spent inside a case's drillsim run, per case,
        # against the mean case (scatter, scheduling, transfer, idle workers at the end).
        "engine_overhead_fraction": (wall * workers - case_time) / case_time if case_time > 0 else None,
    }
    (out / "sweep.json").write_text(json.dumps(stats, indent=1))
    print(
        f"sweep: {len(todo)} cases in {wall:.1f} s on {workers} workers "
        f"({stats['cases_per_hour'] or 0:.0f} cases/h), {failed} failed; "
        f"engine overhead {100 * (stats['engine_overhead_fraction'] or 0):.1f} % per case; {csv_path}",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
