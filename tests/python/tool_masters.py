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
import zipfile

import numpy as np

NANO = 1_000_000_000


class ToolStopped(RuntimeError):
    def __init__(self, tool, time, message):
        super().__init__(f"{tool} stopped at t = {time:.4f} s: {message}")
        self.tool, self.time, self.message = tool, time, message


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


def parameter_set_name(ssp):
    """The name of the parameter sets bound at the SSP's components (drillsim names them after
    the scenario)."""
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    ns = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    names = {s.get("name") for s in root.iterfind(".//ssv:ParameterSet", ns)}
    if len(names) != 1:
        raise ValueError(f"{ssp}: parameter sets {sorted(names)}, expected one name")
    return names.pop()


def run_ecos(ssp, step, stop, signals):
    """ecos's fixed-step master on the SSP, its parameter sets applied at init (ecos applies a
    set only when told its name)."""
    from ecospy import EcosSimulation

    with EcosSimulation(ssp_path=str(ssp), step_size=step) as sim:
        sim.init(parameter_set=parameter_set_name(ssp))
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
    """A container FMU of the SSP made by fmu_manipulation_toolbox's `fmucontainer`, which
    reads the SSP itself; its own internal master steps the units from the same point at `step`
    (its default, parallel mode) and initializes each once, cutting the loops. Returns the
    container's path."""
    directory = pathlib.Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    shutil.copy(ssp, directory / "drilling.ssp")
    tool = pathlib.Path(sys.executable).with_name("fmucontainer")
    done = subprocess.run([str(tool), "-container", f"drilling.ssp:{step!r}", "-fmu-directory", str(directory)], cwd=directory, capture_output=True, text=True)
    container = directory / "drilling.fmu"
    if done.returncode != 0 or not container.exists():
        raise RuntimeError(f"fmucontainer failed:\n{done.stdout[-2000:]}{done.stderr[-2000:]}")
    return container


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


def rms_at_communication_points(times, series, ref_time, ref_series, start=1.0):
    """RMS difference of a tool's series against a reference run's, the reference interpolated
    at the tool's communication points over t >= `start`, as a fraction of its mean there."""
    keep = times >= start - 1e-9
    ref = np.interp(times[keep], ref_time, ref_series)
    return float(np.sqrt(np.mean((series[keep] - ref) ** 2)) / abs(np.mean(ref)))
