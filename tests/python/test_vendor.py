"""A unit from elsewhere fits the port contract: the C bit-rock FMU of tests/vendor (FMI 2.0
Co-Simulation written by hand, not with the project's fmi2 crate) passes fmpy's validation and
`drillsim check-fmu`, is refused with a port variable renamed or its force sign reversed, and
takes the bit-rock unit's place in drilling.ssp. Our own FMUs pass check-fmu for their roles."""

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


# Each exported FMU and the role it plays; bitrock_rgd.fmu (the RGD law's unit) is a bit-rock unit.
OWN = [(unit, unit) for unit in UNITS] + [("bitrock_rgd", "bitrock")]


@pytest.mark.parametrize("unit, role", OWN)
def test_our_own_fmus_fit_their_roles(fmu_dir, unit, role):
    require(fmu_dir, unit)
    fmu = fmu_dir / f"{unit}.fmu"
    done = check_fmu(fmu, role)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"{fmu} fits the {role} contract" in done.stdout
    assert any(line.startswith("sign test: ") for line in done.stdout.splitlines()), done.stdout


def test_the_vendor_bit_takes_the_bitrock_place_in_the_ssp(fmu_dir, acme_bit, tmp_path):
    require(fmu_dir, *UNITS)
    swapped = vendor.swap_component(fmu_dir / "drilling.ssp", "bitrock", "acme_bit", acme_bit, out=tmp_path / "acme.ssp")
    ssd = read_ssd(str(swapped))  # validates SystemStructure.ssd against the SSP 1.0 XSD
    sources = {c.name: c.source for c in find_components(ssd.system)}
    assert sources == {"topdrive": "resources/topdrive.fmu", "drillstring": "resources/drillstring.fmu", "bha": "resources/bha.fmu", "acme_bit": "resources/acme_bit.fmu"}
    with zipfile.ZipFile(swapped) as z:
        assert "resources/acme_bit.fmu" in z.namelist() and "resources/bitrock.fmu" not in z.namelist()
    (values,) = ssd.system.parameterBindings[0].parameterValues
    assert {p.name.split(".", 1)[0] for p in values.parameters} == {"topdrive", "drillstring", "bha"}
    # docs/PORTS.md §3: 3 ports x (4 motion + 2 effort) + mud flow to string and BHA; the
    # vendor bit offers none of the optional §6 variables.
    add_path(ssd.system)
    pairs = {(a.path, b.path) for a, b in get_connections(ssd.system)}
    assert len(pairs) == 3 * 6 + 2
    assert ("bha.bit_speed", "acme_bit.bit_speed") in pairs and ("acme_bit.bit_force", "bha.bit_force") in pairs
    result = simulate_ssp(str(swapped), stop_time=0.01, step_size=1e-4)
    assert len(result) >= 100
    for name in result.dtype.names:
        assert np.all(np.isfinite(result[name])), name


def test_drillsim_runs_the_ssp_with_the_vendor_bit_and_reports_its_wob_and_rop(fmu_dir, acme_bit, tmp_path):
    """The swapped system under our own master (`drillsim run --ssp`): the vendor unit is
    found by its ports, and the summary's WOB and ROP are the vendor's."""
    from drillsim_run import Run

    require(fmu_dir, *UNITS)
    swapped = vendor.swap_component(fmu_dir / "drilling.ssp", "bitrock", "acme_bit", acme_bit, out=tmp_path / "acme.ssp")
    out = tmp_path / "run"
    cmd = ["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "run", "--ssp", str(swapped), "--out", str(out), "--stop", "3", "--no-plots"]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "acme_bit plays the bitrock role" in done.stderr
    run = Run(out)
    s = run.summary
    assert s["wob_signal"] == "acme_bit.bit_force" and s["rop_signal"] == "acme_bit.rop"
    assert s["mean_wob"] > 1e3, f"the vendor bit carries weight: {s['mean_wob']} N"
    assert s["mean_rop"] > 0.0
    wob = run["acme_bit.bit_force"]
    assert np.all(np.isfinite(wob)) and np.min(wob) >= 0.0
