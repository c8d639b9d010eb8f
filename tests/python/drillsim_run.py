"""Run `drillsim run` on the exported FMUs and read what it wrote (results.csv, summary.json)."""

import json
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
UNITS = ["topdrive", "drillstring", "bha", "bitrock"]


def require(fmu_dir, *units):
    """Skip (never pass) when a needed unit has not been exported yet."""
    missing = [u for u in units if not (pathlib.Path(fmu_dir) / f"{u}.fmu").exists()]
    if missing:
        pytest.skip(f"needs {', '.join(m + '.fmu' for m in missing)}: not exported by drillsim build yet")


def table(path):
    """A CSV with `name [unit]` headers as a numpy record array named without the units."""
    with open(path) as f:
        header = [h.split(" [")[0] for h in f.readline().strip().split(",")]
    return np.genfromtxt(path, delimiter=",", skip_header=1, names=header, deletechars="")


class Run:
    def __init__(self, out, results="results.csv"):
        self.out = pathlib.Path(out)
        self.summary = json.loads((self.out / "summary.json").read_text())
        self.results = self.out / results
        if self.results.suffix != ".csv":
            self.data, self.names = None, []  # a Parquet file: read by the test itself
            return
        # The header is `name [unit]` per column (SI, the FMUs' units): names without units.
        data = table(self.results)
        self.data = data
        self.names = list(data.dtype.names)

    def __getitem__(self, name):
        return self.data[name]

    def tail(self, name, seconds):
        t = self.data["time"]
        return self.data[name][t >= t[-1] - seconds]


def drillsim(fmu_dir, out, scenario=None, stop=None, step=None, monolithic=False, skip=(), sets=(), record=None, window=None, scheme=None, check=True, withs=(), extra=(), results="results.csv"):
    """`drillsim run` with the FMUs in fmu_dir (None: export them from the scenario into
    out/fmus); scenario is a name in scenarios/ or a path; results: the results file's name
    (--results); extra: further arguments. Returns a Run with the run's stderr (or the
    CompletedProcess if check=False and it failed)."""
    cmd = ["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "run"]
    if scenario:
        path = pathlib.Path(scenario)
        cmd.append(str(path if path.suffix == ".toml" else SCENARIOS / f"{scenario}.toml"))
    cmd += ["--out", str(out), "--no-plots"]
    if fmu_dir is not None:
        cmd += ["--fmus", str(fmu_dir)]
    if stop is not None:
        cmd += ["--stop", repr(stop)]
    if step is not None:
        cmd += ["--step", repr(step)]
    if record is not None:
        cmd += ["--record", repr(record)]
    if window is not None:
        cmd += ["--window", repr(window)]
    if monolithic:
        cmd.append("--monolithic")
    if scheme is not None:
        cmd += ["--scheme", scheme]
    for s in skip:
        cmd += ["--skip", s]
    for s in sets:
        cmd += ["--set", s]
    for w in withs:
        cmd += ["--with", w]
    if results != "results.csv":
        cmd += ["--results", results]
    cmd += list(extra)
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        if check:
            raise AssertionError(f"{' '.join(cmd)} failed:\n{done.stderr[-3000:]}")
        return done
    run = Run(out, results)
    run.stderr = done.stderr
    return run
