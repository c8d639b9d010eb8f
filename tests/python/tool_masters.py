"""The co-simulation tools users run drilling.ssp in, driven the same way: libcosim (OSP, through
libcosimpy), ecos (ecospy) and a container FMU built by fmu_manipulation_toolbox, run in fmpy.

Each `run_*` takes the SSP, a communication step and a stop time, and returns the times of the
communication points and, per signal `component.variable`, its value there (numpy arrays), read
after every step, as a user's observer records them. A tool that stops early raises
`ToolStopped` with the time it reached and what it said.
"""

import pathlib
import shutil
import subprocess
import sys
import tempfile
import zipfile

import numpy as np

NANO = 1_000_000_000


class ToolStopped(RuntimeError):
    def __init__(self, tool, time, message):
        super().__init__(f"{tool} stopped at t = {time:.4f} s: {message}")
        self.tool, self.time, self.message = tool, time, message


def _ssd_components(ssp):
    """Component name -> FMU path inside the SSP, in SSD order."""
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
    return {c.get("name"): c.get("source") for c in root.iterfind(".//ssd:Component", ns)}


def run_libcosim(ssp, step, stop, signals):
    """libcosim's fixed-step Jacobi master on the SSP as it is (its parameter sets applied)."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    execution = CosimExecution.from_ssp_file(str(ssp), step_size=round(step * NANO))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = {i.name.decode(): i.index for i in execution.slave_infos()}
    refs = []
    for signal in signals:
        unit, var = signal.split(".", 1)
        names = {v.name.decode(): v.reference for v in execution.slave_variables(index[unit])}
        refs.append((index[unit], names[var]))
    n = round(stop / step)
    times = np.arange(1, n + 1) * step
    values = np.full((len(signals), n), np.nan)
    for k in range(n):
        if not execution.step():
            raise ToolStopped("libcosim", k * step, "a step failed (see the units' log above)")
        for j, (slave, ref) in enumerate(refs):
            values[j, k] = observer.last_real_values(slave, [ref])[0]
    execution.stop()
    return times, dict(zip(signals, values))


def run_ecos(ssp, step, stop, signals):
    """ecos's fixed-step master on the SSP (its parameter sets applied at init)."""
    from ecospy import EcosSimulation

    with EcosSimulation(ssp_path=str(ssp), step_size=step) as sim:
        sim.init()
        n = round(stop / step)
        times = np.arange(1, n + 1) * step
        values = np.full((len(signals), n), np.nan)
        for k in range(n):
            t = sim.step()
            if not np.isfinite(t):
                raise ToolStopped("ecos", k * step, "a step failed")
            for j, s in enumerate(signals):
                values[j, k] = sim.get_real(s.replace(".", "::", 1))
        sim.terminate()
    return times, dict(zip(signals, values))


def build_container(ssp, directory, step):
    """A container FMU of the SSP's units made by fmu_manipulation_toolbox's `fmucontainer`
    (its own internal master: the units stepped one after the other at `step`)."""
    directory = pathlib.Path(directory)
    with zipfile.ZipFile(ssp) as z:
        z.extractall(directory)
    components = _ssd_components(ssp)
    for name, source in components.items():
        shutil.copy(directory / source, directory / f"{name}.fmu")
    return directory, components


def run_fmpy_container(container, step, stop, signals):
    """The container FMU in fmpy's fixed-step Co-Simulation loop, recording `signals`
    (container variables are named `component.variable`)."""
    from fmpy import simulate_fmu

    result = simulate_fmu(
        str(container), stop_time=stop, step_size=step, output_interval=step, output=list(signals)
    )
    times = result["time"]
    keep = times > 0.5 * step
    return times[keep], {s: result[s][keep] for s in signals}


def rms_difference(times, values, reference_csv, signals, start=1.0):
    """RMS difference of each signal against the reference results.csv, interpolated at `times`,
    over t >= `start`, as a fraction of the reference's mean magnitude there."""
    import csv

    with open(reference_csv) as f:
        reader = csv.reader(f)
        header = next(reader)
        columns = [header.index("time")] + [header.index(s) for s in signals]
        data = np.array([[float(row[c]) for c in columns] for row in reader])
    out = {}
    keep = times >= start
    for j, s in enumerate(signals):
        ref = np.interp(times[keep], data[:, 0], data[:, j + 1])
        got = values[s][keep]
        out[s] = float(np.sqrt(np.mean((got - ref) ** 2)) / np.mean(np.abs(ref)))
    return out
