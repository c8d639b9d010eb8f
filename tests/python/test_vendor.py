"""A unit from elsewhere fits the port contract: the C bit-rock FMU of tests/vendor (FMI 2.0
Co-Simulation written by hand, not with the project's fmi2 crate) passes fmpy's validation and
`drillsim check-fmu`, is refused with a port variable renamed or its force sign reversed, and
takes the bit-rock unit's place in drilling.ssp with one command (`drillsim ssp --replace`),
which fmpy, libcosim and `drillsim run --ssp` load. `drillsim ssp --fmus DIR` finds the units
by their ports. Our own FMUs pass check-fmu for their roles."""

import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.simulation import add_path, simulate_ssp
from fmpy.ssp.ssd import find_components, get_connections, read_ssd
from fmpy.validation import validate_fmu

import vendor
from drillsim_run import ROOT, UNITS, require


def check_fmu(fmu, role):
    return subprocess.run(["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "check-fmu", str(fmu), "--role", role], cwd=ROOT, capture_output=True, text=True)


def problems(done):
    return [line[len("problem: ") :] for line in done.stdout.splitlines() if line.startswith("problem: ")]


@pytest.fixture(scope="module")
def vendor_dir(tmp_path_factory):
    reason = vendor.can_build()
    if reason is not None:
        pytest.skip(f"the vendor FMU cannot be built here: {reason}")
    return tmp_path_factory.mktemp("vendor")


@pytest.fixture(scope="module")
def acme_bit(vendor_dir):
    return vendor.build_vendor_fmu(vendor_dir / "as-shipped")


def test_the_vendor_fmu_passes_fmpy_validation(acme_bit):
    assert validate_fmu(str(acme_bit)) == []
    md = read_model_description(str(acme_bit))
    assert md.coSimulation.modelIdentifier == "acme_bit"
    ports = {v.name for v in md.modelVariables if v.causality in ("input", "output")}
    assert ports == {"bit_position", "bit_velocity", "bit_angle", "bit_speed", "bit_force", "bit_torque", "rop"}


def test_the_vendor_fmu_advances_the_bit_inside_a_step(acme_bit, tmp_path):
    """docs/PORTS.md §4.1: with only the velocity set, the position moves on step after step."""
    md = read_model_description(str(acme_bit))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(acme_bit), unzipdir=str(tmp_path / "x")), modelIdentifier="acme_bit", instanceName="acme")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["bit_velocity"], vr["bit_speed"]], [0.01, 10.0])
    forces = []
    for k in range(10):
        fmu.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
        forces.append(fmu.getReal([vr["bit_force"]])[0])
    position = fmu.getReal([vr["bit_position"]])[0]
    fmu.terminate()
    fmu.freeInstance()
    assert position == pytest.approx(10 * 1e-4 * 0.01, rel=1e-9)
    assert 0 < forces[0] < forces[4] < forces[9], forces


def test_the_optional_inputs_start_at_zero_for_a_neighbour_that_does_not_offer_them(fmu_dir):
    """docs/PORTS.md §6.3: an input of the interface linearisation or a motion time left
    unconnected (a vendor neighbour without them) must read 0, "not offered". The exporter
    writes the settled port values as start values, but never these: a settled expansion held
    over the run would be a wrong one (off bottom the bit-rock unit's expansion is not 0)."""
    require(fmu_dir, "bha", "bitrock")
    md = read_model_description(str(fmu_dir / "bha.fmu"))
    optional = [v for v in md.modelVariables if v.causality == "input" and (v.name.startswith("bit_force_d_") or v.name.startswith("bit_torque_d_") or v.name.startswith("bit_reference_"))]
    assert len(optional) == 9
    assert {v.name: float(v.start) for v in optional} == {v.name: 0.0 for v in optional}


def test_check_fmu_accepts_the_vendor_bit(acme_bit):
    done = check_fmu(acme_bit, "bitrock")
    assert done.returncode == 0, done.stdout + done.stderr
    assert problems(done) == []
    assert f"{acme_bit} fits the bitrock contract" in done.stdout
    not_offered = next(line for line in done.stdout.splitlines() if line.startswith("optional, not offered"))
    assert "bit_motion_time" in not_offered and "bit_force_d_position" in not_offered


def test_check_fmu_refuses_a_renamed_port_variable_naming_it(vendor_dir):
    renamed = vendor.build_vendor_fmu(vendor_dir / "renamed", rename={"bit_force": "bit_load"})
    done = check_fmu(renamed, "bitrock")
    assert done.returncode != 0, done.stdout
    assert [p for p in problems(done) if p.startswith("bit_force: missing")], done.stdout
    assert "does not fit the bitrock contract" in done.stderr


def test_check_fmu_refuses_a_reversed_force_sign_naming_bit_force(vendor_dir):
    reversed_sign = vendor.build_vendor_fmu(vendor_dir / "reversed", defines=["REVERSED_SIGN"])
    done = check_fmu(reversed_sign, "bitrock")
    assert done.returncode != 0, done.stdout
    found = problems(done)
    assert found and all(p.startswith("bit_force: ") for p in found), done.stdout
    assert "does not fit the bitrock contract" in done.stderr


# Each exported FMU and the role it plays; bitrock_rgd.fmu and bitrock_table.fmu (the other
# laws' units) are bit-rock units.
OWN = [(unit, unit) for unit in UNITS] + [("bitrock_rgd", "bitrock"), ("bitrock_table", "bitrock")]


@pytest.mark.parametrize("unit, role", OWN)
def test_our_own_fmus_fit_their_roles(fmu_dir, unit, role):
    require(fmu_dir, unit)
    fmu = fmu_dir / f"{unit}.fmu"
    done = check_fmu(fmu, role)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"{fmu} fits the {role} contract" in done.stdout
    assert any(line.startswith("sign test: ") for line in done.stdout.splitlines()), done.stdout


def drillsim_ssp(*args):
    """`drillsim ssp ARGS` (the default scenario)."""
    return subprocess.run(["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "ssp", *map(str, args)], cwd=ROOT, capture_output=True, text=True)


# docs/PORTS.md §6: what a bit-rock unit with the six port variables cannot take: the motion
# time from the BHA and the nine variables of the interface linearisation to it.
OPTIONAL_AT_THE_BIT = ["bit_motion_time"] + [f"bit_{f}" for f in ("force_d_position", "force_d_velocity", "force_d_time", "torque_d_force", "torque_d_speed", "reference_time", "reference_position", "reference_velocity", "reference_speed")]


@pytest.fixture(scope="module")
def replaced(fmu_dir, acme_bit, tmp_path_factory):
    """`drillsim ssp --replace bitrock=acme_bit.fmu`: the SSP and what the command printed."""
    require(fmu_dir, *UNITS)
    out = tmp_path_factory.mktemp("replaced") / "acme.ssp"
    done = drillsim_ssp("--fmus", fmu_dir, "--replace", f"bitrock={acme_bit}", "--out", out)
    assert done.returncode == 0, done.stderr
    return out, done.stdout


def test_replace_lists_what_the_vendor_bit_drops_and_keeps(replaced, acme_bit, fmu_dir):
    _, printed = replaced
    lines = printed.splitlines()
    assert f"bitrock: {acme_bit} (--replace) in place of bitrock.fmu" in lines, printed
    for var in OPTIONAL_AT_THE_BIT:
        ends = ("bha", "bitrock") if var == "bit_motion_time" else ("bitrock", "bha")
        causality = "input" if var == "bit_motion_time" else "output"
        assert f"  dropped connection {ends[0]}.{var} -> {ends[1]}.{var}: acme_bit.fmu does not declare the {causality} {var}" in lines, printed
        assert any(line.startswith(f"  dropped connector bha.{var} (") for line in lines), f"bha.{var}: {printed}"
    assert sum(line.startswith("  kept connection ") for line in lines) == 6, "4 motion + 2 effort at the bit port"
    # The scenario's values for the parameters the vendor declares under the same names.
    kept = {line.split()[2] for line in lines if line.startswith("  kept parameter ")}
    assert kept == {"bitrock.rock_stiffness", "bitrock.rock_damping", "bitrock.bit_radius"}, printed
    assert any(line.startswith("  dropped parameter bitrock.rop_c1 = ") for line in lines), printed


def test_the_vendor_bit_takes_the_bitrock_place_in_the_ssp(replaced):
    swapped, _ = replaced
    ssd = read_ssd(str(swapped))  # validates SystemStructure.ssd against the SSP 1.0 XSD
    components = {c.name: c for c in find_components(ssd.system)}
    assert {n: c.source for n, c in components.items()} == {"topdrive": "resources/topdrive.fmu", "drillstring": "resources/drillstring.fmu", "bha": "resources/bha.fmu", "bitrock": "resources/acme_bit.fmu"}
    with zipfile.ZipFile(swapped) as z:
        assert "resources/acme_bit.fmu" in z.namelist() and "resources/bitrock.fmu" not in z.namelist()
    (values,) = components["bitrock"].parameterBindings[0].parameterValues
    assert {p.name: float(p.value) for p in values.parameters} == {"rock_stiffness": 1.16e9, "rock_damping": 1.5e5, "bit_radius": 0.0795}
    # docs/PORTS.md §3: 3 ports x (4 motion + 2 effort) + mud flow to string and BHA; the
    # vendor bit offers none of the optional §6 variables.
    add_path(ssd.system)
    pairs = {(a.path, b.path) for a, b in get_connections(ssd.system)}
    assert len(pairs) == 3 * 6 + 2
    assert ("bha.bit_speed", "bitrock.bit_speed") in pairs and ("bitrock.bit_force", "bha.bit_force") in pairs
    bha_connectors = {c.name for c in components["bha"].connectors}
    assert not bha_connectors & set(OPTIONAL_AT_THE_BIT), "no connector left that nothing drives"
    result = simulate_ssp(str(swapped), stop_time=0.01, step_size=1e-4)
    assert len(result) >= 100
    for name in result.dtype.names:
        assert np.all(np.isfinite(result[name])), name


def test_libcosim_loads_and_steps_the_ssp_with_the_vendor_bit(replaced):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    swapped, _ = replaced
    execution = CosimExecution.from_ssp_file(str(swapped))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    assert execution.step(20), "20 steps at the SSP's base step"
    index = execution.slave_index_from_instance_name("bitrock")
    variables = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    assert "bit_motion_time" not in variables, "the vendor's own variables"
    force, speed = observer.last_real_values(index, [variables["bit_force"], variables["bit_speed"]])
    assert np.isfinite(force) and force >= 0.0
    assert speed > 1.0, f"the vendor bit is turned by the BHA: {speed} rad/s"


def test_drillsim_runs_the_ssp_with_the_vendor_bit_and_reports_its_wob_and_rop(replaced, tmp_path):
    """The swapped system under our own master (`drillsim run --ssp`): the summary's WOB and
    ROP are the vendor's (3 s at 1e-4 s; the SSP's 1e-3 s is checked against a reference
    below)."""
    from drillsim_run import Run

    swapped, _ = replaced
    out = tmp_path / "run"
    cmd = ["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "run", "--ssp", str(swapped), "--out", str(out), "--stop", "3", "--step", "1e-4", "--no-plots"]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    run = Run(out)
    s = run.summary
    assert s["wob_signal"] == "bitrock.bit_force" and s["rop_signal"] == "bitrock.rop"
    assert s["mean_wob"] > 1e3, f"the vendor bit carries weight: {s['mean_wob']} N"
    assert s["mean_rop"] > 0.0
    wob = run["bitrock.bit_force"]
    assert np.all(np.isfinite(wob)) and np.min(wob) >= 0.0


VENDOR_STOP = 10.0


@pytest.fixture(scope="module")
def vendor_reference(replaced, tmp_path_factory):
    """The swapped system at 5e-5 s, inside the ports-only range of every master type, the BHA
    holding the vendor's loads over the step (bit_contact_* 0): the yardstick."""
    from drillsim_run import Run

    swapped, _ = replaced
    out = tmp_path_factory.mktemp("vendor-reference")
    cmd = ["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "run", "--ssp", str(swapped), "--out", str(out), "--stop", repr(VENDOR_STOP), "--step", "5e-5", "--scheme", "jacobi", "--no-plots", "--set", "bha.bit_contact_stiffness=0", "--set", "bha.bit_contact_damping=0"]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    return Run(out)


def check_vendor_run(label, times, speed, wob, ref):
    """Within 1 % RMS of the reference at the communication points, and the bit never off the
    rock once on bottom (it bounced: WOB 0 in 76-88 % of the samples at 1e-3 s)."""
    import tool_masters

    errors = {name: tool_masters.rms_at_communication_points(times, series, ref["time"], ref[column]) for name, series, column in (("bit speed", speed, "bha.bit_speed"), ("WOB", wob, "bitrock.bit_force"))}
    on_bottom = times >= 3.0
    bouncing = float(np.mean(wob[on_bottom] <= 0.0))
    print(f"{label}: " + ", ".join(f"{k} {100 * v:.3f} % RMS" for k, v in errors.items()) + f", WOB 0 in {100 * bouncing:.2f} % of samples")
    for name, error in errors.items():
        assert error < 0.01, f"{label}: {name} {100 * error:.2f} % RMS off the 5e-5 s run"
    assert bouncing < 0.01, f"{label}: WOB 0 in {100 * bouncing:.1f} % of the samples on bottom"


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_the_vendor_bit_couples_at_the_default_step_in_drillsim(replaced, vendor_reference, tmp_path, scheme):
    """docs/PORTS.md §6.3: the BHA follows a ports-only unit's held WOB by the rock contact's
    stiffness and damping it is given (here the scenario's, 1.16e9 N/m against the vendor's
    8e8: the coupling does not need them exact), at the SSP's 1e-3 s."""
    from drillsim_run import Run

    swapped, _ = replaced
    out = tmp_path / "run"
    cmd = ["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "run", "--ssp", str(swapped), "--out", str(out), "--stop", repr(VENDOR_STOP), "--step", "1e-3", "--scheme", scheme, "--no-plots"]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    # No coupling warning (a 10 s run also hears that the auto-driller is still short of its
    # 100 kN: the default well takes about 30 s to wind up).
    assert "reverses from one record to the next" not in done.stdout, done.stdout
    run = Run(out)
    assert run.summary["coupling"]["holds"], run.summary["coupling"]
    assert not [w for w in run.summary["warnings"] if "never touched" in w], run.summary["warnings"]
    check_vendor_run(f"drillsim --scheme {scheme}", run["time"], run["bha.bit_speed"], run["bitrock.bit_force"], vendor_reference)


def test_the_vendor_bit_couples_at_the_default_step_in_libcosim(replaced, vendor_reference):
    import tool_masters

    swapped, _ = replaced
    times, values = tool_masters.run_libcosim(swapped, 1e-3, VENDOR_STOP, ["bha.bit_speed", "bitrock.bit_force"])
    check_vendor_run("libcosim", times, values["bha.bit_speed"], values["bitrock.bit_force"], vendor_reference)


def test_replace_refuses_a_unit_without_a_port_variable_of_the_role_naming_it(fmu_dir, vendor_dir, tmp_path):
    require(fmu_dir, *UNITS)
    renamed = vendor.build_vendor_fmu(vendor_dir / "renamed-for-ssp", rename={"bit_force": "bit_load"})
    done = drillsim_ssp("--fmus", fmu_dir, "--replace", f"bitrock={renamed}", "--out", tmp_path / "x.ssp")
    assert done.returncode != 0, done.stdout
    assert "lacks bit_force, a port variable the bitrock role requires" in done.stderr, done.stderr
    assert not (tmp_path / "x.ssp").exists()


def unit_dir(fmu_dir, tmp_path, units, extra=()):
    """A directory with some of the exported units and other FMUs."""
    d = tmp_path / "units"
    d.mkdir()
    for u in units:
        shutil.copy(fmu_dir / f"{u}.fmu", d)
    for f in extra:
        shutil.copy(f, d)
    return d


def test_ssp_finds_the_units_by_their_ports_not_their_file_names(fmu_dir, acme_bit, tmp_path):
    require(fmu_dir, *UNITS)
    d = unit_dir(fmu_dir, tmp_path, ["topdrive", "drillstring", "bha"], [acme_bit])
    done = drillsim_ssp("--fmus", d)
    assert done.returncode == 0, done.stderr
    ssd = read_ssd(str(d / "drilling.ssp"))
    assert {c.name: c.source for c in find_components(ssd.system)}["bitrock"] == "resources/acme_bit.fmu"


def test_ssp_refuses_a_role_taken_twice_naming_the_role_and_files(fmu_dir, acme_bit, tmp_path):
    require(fmu_dir, *UNITS)
    d = unit_dir(fmu_dir, tmp_path, UNITS, [acme_bit])
    done = drillsim_ssp("--fmus", d)
    assert done.returncode != 0, done.stdout
    assert "the bitrock role is taken twice" in done.stderr and "acme_bit.fmu, bitrock.fmu" in done.stderr, done.stderr
    assert "--replace bitrock=FILE.fmu" in done.stderr
    assert not (d / "drilling.ssp").exists()


def test_ssp_refuses_a_missing_role_unless_it_is_left_out_on_purpose(fmu_dir, tmp_path):
    require(fmu_dir, *UNITS)
    d = unit_dir(fmu_dir, tmp_path, ["topdrive", "drillstring", "bitrock"])
    done = drillsim_ssp("--fmus", d)
    assert done.returncode != 0, done.stdout
    assert "fits the bha role" in done.stderr and "--skip bha" in done.stderr, done.stderr
    done = drillsim_ssp("--fmus", d, "--skip", "bha")
    assert done.returncode == 0, done.stderr
    ssd = read_ssd(str(d / "drilling.ssp"))
    add_path(ssd.system)
    pairs = {(a.path, b.path) for a, b in get_connections(ssd.system)}
    assert ("drillstring.bottom_speed", "bitrock.bit_speed") in pairs, "the string drives the bit"


def test_the_scenarios_law_picks_between_our_two_bit_rock_units(fmu_dir, tmp_path):
    """tests/run puts bitrock_rgd.fmu next to bitrock.fmu: both fit the bitrock role, and the
    default scenario's law chooses bitrock.fmu."""
    require(fmu_dir, *UNITS, "bitrock_rgd")
    d = unit_dir(fmu_dir, tmp_path, UNITS + ["bitrock_rgd"])
    done = drillsim_ssp("--fmus", d)
    assert done.returncode == 0, done.stderr
    assert "bitrock: bitrock.fmu (the scenario's bitrock unit); left out bitrock_rgd.fmu" in done.stdout.splitlines(), done.stdout
    ssd = read_ssd(str(d / "drilling.ssp"))
    assert {c.name: c.source for c in find_components(ssd.system)}["bitrock"] == "resources/bitrock.fmu"
