"""Independent masters agree, and other SSP-capable masters load the system file.

Runs for whatever units are exported: with the bit-rock unit alone, both masters drive it from
the same prescribed-motion source; with all four, the full chain."""

import json
import pathlib
import shutil
import types
import zipfile

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import find_components, get_connections, read_ssd

import master
from drillsim_run import UNITS, drillsim

STOP, STEP = 0.2, 1e-4


def present(fmu_dir):
    return [u for u in UNITS if (pathlib.Path(fmu_dir) / f"{u}.fmu").exists()]


def test_fmpy_and_rust_masters_give_the_same_time_series(fmu_dir, tmp_path):
    rust = drillsim(fmu_dir, tmp_path / "rust", stop=STOP, step=STEP)
    motion = json.loads((tmp_path / "rust" / "source.json").read_text())
    names, rows, _ = master.simulate(fmu_dir, STOP, STEP, motion, record=1e-3)
    assert names == rust.names, "both masters record the same variables"
    assert len(rows) == len(rust.data) == int(round(STOP / 1e-3)) + 1
    worst = (0.0, None)
    for k, name in enumerate(names):
        a, b = rows[:, k], rust[name]
        scale = max(np.max(np.abs(a)), np.max(np.abs(b)), 1e-300)
        diff = np.max(np.abs(a - b)) / scale
        worst = max(worst, (diff, name), key=lambda x: x[0])
    assert worst[0] < 1e-9, f"largest relative difference {worst[0]:.3g} in {worst[1]}"


def test_a_step_that_does_not_divide_the_run_ends_on_the_stop_time(fmu_dir, tmp_path):
    """7 ms into 0.1 s: 14 full steps and one of 2 ms. Both masters shorten the last step to
    land on the stop time the FMUs were set up with (a step past it is refused), and agree."""
    stop, step = 0.1, 7e-3
    rust = drillsim(fmu_dir, tmp_path / "rust", stop=stop, step=step, record=step)
    motion = json.loads((tmp_path / "rust" / "source.json").read_text())
    names, rows, _ = master.simulate(fmu_dir, stop, step, motion, record=step)
    assert rust["time"][-1] == rows[-1, 0] == stop
    assert len(rows) == len(rust.data) == 16, "the start and 15 communication points"
    np.testing.assert_allclose(np.diff(rows[:, 0])[-1], 2e-3, rtol=1e-9)
    for k, name in enumerate(names):
        scale = max(np.max(np.abs(rows[:, k])), np.max(np.abs(rust[name])), 1e-300)
        assert np.max(np.abs(rows[:, k] - rust[name])) / scale < 1e-9, name


@pytest.fixture
def ssp(fmu_dir):
    path = pathlib.Path(fmu_dir) / "drilling.ssp"
    if not path.exists():
        pytest.fail(f"{path} missing: drillsim build must write it next to the FMUs")
    return path


def test_fmpy_ssp_reads_the_system_file_against_the_ssp_schema(ssp, fmu_dir):
    ssd = read_ssd(str(ssp))  # validates SystemStructure.ssd against the SSP 1.0 XSD
    components = {c.name: c for c in find_components(ssd.system)}
    assert sorted(components) == sorted(present(fmu_dir))
    for name, c in components.items():
        assert c.source == f"resources/{name}.fmu"
        with zipfile.ZipFile(ssp) as z:
            assert c.source in z.namelist()
        (binding,) = c.parameterBindings
        (values,) = binding.parameterValues
        assert values.name == "septimus-horizontal", f"{name}: its set is named after the scenario"
        assert values.parameters, f"{name}: binds its parameters"
    assert not ssd.system.parameterBindings, "parameters are bound once, at each component"
    connections = get_connections(ssd.system)
    units = {u.name for u in ssd.units}
    assert {"m", "N", "rad/s"} <= units
    if len(components) == 4:
        # docs/PORTS.md §3: 3 ports x (4 motion + 2 effort) + mud flow to drillstring and bha,
        # and at the bit the optional linearisation (9) and motion time (1), §6.
        assert len(connections) == 3 * 6 + 2 + 9 + 1
    else:
        assert connections, "the open port of the first unit is a system input"


def test_fmpy_ssp_simulates_the_system_file(ssp, fmu_dir):
    motion = json.loads(json.dumps({"velocity": 5e-3, "speed": 18.9}))
    inputs = {"bit_position": lambda t: motion["velocity"] * t, "bit_velocity": lambda t: motion["velocity"], "bit_angle": lambda t: motion["speed"] * t, "bit_speed": lambda t: motion["speed"]}
    result = simulate_ssp(str(ssp), stop_time=0.01, step_size=1e-4, input=inputs)
    assert len(result) >= 100
    for name in result.dtype.names:
        assert np.all(np.isfinite(result[name])), name


def test_a_unit_is_swapped_by_editing_one_component_entry(ssp, tmp_path):
    """Copy the system, point the bitrock Component at another file: it still loads."""
    swapped = tmp_path / "swapped.ssp"
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(swapped, "w") as dst:
        for item in src.namelist():
            data = src.read(item)
            if item == "SystemStructure.ssd":
                text = data.decode()
                assert text.count('source="resources/bitrock.fmu"') == 1
                data = text.replace('source="resources/bitrock.fmu"', 'source="resources/vendor-bit.fmu"').encode()
            dst.writestr(item, data)
            if item == "resources/bitrock.fmu":
                dst.writestr("resources/vendor-bit.fmu", data)
    ssd = read_ssd(str(swapped))
    assert {c.name: c.source for c in find_components(ssd.system)}["bitrock"] == "resources/vendor-bit.fmu"


def test_values_edited_in_the_ssp_reach_every_unit(ssp, fmu_dir, tmp_path):
    """Change one parameter per unit in its component's parameter set, set the component's
    values the way fmpy's SSP runtime sets a parameter, and read them back from each
    instantiated FMU (test_ssp_tools.py does the same in libcosim and ecos)."""
    from fmpy.ssp.simulation import add_path, instantiate_fmu

    ssd = read_ssd(str(ssp))
    changed = {}
    for c in find_components(ssd.system):
        (values,) = c.parameterBindings[0].parameterValues
        p = next(p for p in values.parameters if p.type == "Real" and float(p.value) > 0 and "[" not in p.name)
        p.value = repr(1.25 * float(p.value))
        # fmpy's set_parameters takes the system's hierarchical names: component.parameter.
        changed[c.name] = (p, types.SimpleNamespace(parameters=[types.SimpleNamespace(name=f"{c.name}.{q.name}", value=q.value) for q in values.parameters]))
    assert set(changed) == set(present(fmu_dir))
    add_path(ssd.system)
    unzipped = tmp_path / "ssp"
    with zipfile.ZipFile(ssp) as z:
        z.extractall(unzipped)
    for c in find_components(ssd.system):
        p, values = changed[c.name]
        instantiate_fmu(c, str(unzipped), 0.0, 0.01, values)
        got = c.fmu.getReal([c.variables[p.name].valueReference])[0]
        c.fmu.terminate()
        c.fmu.freeInstance()
        assert got == pytest.approx(float(p.value), rel=1e-12), f"{c.name}.{p.name}: {got} after setting {p.value}"


def test_the_connected_set_has_no_algebraic_loop_in_initialization(ssp):
    """Build the initialization graph an importer builds: each unit's InitialUnknowns with their
    input dependencies, joined by the SSP's connections. It has no cycle (motion outputs
    depend on no input), so no importer needs to solve a loop between the units."""
    from fmpy import read_model_description

    ssd = read_ssd(str(ssp))
    edges = {}
    with zipfile.ZipFile(ssp) as z:
        for c in find_components(ssd.system):
            with z.open(c.source) as f:
                md = read_model_description(f)
            inputs = [v for v in md.modelVariables if v.causality == "input"]
            for u in md.initialUnknowns:
                # No `dependencies` attribute: FMI 2.0 reads it as "depends on all knowns".
                for d in u.dependencies if u.dependencies is not None else inputs:
                    if d.causality == "input":
                        edges.setdefault((c.name, d.name), set()).add((c.name, u.variable.name))
    for a, b in get_connections(ssd.system):
        edges.setdefault((a.parent.name, a.name), set()).add((b.parent.name, b.name))
    state = {}

    def cycle_from(node, path):
        state[node] = "open"
        for nxt in edges.get(node, ()):
            if state.get(nxt) == "open":
                return path + [nxt]
            if nxt not in state:
                found = cycle_from(nxt, path + [nxt])
                if found:
                    return found
        state[node] = "done"
        return None

    assert sum(len(v) for v in edges.values()) > 40, "the graph has the feedthrough and the connections"
    for node in list(edges):
        if node not in state:
            loop = cycle_from(node, [node])
            assert loop is None, f"algebraic loop in initialization: {' -> '.join('.'.join(n) for n in loop)}"


def renamed(ssp, tmp_path, old, new):
    """The SSP with component `old` called `new` (its element, connections and parameters)."""
    out = tmp_path / f"renamed-{new}.ssp"
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.namelist():
            data = src.read(item)
            if item == "SystemStructure.ssd":
                text = data.decode()
                for attr in ("name", "startElement", "endElement"):
                    text = text.replace(f'{attr}="{old}"', f'{attr}="{new}"')
                data = text.encode()
            dst.writestr(item, data)
    return out


STEP_DIRECT = 1e-3  # the default scenario's communication step


def test_drillsim_runs_the_ssp_and_finds_the_signals_by_port_role(ssp, fmu_dir, tmp_path):
    """`drillsim run --ssp`: the same time series as from the FMUs directly, and with the
    bit-rock component renamed the summary still finds WOB and ROP (by its ports)."""
    import subprocess

    from drillsim_run import ROOT, Run

    if len(present(fmu_dir)) < 4:
        pytest.skip("needs the four units")

    def run(path, out):
        # No --step: the SSP's (its OSP and OMSimulator annotations), the scenario's.
        cmd = ["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "run", "--ssp", str(path), "--out", str(out), "--stop", "3", "--no-plots"]
        done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr[-2000:]
        return Run(out), done.stderr

    direct = drillsim(fmu_dir, tmp_path / "direct", stop=3.0, step=STEP_DIRECT)
    from_ssp, _ = run(ssp, tmp_path / "ssp")
    assert from_ssp.summary["step_s"] == STEP_DIRECT, "the step the SSP was made for"
    assert from_ssp.names == direct.names
    for name in ("bha.bit_speed", "bitrock.bit_force", "topdrive.hook_load"):
        assert np.array_equal(from_ssp[name], direct[name]), name
    other, log = run(renamed(ssp, tmp_path, "bitrock", "rock"), tmp_path / "rock")
    assert "rock plays the bitrock role" in log
    assert other.summary["wob_signal"] == "rock.bit_force"
    assert other.summary["rop_signal"] == "rock.rop"
    assert direct.summary["mean_wob"] > 1e3, "the bit is loaded in the summary's window"
    assert other.summary["mean_wob"] == pytest.approx(direct.summary["mean_wob"], rel=1e-12)
