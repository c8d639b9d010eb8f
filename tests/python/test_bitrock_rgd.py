"""The RGD bit–rock unit (bitrock_rgd.fmu) through fmpy: the steady state against the
closed form of Richard, Germay & Detournay (J. Sound Vib. 2007), written here independently of
the Rust code; fmpy's validation; refused calls; the same ports as bitrock.fmu.

The FMU comes from the FMU directory if the RGD scenario's export put it there (tests/run
does), else from `drillsim build scenarios/vertical-rgd.toml`."""

import math
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import ROOT, Unit
from drillsim_run import drillsim

# The RGD papers' reference case (fmu-bitrock-rgd/src/rgd.rs), set explicitly so the test does
# not depend on the scenario the FMU was exported from.
A, EPS, ZETA, SIGMA, ELL, MU, GAMMA, BLADES = 0.108, 60e6, 0.6, 60e6, 1.2e-3, 0.6, 1.0, 4
PARAMETERS = {
    "bit_radius": A,
    "intrinsic_specific_energy": EPS,
    "cutter_inclination": ZETA,
    "contact_strength": SIGMA,
    "wear_flat_length": ELL,
    "contact_friction": MU,
    "bit_geometry_factor": GAMMA,
    "contact_stiffness": 1.16e9,
    "contact_damping": 1.5e5,
}


def closed_form(velocity, speed):
    """Constant ROP v and speed w: d = 2 pi v / w, W = zeta eps a d + sigma a l,
    T = eps a^2 d / 2 + mu gamma a (sigma a l) / 2."""
    d = 2 * math.pi * velocity / speed
    w_f = SIGMA * A * ELL
    return d, ZETA * EPS * A * d + w_f, 0.5 * EPS * A * A * d + 0.5 * MU * GAMMA * A * w_f


@pytest.fixture(scope="session")
def rgd(fmu_dir):
    path = fmu_dir / "bitrock_rgd.fmu"
    if path.exists():
        return path
    out = ROOT / "target" / "fmus-rgd"
    subprocess.run(["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "build", "scenarios/vertical-rgd.toml", "--out", str(out)],
                   cwd=ROOT, check=True)
    return out / "bitrock_rgd.fmu"


def drive(path, velocity, speed, stop=3.0):
    """Bit position and angle ramps at constant velocity and speed from a flat bottom."""
    t = np.linspace(0.0, stop, 31)
    signals = np.array(
        list(zip(t, velocity * t, np.full_like(t, velocity), speed * t, np.full_like(t, speed))),
        dtype=[("time", float), ("bit_position", float), ("bit_velocity", float), ("bit_angle", float), ("bit_speed", float)],
    )
    return simulate_fmu(
        str(path),
        stop_time=stop,
        output_interval=1e-3,
        input=signals,
        start_values=dict(PARAMETERS, blades=BLADES, initial_gap=0.0),
        output=["bit_force", "bit_torque", "rop", "depth_of_cut", "hole_depth", "cut_delay", "on_bottom"],
    )


@pytest.mark.parametrize("velocity, speed", [(5e-3, 18.9), (2e-3, 6.0), (1e-2, 14.0)])
def test_steady_wob_and_tob_are_the_closed_form(rgd, velocity, speed):
    result = drive(rgd, velocity, speed)
    d, wob, tob = closed_form(velocity, speed)
    last = result[-1]
    print(f"v {velocity} m/s, w {speed} rad/s: WOB {last['bit_force']:.2f} N vs {wob:.2f}, TOB {last['bit_torque']:.3f} N m vs {tob:.3f}")
    assert last["bit_force"] == pytest.approx(wob, rel=5e-3)
    assert last["bit_torque"] == pytest.approx(tob, rel=5e-3)
    assert last["depth_of_cut"] == pytest.approx(d, rel=5e-3)
    assert last["rop"] == pytest.approx(velocity, rel=5e-3)
    assert last["on_bottom"]
    # t_n: the time to turn one blade period; the hole deepens as fast as the bit advances.
    assert last["cut_delay"] == pytest.approx(2 * math.pi / BLADES / speed, rel=1e-3)
    assert result["hole_depth"][-1] - result["hole_depth"][-1001] == pytest.approx(velocity * 1.0, rel=5e-3)


def test_fmpy_validate_finds_no_problem(rgd):
    assert validate_fmu(str(rgd)) == []


def test_same_ports_as_bitrock(rgd, fmu_dir):
    """Either unit can sit under the string: the port variables match in name, causality, unit."""
    ports = ["bit_position", "bit_velocity", "bit_angle", "bit_speed", "bit_force", "bit_torque"]
    ours = {v.name: (v.causality, v.unit) for v in read_model_description(str(rgd)).modelVariables}
    bitrock = fmu_dir / "bitrock.fmu"
    if not bitrock.exists():
        pytest.skip("bitrock.fmu not exported")
    theirs = {v.name: (v.causality, v.unit) for v in read_model_description(str(bitrock)).modelVariables}
    for name in ports:
        assert ours[name] == theirs[name], name
    # Inputs: the four motion ports; bitrock's optional bit_motion_time and its optional
    # interface linearisation outputs (docs/PORTS.md) are not offered, so the BHA follows its
    # held WOB and TOB by the contact's stiffness, as for a vendor unit with the ports only
    # (docs/PORTS.md §6.3; the RGD scenario states it).
    assert {n for n, (c, _) in ours.items() if c == "input"} == set(ports[:4])


def test_nan_input_and_bad_parameters_are_refused(rgd, tmp_path):
    unit = Unit(rgd, tmp_path)
    fmu, log = unit.slave()
    fmu.instantiate(callbacks=log.callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        fmu.setReal([unit.vr["contact_stiffness"]], [-1.0])
    assert any("contact_stiffness" in m for _, _, m in log.messages), log.text()
    with pytest.raises(FMICallException):
        fmu.setInteger([unit.vr["blades"]], [0])
    assert any("blades" in m for _, _, m in log.messages), log.text()
    fmu.setInteger([unit.vr["blades"]], [3])
    unit.set(fmu, {"bit_velocity": 5e-3, "bit_speed": 10.0})
    fmu.exitInitializationMode()
    t = 0.0
    for _ in range(100):
        fmu.doStep(t, 1e-4)
        t += 1e-4
    with pytest.raises(FMICallException) as e:
        fmu.setReal([unit.vr["bit_speed"]], [math.nan])
    assert e.value.status == 3
    assert any("bit_speed" in m and "not a finite number" in m for _, _, m in log.messages), log.text()
    # blades is fixed once initialized (it sizes the surface history)
    with pytest.raises(FMICallException):
        fmu.setInteger([unit.vr["blades"]], [4])
    fmu.doStep(t, 1e-4)
    assert all(math.isfinite(x) for x in fmu.getReal([v.valueReference for v in unit.outputs()]))
    fmu.terminate()
    fmu.freeInstance()


def test_vertical_well_sticks_at_low_speed_and_turns_steadily_at_high_speed(tmp_path):
    """scenarios/vertical-rgd.toml (V7's well, string straight onto the RGD bit), 40 s, the
    auto-driller asking 100 kN: the classic RGD result, stick-slip at low speed and a steady
    bit at high speed. The top drive runs direct-on-line, so its speed is set by the gear ratio
    (188.4 / quill speed, Appx C), not by speed_setpoint (which only the V/f drive follows).
    Measured (last 5 s): 6.28 rad/s severity 1.08, stuck 7 %, WOB 100.3 kN; 10 rad/s 0.054,
    100.4 kN; 20 rad/s 0.060, 93.4 kN (the auto-driller's 0.05 m/s feed limit is near at
    128 m/h). In between, 12-17 rad/s, the bit bounces (axial-torsional, ~8 Hz, near the blade
    passing frequency): severity 0.7-1.3."""
    runs = {}
    fmus = None
    for speed in (6.28, 10.0, 20.0):
        run = drillsim(fmus, tmp_path / f"w{speed}", scenario="vertical-rgd", stop=40.0, skip=("bha",),
                       sets=(f"topdrive.gear_ratio={188.4 / speed!r}",))
        fmus = fmus or tmp_path / f"w{speed}" / "fmus"
        s = run.summary
        runs[speed] = s
        print(f"RGD vertical, {speed} rad/s: severity {s['stick_slip']['severity']:.3f}, stuck {100 * s['stick_slip']['stuck_fraction']:.0f} %, "
              f"WOB {s['mean_wob'] / 1e3:.1f} kN, ROP {s['mean_rop'] * 3600:.1f} m/h")
    assert runs[6.28]["stick_slip"]["severity"] > 1.0
    assert runs[6.28]["stick_slip"]["stuck_fraction"] > 0.0
    for speed in (10.0, 20.0):
        assert runs[speed]["stick_slip"]["severity"] < 0.2, speed
        assert runs[speed]["mean_wob"] == pytest.approx(runs[6.28]["mean_wob"], rel=0.1), speed
