"""Top drive physics through fmpy, against the steady-state equivalent circuit of the induction
motor (docs/MODEL.md §2.1) written here independently of the Rust code; plus the low-level FMI
checks on this unit with its electrical transients running (NaN input, wrong state, state
save/restore, two instances). The generic contract checks run on it too (test_fmi_contract.py)."""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

# Table B.1 / Appx C motor, power-invariant frame, 60 Hz as 377 rad/s.
V_LL, W_E, P = 2300.0, 377.0, 2
R_S, R_R, L_LS, L_LR, L_M = 0.262, 0.187, 0.0032, 0.0032, 0.14329
J_M, R_M = 11.06, 0.05
GEAR = 188.4 / 5.2
SYNC_RPM = W_E / P * 60 / (2 * math.pi)


def ec_torque(s):
    """Per-phase T-circuit: T = 3 |I_r|^2 (R_r/s) / (w_e/p)."""
    zs = complex(R_S, W_E * L_LS)
    zm = complex(0.0, W_E * L_M)
    zr = complex(R_R / s, W_E * L_LR)
    i_s = (V_LL / math.sqrt(3)) / (zs + zm * zr / (zm + zr))
    i_r = i_s * zm / (zm + zr)
    return 3 * abs(i_r) ** 2 * (R_R / s) / (W_E / P)


def ec_slip(load_at_motor):
    """Slip where the circuit torque meets damping + load (bisection on the stable branch)."""
    lo, hi = 1e-9, 0.05
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if ec_torque(mid) - R_M * (1 - mid) * W_E / P - load_at_motor > 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


@pytest.fixture
def topdrive(units):
    if "topdrive" not in units:
        pytest.skip("topdrive.fmu not exported")
    return units["topdrive"]


# The exported FMU carries the default scenario (VFD, auto-driller on); these bench tests run
# the machine as the thesis's §3.3 checks do: direct-on-line, manual hoist, no WOB loop.
THESIS_TEST_BENCH = {"drive_mode": 0, "hoist_mode": 0, "wob_setpoint": 0.0}


def simulate(unit, stop, start_values=None, signals=None, output=None, step=1e-3):
    return simulate_fmu(
        str(unit.path),
        stop_time=stop,
        step_size=step,
        output_interval=step,
        start_values={**THESIS_TEST_BENCH, **(start_values or {})},
        input=signals,
        output=output or ["motor_speed_rpm", "electromagnetic_torque", "slip", "quill_speed", "hook_load", "mud_flow_rate"],
    )


def test_fmpy_validate(topdrive):
    assert validate_fmu(str(topdrive.path)) == []


def test_no_load_run_up_reaches_the_equivalent_circuit_speed_with_start_up_pulsation(topdrive):
    r = simulate(topdrive, 3.0)
    predicted_rpm = (1 - ec_slip(0.0)) * SYNC_RPM
    assert r["motor_speed_rpm"][-1] == pytest.approx(predicted_rpm, rel=2e-3)
    assert r["motor_speed_rpm"][-1] == pytest.approx(1800.0, rel=2e-3)
    early = r["electromagnetic_torque"][r["time"] < 0.1]
    assert early.max() - early.min() > 2 * ec_torque(1.0)  # Fig 3.18's start-up pulsation
    late = r["electromagnetic_torque"][r["time"] > 2.5]
    assert np.ptp(late) < 1.0


def test_direct_on_line_under_10_knm_settles_at_the_equivalent_circuit_slip(topdrive):
    r = simulate(topdrive, 3.0, start_values={"quill_torque": 10e3})
    predicted = ec_slip(10e3 / GEAR)
    assert r["slip"][-1] == pytest.approx(predicted, rel=0.01)
    assert r["quill_speed"][-1] == pytest.approx((1 - predicted) * W_E / P / GEAR, rel=1e-4)


def test_vfd_tracks_a_speed_step_within_one_percent(topdrive):
    t = np.array([0.0, 3.0, 3.0, 6.0])
    signals = np.array(list(zip(t, [5.2, 5.2, 6.28, 6.28])), dtype=[("time", float), ("speed_setpoint", float)])
    r = simulate(topdrive, 6.0, start_values={"drive_mode": 1, "quill_torque": 10e3}, signals=signals)
    before = r["quill_speed"][(r["time"] > 2.5) & (r["time"] < 3.0)]
    after = r["quill_speed"][r["time"] > 5.0]
    assert np.abs(before / 5.2 - 1).max() < 0.01
    assert np.abs(after / 6.28 - 1).max() < 0.01


def test_hanging_string_reads_as_hook_load_and_pumps_follow_appx_c(topdrive):
    r = simulate(topdrive, 1.0, start_values={"quill_force": -500e3})
    assert np.abs(r["hook_load"] - 500e3).max() < 1.0
    expected = 0.022 + 0.002 * np.sin(25.13 * r["time"])
    assert np.abs(r["mud_flow_rate"] - expected).max() < 1e-12
    off = simulate(topdrive, 0.1, start_values={"pumps_on": False})
    assert np.all(off["mud_flow_rate"] == 0.0)


def test_nan_input_and_wrong_state_are_refused_and_the_instance_survives(topdrive):
    fmu, log = topdrive.slave()
    fmu.instantiate(callbacks=log.callbacks)
    fmu.setupExperiment(startTime=0.0)
    with pytest.raises(Exception):
        fmu.doStep(0.0, 1e-4)  # before initialization
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    t = 0.0
    for _ in range(100):
        fmu.doStep(t, 1e-4)
        t += 1e-4
    with pytest.raises(Exception):
        fmu.setReal([topdrive.vr["quill_torque"]], [math.nan])
    assert any("quill_torque" in m for _, _, m in log.messages), log.text()
    fmu.doStep(t, 1e-4)
    (rpm,) = fmu.getReal([topdrive.vr["motor_speed_rpm"]])
    assert math.isfinite(rpm) and rpm > 0
    fmu.terminate()
    fmu.freeInstance()


def test_state_restore_mid_run_up_reproduces_the_continuation_bitwise(topdrive):
    fmu, log = topdrive.started()
    vrs = [v.valueReference for v in topdrive.outputs()]
    t, h = 0.0, 1e-4
    for _ in range(2000):  # inside the start-up transient
        fmu.doStep(t, h)
        t += h
    state = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(state)
    t0 = t
    first = []
    for _ in range(500):
        fmu.doStep(t, h)
        t += h
        first.append(fmu.getReal(vrs))
    for restore in (state, fmu.deSerializeFMUstate(blob)):
        fmu.setFMUstate(restore)
        t = t0
        again = []
        for _ in range(500):
            fmu.doStep(t, h)
            t += h
            again.append(fmu.getReal(vrs))
        assert again == first
    fmu.freeFMUstate(state)
    fmu.terminate()
    fmu.freeInstance()


def started_direct_on_line(topdrive, name):
    fmu, _ = topdrive.slave(name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([topdrive.vr["drive_mode"], topdrive.vr["hoist_mode"]], [0, 0])
    fmu.setReal([topdrive.vr["quill_torque"], topdrive.vr["wob_setpoint"]], [10e3, 0.0])
    fmu.exitInitializationMode()
    return fmu


def test_two_instances_with_different_drives_are_independent(topdrive):
    dol = started_direct_on_line(topdrive, "dol")
    vfd, _ = topdrive.slave("vfd")
    vfd.instantiate()
    vfd.setupExperiment(startTime=0.0)
    vfd.enterInitializationMode()
    vfd.setInteger([topdrive.vr["drive_mode"]], [1])
    vfd.setReal([topdrive.vr["quill_torque"], topdrive.vr["speed_setpoint"]], [10e3, 6.28])
    vfd.exitInitializationMode()
    alone = started_direct_on_line(topdrive, "alone")
    t, h = 0.0, 1e-3
    for _ in range(3000):
        for fmu in (dol, vfd, alone):
            fmu.doStep(t, h)
        t += h
    q = topdrive.vr["quill_speed"]
    (w_dol,), (w_vfd,), (w_alone,) = dol.getReal([q]), vfd.getReal([q]), alone.getReal([q])
    assert w_dol == w_alone  # the VFD instance beside it changed nothing
    assert w_dol == pytest.approx((1 - ec_slip(10e3 / GEAR)) * W_E / P / GEAR, rel=1e-4)
    assert w_vfd == pytest.approx(6.28, rel=0.01)
    for fmu in (dol, vfd, alone):
        fmu.terminate()
        fmu.freeInstance()


def test_hangs_and_turns_the_drillstring_fmu(units, topdrive):
    """Co-simulation with the drill-string unit (docs/PORTS.md wiring, Jacobi at 1e-4 s, bottom
    free): the block stays in equilibrium under the string's static weight, both units report
    the same hook load, and the V/f drive brings the quill to its setpoint against the string."""
    if "drillstring" not in units:
        pytest.skip("drillstring.fmu not exported")
    string = units["drillstring"]
    td, _ = topdrive.slave("td")
    ds, _ = string.slave("ds")
    for fmu in (td, ds):
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    # V/f drive, manual hoist holding the block (the exported scenario has the auto-driller on,
    # which would lower the block looking for a bottom that is not there).
    td.setInteger([topdrive.vr["drive_mode"], topdrive.vr["hoist_mode"]], [1, 0])
    td.setReal([topdrive.vr["wob_setpoint"]], [0.0])
    ds.exitInitializationMode()
    force_torque = [string.vr["top_force"], string.vr["top_torque"]]
    quill_inputs = [topdrive.vr["quill_force"], topdrive.vr["quill_torque"]]
    td.setReal(quill_inputs, ds.getReal(force_torque))
    td.exitInitializationMode()
    motion_out = [topdrive.vr[f"quill_{k}"] for k in ("position", "velocity", "angle", "speed")]
    motion_in = [string.vr[f"top_{k}"] for k in ("position", "velocity", "angle", "speed")]
    t, h = 0.0, 1e-4
    weight = -ds.getReal([string.vr["top_force"]])[0]
    assert weight > 1e5  # a real string hangs from the hook
    for _ in range(20000):
        ds.setReal(motion_in, td.getReal(motion_out))
        td.setReal(quill_inputs, ds.getReal(force_torque))
        td.doStep(t, h)
        ds.doStep(t, h)
        t += h
    hook_td, position, speed = td.getReal([topdrive.vr["hook_load"], topdrive.vr["quill_position"], topdrive.vr["quill_speed"]])
    (hook_ds,) = ds.getReal([string.vr["hook_load"]])
    assert hook_td == pytest.approx(weight, rel=1e-3)
    assert hook_td == pytest.approx(hook_ds, rel=1e-3)
    assert abs(position) < 1e-3
    assert speed == pytest.approx(5.2, rel=0.01)
    for fmu in (td, ds):
        fmu.terminate()
        fmu.freeInstance()


def test_an_absurd_quill_force_returns_a_warning_naming_the_variable(topdrive):
    """Issue 13: quill_force = 1e9 N drove the block to -1.4e6 m/s and the motor to -1.4e5 rpm
    in 10 s, every step fmi2OK. Now the first step past a plausible range returns fmi2Warning
    and logs the variable once; the steps after return fmi2Warning without repeating it."""
    from fmpy.fmi2 import fmi2True

    fmu, log = topdrive.started(inputs={"quill_force": -300e3, "speed_setpoint": 5.2})
    h, t = 1e-4, 0.0
    for _ in range(100):
        assert fmu.fmi2DoStep(fmu.component, t, h, fmi2True) == 0
        t += h
    fmu.setReal([topdrive.vr["quill_force"]], [1e9])
    statuses = []
    for _ in range(100):
        statuses.append(fmu.fmi2DoStep(fmu.component, t, h, fmi2True))
        t += h
    assert statuses == [1] * 100  # fmi2Warning, the steps taken
    warnings = [m for s, _, m in log.messages if s == 1]
    assert len(warnings) == 1 and "block_velocity" in warnings[0] and "plausible range [-10, 10] m/s" in warnings[0], log.text()
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("name", ["wob_setpoint", "rop_setpoint", "speed_setpoint"])
def test_a_negative_setpoint_is_refused_naming_the_variable_and_its_range(topdrive, name):
    """Issue 22: the scenario refuses a negative WOB setpoint, the FMU accepted it, so a sweep
    axis through it ran and was recorded as a coupling failure. The declared range refuses it."""
    from fmpy.fmi1 import FMICallException

    assert float(topdrive.var[name].min) == 0.0
    fmu, log = topdrive.started(inputs={"quill_force": -300e3, "speed_setpoint": 5.2})
    before = fmu.getReal([topdrive.vr[name]])[0]
    with pytest.raises(FMICallException):
        fmu.setReal([topdrive.vr[name]], [-1.0])
    assert any(f"'{name}' = -1" in m and "outside its range [0, inf]" in m for _, _, m in log.messages), log.text()
    assert fmu.getReal([topdrive.vr[name]])[0] == before
    fmu.freeInstance()


def test_a_mean_flow_below_the_pulsation_is_refused_naming_both_and_the_rule(topdrive):
    """Issue 22: mud_flow_mean = 0 is inside its range, but the default pulsation amplitude then
    exceeds it; the refusal at initialization named only the amplitude. Both descriptions state
    the rule too (they are docs/PARAMETERS.md's)."""
    from fmpy.fmi1 import FMICallException

    assert "at least mud_flow_pulsation_amplitude" in topdrive.var["mud_flow_mean"].description
    fmu, log = topdrive.slave("pumps")
    fmu.instantiate(callbacks=log.callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([topdrive.vr["mud_flow_mean"]], [0.0])
    with pytest.raises(FMICallException):
        fmu.exitInitializationMode()
    assert any(
        "mud_flow_pulsation_amplitude` = 2e-3" in m and "exceeds mud_flow_mean = 0 m3/s" in m
        and "mud_flow_pulsation_amplitude <= mud_flow_mean" in m
        for _, _, m in log.messages
    ), log.text()
    fmu.freeInstance()


def test_hoist_mode_is_an_enumeration_set_by_item_value_and_a_value_no_item_has_is_refused(topdrive):
    """The modes are FMI 2.0 Enumerations whose items the Rust enums declare: the description
    types them, fmi2SetInteger takes an item's value (hoist_mode is tunable: between steps too),
    and a value no item has is refused with fmi2Error, the log naming the variable, the value
    and the items, the mode unchanged."""
    from fmpy.fmi1 import FMICallException

    md = topdrive.md
    types = {t.name: t for t in md.typeDefinitions}
    hoist = topdrive.var["hoist_mode"]
    assert hoist.type == "Enumeration" and hoist.declaredType.name == "HoistMode"
    items = {i.name: int(i.value) for i in types["HoistMode"].items}
    assert items == {"prescribed_velocity": 0, "auto_driller_wob": 1, "auto_driller_rop": 2}
    for name, type_name in [("drive_mode", "DriveMode"), ("control_mode", "ControlMode"), ("autodriller_state", "AutoDrillerState")]:
        assert topdrive.var[name].declaredType.name == type_name, name
    assert topdrive.var["motor_pole_pairs"].type == "Integer"

    fmu, log = topdrive.started("enumeration")
    vr = topdrive.vr["hoist_mode"]
    fmu.setInteger([vr], [items["auto_driller_rop"]])
    assert fmu.getInteger([vr]) == [2]
    fmu.doStep(0.0, 1e-4)
    fmu.setInteger([vr], [items["prescribed_velocity"]])
    assert fmu.getInteger([vr]) == [0]
    with pytest.raises(FMICallException) as e:
        fmu.setInteger([vr], [3])
    assert e.value.status == 3  # fmi2Error
    said = log.messages[-1][2]
    assert "'hoist_mode' = 3 is not an item of the enumeration HoistMode" in said, log.text()
    assert "0 (prescribed_velocity), 1 (auto_driller_wob), 2 (auto_driller_rop)" in said, said
    assert fmu.getInteger([vr]) == [0], "the refused value changed nothing"
    fmu.doStep(1e-4, 1e-4)
    fmu.terminate()
    fmu.freeInstance()
