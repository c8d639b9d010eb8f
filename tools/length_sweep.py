"""Stick-slip severity of each top-drive control mode over string length × WOB (issue 24): the
vertical well of scenarios/vertical-3200m.toml with its drill pipe set so the whole string
(kelly, DP, 390 m HWDP, 20 m BHA) is each length, the DP in ~130 m segments as the thesis's,
the control gains and the auto-driller's WOB ramp retuned at each length and WOB as the export
tunes them (the scenario's `wob_ramp_rate = "tuned"`; `--ramp none`: the plain auto-driller). `drillsim sweep` varies FMU
parameters and inputs of one export; the DP length is the string unit's configuration and the
gains are made from it at export, so each length is its own scenario. Each case is one
`drillsim run --monolithic --skip bha` (the in-process physics, the same results as the FMUs:
README), severity and stuck fraction as the run prints them, over the last --window seconds.
Each case runs --stop seconds, longer where the ramp takes more: until --settle seconds after
the ramp has brought the WOB set-point on (the ramp as `drillsim check` prints it).

    .venv/bin/python tools/length_sweep.py [--lengths 1000,2000,3220,4000,5000]
        [--wob 60e3,80e3,100e3,120e3] [--stop 40] [--settle 30] [--window 10] [--ramp tuned|none]
        [--drillsim target/release/drillsim]

Prints a Markdown table (severity / stuck fraction per cell) and writes the rows to --out as CSV.
"""

import argparse
import csv
import json
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "scenarios" / "vertical-3200m.toml"
# What of the string is not drill pipe: kelly 10 m, HWDP 390 m, BHA 20 m.
NOT_DP = 420.0
SEGMENT = 130.0
MODES = ("stiff", "soft_torque", "z_torque")


def scenario(length, wob, directory):
    """vertical-3200m.toml with the DP making the string `length` metres, the survey below it,
    at the WOB set-point `wob` (in the file, so the export tunes the ramp to it)."""
    text = SCENARIO.read_text()
    old = "wob_setpoint = 80e3"
    assert old in text, "scenarios/vertical-3200m.toml's WOB set-point changed"
    text = text.replace(old, f"wob_setpoint = {wob}")
    dp = length - NOT_DP
    old = 'length = 2800.0\nouter_diameter = 0.101\ninner_diameter = 0.082\nsegments = 22'
    assert old in text, "scenarios/vertical-3200m.toml's DP section changed"
    text = text.replace(old, f"length = {dp:.1f}\nouter_diameter = 0.101\ninner_diameter = 0.082\n"
                              f"segments = {max(1, round(dp / SEGMENT))}")
    text = text.replace("md = 3300.0", f"md = {length + 80:.1f}")
    path = pathlib.Path(directory) / f"vertical-{length:.0f}m-{wob:.0f}N.toml"
    path.write_text(text)
    return path


def ramp_rate(drillsim, path):
    """The auto-driller's WOB ramp [N/s] the export gives the scenario (0: none)."""
    done = subprocess.run([drillsim, "check", str(path)], capture_output=True, text=True)
    if done.returncode:
        sys.exit(f"drillsim check {path}: {done.stderr.strip()}")
    m = re.search(r"auto-driller WOB ramp ([0-9.]+) kN/s", done.stdout)
    return float(m[1]) * 1e3 if m else 0.0


def run(drillsim, path, mode, stop, args, out):
    cmd = [drillsim, "run", str(path), "--monolithic", "--skip", "bha", "--stop", str(stop),
           "--window", str(args.window), "--record", "0.01", "--no-plots", "--out", str(out),
           "--with", f"top_drive.control.mode={mode}"]
    if args.ramp == "none":
        cmd += ["--with", "top_drive.autodriller.wob_ramp_rate=0"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode:
        sys.exit(f"{' '.join(cmd)}: {done.stderr.strip()}")
    s = json.loads((out / "summary.json").read_text())
    return s["stick_slip"]["severity"], s["stick_slip"]["stuck_fraction"], s["mean_wob"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lengths", default="1000,2000,3220,4000,5000")
    ap.add_argument("--wob", default="60e3,80e3,100e3,120e3")
    ap.add_argument("--stop", type=float, default=40.0)
    ap.add_argument("--settle", type=float, default=30.0,
                    help="run at least this long after the ramp has brought the WOB on [s]")
    ap.add_argument("--window", type=float, default=10.0)
    ap.add_argument("--ramp", choices=["tuned", "none"], default="tuned",
                    help="the scenario's tuned WOB ramp, or none (the plain auto-driller)")
    ap.add_argument("--drillsim", default=str(ROOT / "target" / "release" / "drillsim"))
    ap.add_argument("--out", default="out/length-sweep.csv")
    args = ap.parse_args()
    lengths = [float(x) for x in args.lengths.split(",")]
    wobs = [float(x) for x in args.wob.split(",")]
    rows = []
    print("| string | mode | " + " | ".join(f"{w / 1e3:.0f} kN" for w in wobs) + " |")
    print("|---|---|" + "---|" * len(wobs))
    with tempfile.TemporaryDirectory() as tmp:
        for length in lengths:
            paths = {wob: scenario(length, wob, tmp) for wob in wobs}
            rates = {wob: 0.0 if args.ramp == "none" else ramp_rate(args.drillsim, p) for wob, p in paths.items()}
            stops = {wob: max(args.stop, wob / r + args.settle) if r > 0 else args.stop for wob, r in rates.items()}
            if args.ramp == "tuned":
                print(f"| {length / 1e3:.2f} km | WOB ramp | "
                      + " | ".join(f"{rates[w] / 1e3:.1f} kN/s, {stops[w]:.0f} s" for w in wobs) + " |", flush=True)
            for mode in MODES:
                cells = []
                for wob in wobs:
                    severity, stuck, mean_wob = run(args.drillsim, paths[wob], mode, stops[wob], args,
                                                    pathlib.Path(tmp) / "run")
                    rows.append(dict(length_m=length, mode=mode, wob_setpoint_N=wob, ramp_N_per_s=rates[wob],
                                     stop_s=stops[wob], severity=severity, stuck_fraction=stuck,
                                     mean_wob_N=mean_wob))
                    cells.append(f"{severity:.2f} / {100 * stuck:.0f} %")
                print(f"| {length / 1e3:.2f} km | {mode} | " + " | ".join(cells) + " |", flush=True)
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
