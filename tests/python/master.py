"""An independent co-simulation master in Python: the same FMUs driven through
fmpy.fmi2.FMU2Slave with the same scheme as the Rust master (master/src/):

- chain topdrive -> drillstring -> bha -> bitrock (docs/PORTS.md), missing units bridged, a
  prescribed-motion source at the top when the top drive is missing
  (position = velocity * t, angle = speed * t, Q = mean + amplitude * sin(frequency * t));
- initialization: Gauss-Seidel sweeps over the ports in initialization mode until the port
  values stop changing (at most 20), exit, three more sweeps;
- fixed step, Gauss-Seidel bottom-up: each unit takes its inputs from the latest outputs, steps,
  and publishes its outputs; the time is t0 + n * h. Also Gauss-Seidel top-down and Jacobi
  (every unit takes the outputs of the previous communication point), as other masters step;
- the optional interface linearisation outputs are connected where both sides offer them;
- a schedule (the SSP's `drillsim.schedule` annotation, `read_schedule`) sets inputs and
  tunable parameters at communication points before the step from there, at once or along a
  ramp from the value when the ramp starts (master/src/schedule.rs).

Usable as a module (`simulate(...)`) and as a script that writes a CSV and prints
`real_time_factor X`.
"""

import argparse
import json
import math
import pathlib
import shutil
import sys
import tempfile
import time as clock

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

# docs/PORTS.md §3, top down: unit, upper port, lower port.
CHAIN = [("topdrive", None, "quill"), ("drillstring", "top", "bottom"), ("bha", "top", "bit"), ("bitrock", "bit", None)]
MOTION = ["position", "velocity", "angle", "speed"]
EFFORT = ["force", "torque"]
# The optional interface linearisation (docs/PORTS.md), connected where both sides have it.
LINEARISATION = ["force_d_position", "force_d_velocity", "force_d_time", "torque_d_force", "torque_d_speed",
                 "reference_time", "reference_position", "reference_velocity", "reference_speed"]
SCHEMES = ("gauss-seidel", "gauss-seidel-top-down", "jacobi")


class Source:
    """Prescribed motion at `port` (the Rust master's master/source.rs)."""

    name = "source"

    def __init__(self, port, motion):
        self.port = port
        self.m = motion
        self.t = 0.0
        self.outputs = {f"{port}_{f}": f for f in MOTION}
        self.outputs["mud_flow_rate"] = "flow"

    def value(self, var):
        m, t = self.m, self.t
        f = self.outputs[var]
        if f == "position":
            return m["velocity"] * t
        if f == "velocity":
            return m["velocity"]
        if f == "angle":
            return m["speed"] * t
        if f == "speed":
            return m["speed"]
        return m["flow_mean"] + m["flow_amplitude"] * math.sin(m["flow_frequency"] * t)


class Unit:
    def __init__(self, name, path, tmp):
        self.name = name
        self.md = read_model_description(str(path))
        self.dir = extract(str(path), unzipdir=str(tmp / name))
        self.var = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)

    def real(self, name, causality):
        v = self.var.get(name)
        if v is None or v.type != "Real" or v.causality != causality:
            raise ValueError(f"{self.name}.{name} must be a Real {causality} (docs/PORTS.md)")
        return v.valueReference


def assemble(fmu_dir, motion, skip=(), tmp=None, linearisation=True):
    """Units in chain order (a source first when the top drive is missing) and connections
    [(from_index, from_var, to_index, to_var)]."""
    tmp = pathlib.Path(tmp or tempfile.mkdtemp(prefix="fmpy-master-"))
    present = [(n, up, low) for n, up, low in CHAIN if (pathlib.Path(fmu_dir) / f"{n}.fmu").exists() and n not in skip]
    if not present:
        raise FileNotFoundError(f"no unit FMUs in {fmu_dir}")
    slaves, links = [], []
    if present[0][0] != "topdrive":
        port = present[0][1]
        slaves.append(Source(port, motion))
        links.append((None, port))
    for n, up, low in present:
        slaves.append(Unit(n, pathlib.Path(fmu_dir) / f"{n}.fmu", tmp))
        links.append((up, low))
    connections = []
    for upper in range(len(slaves) - 1):
        lower = upper + 1
        down, up = links[upper][1], links[lower][0]
        if down is None or up is None:
            continue
        for f in MOTION:
            connections.append((upper, f"{down}_{f}", lower, f"{up}_{f}"))
        if not isinstance(slaves[upper], Source):
            a, b = slaves[upper].var.get(f"{down}_motion_time"), slaves[lower].var.get(f"{up}_motion_time")
            if linearisation and a is not None and b is not None and a.causality == "output" and b.causality == "input":
                connections.append((upper, f"{down}_motion_time", lower, f"{up}_motion_time"))
        if isinstance(slaves[upper], Source):
            continue
        for f in EFFORT:
            connections.append((lower, f"{up}_{f}", upper, f"{down}_{f}"))
        for f in LINEARISATION if linearisation else ():
            a, b = slaves[lower].var.get(f"{up}_{f}"), slaves[upper].var.get(f"{down}_{f}")
            if a is not None and b is not None and a.causality == "output" and b.causality == "input":
                connections.append((lower, f"{up}_{f}", upper, f"{down}_{f}"))
    for to in range(1, len(slaves)):
        v = slaves[to].var.get("mud_flow_rate")
        if v is not None and v.causality == "input":
            connections.append((0, "mud_flow_rate", to, "mud_flow_rate"))
    return slaves, connections, tmp


def recorded_columns(slaves, connections):
    cols = []
    for i, s in enumerate(slaves):
        if isinstance(s, Source):
            cols += [(i, n) for n in s.outputs]
            continue
        inputs = {c[3] for c in connections if c[2] == i}
        for v in s.md.modelVariables:
            if v.type != "Real":
                continue
            # Arrays: the probes and the virtual sensors only (as the Rust master records).
            arrayed = v.name.startswith(("probe", "sensor"))
            if (v.causality == "output" and ("[" not in v.name or arrayed)) or v.name in inputs:
                cols.append((i, v.name))
    return cols


INITS = ("iterate", "once-bottom-up", "once-top-down")


def read_schedule(ssp):
    """The changes of an SSP's `drillsim.schedule` annotation: [{at, ramp, component,
    variable, value, when}] in the file's order; `when` is None or the condition the change
    waits for from `at` on, {component, variable, above, threshold}."""
    import xml.etree.ElementTree as ET
    import zipfile
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    changes = []
    for annotation in root.iter("{http://ssp-standard.org/SSP1/SystemStructureCommon}Annotation"):
        if annotation.get("type") != "drillsim.schedule":
            continue
        for c in annotation.iter("{urn:drillsim:schedule}Change"):
            when = None
            if c.get("whenComponent") is not None:
                above = c.get("whenAbove") is not None
                when = {"component": c.get("whenComponent"), "variable": c.get("whenVariable"), "above": above,
                        "threshold": float(c.get("whenAbove") if above else c.get("whenBelow"))}
            changes.append({"at": float(c.get("at")), "ramp": float(c.get("ramp")), "component": c.get("component"),
                            "variable": c.get("variable"), "value": float(c.get("value")), "when": when})
    return changes


def simulate(fmu_dir, stop, step, motion, record=1e-3, skip=(), start=0.0, scheme="gauss-seidel", init="iterate", linearisation=True, parameters=None, schedule=()):
    """Run and return (columns, rows as a 2-D array, wall seconds of the stepping loop).
    `scheme`: Gauss-Seidel bottom-up (the default), Gauss-Seidel top-down, or Jacobi (every
    unit from the same point with the previous step's outputs). `init`: iterate the ports in
    initialization mode (the default), or enter and leave it once per unit, bottom-up or
    top-down, exchanging nothing (what a container FMU does). `linearisation`: connect the
    optional interface linearisation where both sides offer it. `parameters`: {"unit.name":
    value} of Real parameters, set before initialization. `schedule`: `read_schedule`'s changes
    of Real and Boolean inputs and tunable parameters."""
    if scheme not in SCHEMES:
        raise ValueError(f"scheme {scheme!r} is not one of {SCHEMES}")
    if init not in INITS:
        raise ValueError(f"init {init!r} is not one of {INITS}")
    slaves, connections, tmp = assemble(fmu_dir, motion, skip, linearisation=linearisation)
    try:
        return _run(slaves, connections, stop, step, record, start, scheme, init, parameters or {}, schedule)
    finally:
        for s in slaves:
            if isinstance(s, Unit):
                try:
                    s.fmu.terminate()
                    s.fmu.freeInstance()
                except Exception:
                    pass
        shutil.rmtree(tmp, ignore_errors=True)


def _run(slaves, connections, stop, step, record, start, scheme, init, parameters, schedule=()):
    signals = {}
    # In time order; each change: its slave, its value reference and type, the ramp's start value.
    pending = []
    for c in sorted(schedule, key=lambda c: c["at"]):
        unit = next(s for s in slaves if s.name == c["component"])
        var = unit.var[c["variable"]]
        when = c.get("when")
        if when is not None:
            watched = next(s for s in slaves if s.name == when["component"])
            when = dict(when, fmu=watched.fmu, vr=watched.var[when["variable"]].valueReference)
        pending.append(dict(c, unit=unit, vr=var.valueReference, type=var.type, start=None, when=when, started=None))

    def apply_schedule(t, h):
        for c in [c for c in pending if t >= c["at"] - 1e-6 * h]:
            fmu, vr = c["unit"].fmu, [c["vr"]]
            if c["started"] is None:
                w = c["when"]
                if w is not None:
                    now = w["fmu"].getReal([w["vr"]])[0]
                    if not (now > w["threshold"] if w["above"] else now < w["threshold"]):
                        continue
                c["started"] = t if w is not None else c["at"]
            share = 1.0
            if c["ramp"] > 0:
                if c["start"] is None:
                    c["start"] = fmu.getReal(vr)[0]
                share = min(max((t - c["started"]) / c["ramp"], 0.0), 1.0)
            value = c["value"] if share >= 1.0 else c["start"] + (c["value"] - c["start"]) * share
            if c["type"] == "Real":
                fmu.setReal(vr, [value])
            elif c["type"] == "Boolean":
                fmu.setBoolean(vr, [value == 1.0])
            else:
                fmu.setInteger(vr, [int(value)])
            if share >= 1.0:
                pending.remove(c)
    # Which outputs each unit publishes and which inputs it takes, with their value
    # references, worked out once: the step loop below only moves numbers.
    publishes, takes = [], []
    for i, s in enumerate(slaves):
        names = list(dict.fromkeys(c[1] for c in connections if c[0] == i))
        ins = [c for c in connections if c[2] == i]
        fmu = not isinstance(s, Source)
        publishes.append((names, [s.real(n, "output") for n in names] if fmu else None))
        takes.append(([(c[0], c[1]) for c in ins], [s.real(c[3], "input") for c in ins] if fmu else None))

    def publish(i):
        s, (names, vrs) = slaves[i], publishes[i]
        if vrs is None:
            for n in names:
                signals[(i, n)] = s.value(n)
        elif names:
            for n, v in zip(names, s.fmu.getReal(vrs)):
                signals[(i, n)] = v

    def take(i, values=signals):
        keys, vrs = takes[i]
        if keys and vrs is not None:
            slaves[i].fmu.setReal(vrs, [values[k] for k in keys])

    def sweep():
        for i in reversed(range(len(slaves))):
            take(i)
            publish(i)

    for s in slaves:
        if isinstance(s, Source):
            s.t = start
        else:
            s.fmu.instantiate()
            s.fmu.setupExperiment(startTime=start, stopTime=stop)
            for key, value in parameters.items():
                unit, name = key.split(".", 1)
                if unit == s.name:
                    s.fmu.setReal([s.var[name].valueReference], [value])
    if init == "iterate":
        for s in slaves:
            if not isinstance(s, Source):
                s.fmu.enterInitializationMode()
        for i in range(len(slaves)):
            publish(i)
        previous = dict(signals)
        for _ in range(20):
            sweep()
            settled = all(abs(signals[k] - previous[k]) <= 1e-12 * (abs(signals[k]) + abs(previous[k])) + 1e-300 for k in signals)
            previous = dict(signals)
            if settled:
                break
        for s in slaves:
            if not isinstance(s, Source):
                s.fmu.exitInitializationMode()
        for _ in range(3):
            sweep()
    else:
        # Once per unit, nothing exchanged: every input keeps its start value.
        order = list(range(len(slaves))) if init == "once-top-down" else list(reversed(range(len(slaves))))
        for i in order:
            if not isinstance(slaves[i], Source):
                slaves[i].fmu.enterInitializationMode()
                slaves[i].fmu.exitInitializationMode()
        for i in range(len(slaves)):
            publish(i)

    cols = recorded_columns(slaves, connections)
    by_slave = {}
    for i, n in cols:
        by_slave.setdefault(i, []).append(n)

    recorded = [(s, by_slave.get(i, []), None if isinstance(s, Source) else [s.var[n].valueReference for n in by_slave.get(i, [])])
                for i, s in enumerate(slaves)]

    def row(t):
        r = [t]
        for s, names, vrs in recorded:
            if vrs is None:
                r += [s.value(n) for n in names]
            elif names:
                r += s.fmu.getReal(vrs)
        return r

    # Full steps, then one shorter last step that lands on stop when step does not divide the
    # run (an FMU set up with that stop time refuses a step past it), as the Rust master.
    steps = max(math.ceil((stop - start) / step - 1e-6), 0)

    def point(n):
        return stop if n >= steps else start + n * step

    every = max(int(round(record / step)), 1)
    rows = [row(start)]
    began = clock.perf_counter()
    order = list(range(len(slaves))) if scheme == "gauss-seidel-top-down" else list(reversed(range(len(slaves))))
    for n in range(steps):
        t = point(n)
        h = step if n + 1 < steps else stop - t
        held = dict(signals) if scheme == "jacobi" else signals
        apply_schedule(t, h)
        for i in order:
            take(i, held)
            s = slaves[i]
            if isinstance(s, Source):
                s.t = t + h
            else:
                s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            publish(i)
        done = n + 1
        if done % every == 0 or done == steps:
            rows.append(row(point(done)))
    wall = clock.perf_counter() - began
    names = ["time"] + [f"{slaves[i].name}.{n}" for i, n in cols]
    return names, np.array(rows), wall


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fmus", required=True)
    p.add_argument("--source", help="JSON with velocity, speed, flow_mean, flow_amplitude, flow_frequency")
    p.add_argument("--stop", type=float, required=True)
    p.add_argument("--step", type=float, required=True)
    p.add_argument("--record", type=float, default=1e-3)
    p.add_argument("--skip", action="append", default=[])
    p.add_argument("--out")
    p.add_argument("--scheme", choices=SCHEMES, default="gauss-seidel")
    a = p.parse_args(argv)
    motion = json.loads(pathlib.Path(a.source).read_text()) if a.source else {"velocity": 0.0, "speed": 0.0, "flow_mean": 0.0, "flow_amplitude": 0.0, "flow_frequency": 0.0}
    names, rows, wall = simulate(a.fmus, a.stop, a.step, motion, a.record, a.skip, scheme=a.scheme)
    if a.out:
        np.savetxt(a.out, rows, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
    print(f"real_time_factor {a.stop / wall if wall > 0 else float('inf')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
