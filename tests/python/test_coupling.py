"""Any master, any step (issue 11): the default scenario under every common fixed-step coupling
scheme — Gauss-Seidel bottom-up and top-down, Jacobi; the Rust master and an fmpy master — stays
within 1 % RMS of the monolithic reference (the physics in one process at 1e-5 s) in bit speed
and WOB, at 1e-4 s and at 2e-4 s; and a master that initializes each FMU once, without
iterating the ports, starts where the iterated initialization does.

What makes it hold is the bit-rock unit's optional interface linearisation (docs/PORTS.md): the
BHA follows the stiff rock contact inside its own step instead of holding a force computed for
another instant. DRILLSIM_SYSTEM_SCALE multiplies the simulated time."""

import math
import os
import subprocess

import numpy as np
import pytest

import master
import tool_masters
from drillsim_run import ROOT, UNITS, drillsim, require

SCALE = float(os.environ.get("DRILLSIM_SYSTEM_SCALE", "1"))
STOP = 20.0 * SCALE
FROM = 1.0  # the comparison window starts after the first second
BIT_SPEED, WOB = "bha.bit_speed", "bitrock.bit_force"
_runs = {}


@pytest.fixture
def full_set(fmu_dir):
    require(fmu_dir, *UNITS)
    return fmu_dir


def reference(fmu_dir, tmp_path_factory):
    if "monolithic" not in _runs:
        _runs["monolithic"] = drillsim(fmu_dir, tmp_path_factory.mktemp("mono"), stop=STOP, step=1e-5, monolithic=True)
    return _runs["monolithic"]


def rms_of_mean(time, series, ref_time, ref_series):
    """RMS difference over [FROM, end] as a fraction of the reference's mean there, the two
    series compared at the reference's recorded times."""
    window = ref_time >= FROM - 1e-9
    t, expect = ref_time[window], ref_series[window]
    got = np.interp(t, time, series)
    return math.sqrt(np.mean((got - expect) ** 2)) / abs(np.mean(expect))


def assert_within_one_percent(label, errors):
    print(f"{label}: " + ", ".join(f"{k} {100 * v:.3f} % RMS" for k, v in errors.items()))
    for name, error in errors.items():
        assert error < 0.01, f"{label}: {name} {100 * error:.2f} % RMS of its mean off the monolithic run"


def check_against_reference(label, time, speed, wob, ref):
    errors = {name: rms_of_mean(time, series, ref["time"], ref[column]) for name, series, column in (("bit speed", speed, BIT_SPEED), ("WOB", wob, WOB))}
    assert_within_one_percent(label, errors)


def check_tool(label, times, values, ref):
    """A tool's bit speed and WOB at its communication points within 1 % RMS of the reference."""
    errors = {name: tool_masters.rms_at_communication_points(times, values[column], ref["time"], ref[column]) for name, column in (("bit speed", BIT_SPEED), ("WOB", WOB))}
    assert_within_one_percent(label, errors)


@pytest.mark.parametrize("step", [1e-4, 2e-4])
@pytest.mark.parametrize("scheme", ["gauss-seidel", "gauss-seidel-top-down", "jacobi"])
def test_rust_master_matches_the_monolithic_run_in_every_order(full_set, tmp_path_factory, scheme, step):
    ref = reference(full_set, tmp_path_factory)
    run = drillsim(full_set, tmp_path_factory.mktemp(scheme), stop=STOP, step=step, scheme=scheme)
    check_against_reference(f"drillsim --scheme {scheme} --step {step:g}", run["time"], run[BIT_SPEED], run[WOB], ref)


@pytest.mark.parametrize("scheme,step", [("gauss-seidel", 6.4e-3), ("gauss-seidel-top-down", 3.2e-3), ("jacobi", 2e-3)])
def test_the_largest_steps_of_the_contract_table_hold(full_set, tmp_path_factory, scheme, step):
    """docs/PORTS.md §6.4, with the linearisation: the largest step each master type keeps
    within 0.8 % (asserted at 1 %). Jacobi's needs the off-bottom expansion (the bit bounced
    from its first touch while the BHA saw the contact one exchange late); at 3.2e-3 s it is at
    the edge (0.995 % WOB)."""
    ref = reference(full_set, tmp_path_factory)
    run = drillsim(full_set, tmp_path_factory.mktemp(f"{scheme}-largest"), stop=STOP, step=step, scheme=scheme)
    check_against_reference(f"drillsim --scheme {scheme} --step {step:g}", run["time"], run[BIT_SPEED], run[WOB], ref)
    assert run.summary["coupling"]["holds"], run.summary["coupling"]


def test_a_step_past_the_master_s_range_is_flagged_not_silent(full_set, tmp_path):
    """Jacobi at 6.4e-3 s, past its range, completes with the WOB 4.9 % RMS off over 20 s,
    wandering at 2.8 Hz: no alternation from one step to the next, but the bit–rock unit's
    view of the bit (the motion it was sent, extrapolated) is 3-7 % of the WOB off where the
    bit is. The BHA says so (docs/PORTS.md 6.4) and the summary says the coupling does not
    hold. Jacobi at 12.8e-3 s alternates, and is flagged by that too."""
    run = drillsim(full_set, tmp_path / "6.4", stop=8.0, step=6.4e-3, scheme="jacobi")
    coupling = run.summary["coupling"]
    assert not coupling["holds"], coupling
    told = [w for w in coupling["unit_warnings"] if w["unit"] == "bha" and "strayed from the line" in w["message"]]
    assert len(told) == 1 and "0.0064 s" in told[0]["message"], coupling
    run = drillsim(full_set, tmp_path / "12.8", stop=8.0, step=1.28e-2, scheme="jacobi")
    coupling = run.summary["coupling"]
    assert not coupling["holds"] and coupling["step_alternation"] > 0.1, coupling


@pytest.mark.parametrize("step", [1e-4, 2e-4])
def test_an_fmpy_jacobi_master_matches_the_monolithic_run(full_set, tmp_path_factory, step):
    ref = reference(full_set, tmp_path_factory)
    names, rows, _ = master.simulate(full_set, STOP, step, motion=None, record=1e-3, scheme="jacobi")
    col = {n: k for k, n in enumerate(names)}
    check_against_reference(f"fmpy Jacobi at {step:g} s", rows[:, col["time"]], rows[:, col[BIT_SPEED]], rows[:, col[WOB]], ref)


def test_without_the_linearisation_jacobi_pumps_the_bit_unless_the_bha_follows_the_held_loads(full_set, tmp_path_factory):
    """The finding the linearisation answers: an fmpy Jacobi master that does not connect the
    optional outputs holds the rock force over the step (the BHA's bit_contact_* are 0 unless
    stated), and the bit's taps on the rock pump it. At 2e-4 s, over 2-3 s as the weight comes
    on, the WOB is 186 % RMS off the monolithic run about the right mean (7.4 against 7.5 kN):
    it bounces. Told the scenario's rock contact (docs/PORTS.md §6.3, what `drillsim ssp
    --replace bitrock=` sets) the BHA follows the held loads: 9 % RMS off (the taps themselves
    are physical, WOB 0 in ~80 % of the samples over 1-2 s in the monolithic run, and 1 ms out
    of phase on a 7.5 kN mean is that much). With the BHA's joints explicit the held loads
    pumped the mean to 5 times the monolithic run's at 1e-4 s; with them implicit they bounce
    from 1e-4 s (146 % over 20 s), 5e-5 s holds (docs/PORTS.md 6.4)."""
    ref = reference(full_set, tmp_path_factory)
    window = (ref["time"] >= 2.0) & (ref["time"] < 3.0)
    ref_t, ref_wob = ref["time"][window], ref[WOB][window]
    stated = {"bha.bit_contact_stiffness": 1.16e9, "bha.bit_contact_damping": 1.5e5}
    for parameters, label in (({}, "held"), (stated, "followed")):
        names, rows, _ = master.simulate(full_set, 3.0, 2e-4, motion=None, record=1e-3, scheme="jacobi", linearisation=False, parameters=parameters)
        got = np.interp(ref_t, rows[:, 0], rows[:, names.index(WOB)])
        off = math.sqrt(np.mean((got - ref_wob) ** 2)) / np.mean(ref_wob)
        print(f"{label}: WOB over 2-3 s {100 * off:.2f} % RMS off the monolithic run, mean {np.mean(got):.0f} against {np.mean(ref_wob):.0f} N")
        if label == "held":
            assert off > 0.5, f"held: {100 * off:.2f} %"
        else:
            assert off < 0.2, f"followed: {100 * off:.2f} %"


@pytest.mark.parametrize("step", [1e-3, 2e-3])
@pytest.mark.parametrize("tool", ["libcosim", "ecos", "container"])
def test_the_tools_users_run_match_the_monolithic_run_at_the_default_step(full_set, tmp_path_factory, tool, step):
    """drilling.ssp as exported, in libcosim (Jacobi), ecos and a container FMU built from it by
    fmu_manipulation_toolbox and run in fmpy (it initializes each unit once, cutting the loops,
    and hands each 0 for what comes round: the units settle again at their first step)."""
    ref = reference(full_set, tmp_path_factory)
    ssp = full_set / "drilling.ssp"
    signals = [BIT_SPEED, WOB]
    if tool == "container":
        container = tool_masters.build_container(ssp, tmp_path_factory.mktemp("container"), step)
        times, values = tool_masters.run_fmpy_container(container, step, STOP, signals)
    else:
        times, values = getattr(tool_masters, f"run_{tool}")(ssp, step, STOP, signals)
    check_tool(f"{tool} at {step:g} s", times, values, ref)


def test_a_tool_past_the_range_gets_a_warning_from_the_unit_not_an_error(full_set, capfd):
    """libcosim at 6.4e-3 s, past Jacobi's range: the bit–rock unit's view of the bit strays
    from the bit by 3-7 % of the WOB; the BHA logs one fmi2Warning saying so and what to do,
    and the run completes (with the joints explicit the bit rang on the rock within a step, and
    before that the run ended in a non-finite bit and fmi2Error at 9.7 s)."""
    times, values = tool_masters.run_libcosim(full_set / "drilling.ssp", 6.4e-3, 12.0, [WOB])
    assert times[-1] == pytest.approx(12.0) and np.all(np.isfinite(values[WOB]))
    log = capfd.readouterr()
    text = log.out + log.err
    warnings = [line for line in text.splitlines() if "the coupling does not hold" in line]
    assert len(warnings) == 1, text[-3000:]
    assert "0.0064 s" in warnings[0] and "docs/PORTS.md 6.4" in warnings[0], warnings[0]


def test_the_string_on_the_bit_couples_in_libcosim(tmp_path_factory):
    """The thesis's vertical well without a BHA (`--skip bha`): the string takes the bit's
    interface linearisation as the BHA does. libcosim at 1e-3 s against the monolithic run of
    the same system at 1e-5 s: the stick-slip cycle (severity 1.88, stuck 59 %) is reproduced,
    bit speed / WOB within 1 % RMS over 1-10 s (measured 0.41 / 0.16 %) and 3 % over 1-20 s
    (2.6 / 0.36 %: the cycles' phase drifts; issue 21 asks for 1 %). It diverged: bit speed
    566 rad/s at 0.39 s, NaN at 0.51 s."""
    out = tmp_path_factory.mktemp("vertical")
    scenario = ROOT / "scenarios" / "vertical-stick-slip.toml"
    ref = drillsim(None, out / "mono", scenario=str(scenario), stop=STOP, step=1e-5, monolithic=True, skip=["bha"])
    fmus = out / "mono" / "fmus"
    ssp = out / "vertical.ssp"
    done = subprocess.run(["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "ssp", str(scenario), "--fmus", str(fmus), "--skip", "bha", "--out", str(ssp)], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    speed = "bitrock.bit_speed"
    times, values = tool_masters.run_libcosim(ssp, 1e-3, STOP, [speed, WOB])
    first = times <= 10.0 * SCALE
    for column, limit in ((speed, 0.01), (WOB, 0.01)):
        error = tool_masters.rms_at_communication_points(times[first], values[column][first], ref["time"], ref[column])
        print(f"libcosim vertical, first 10 s: {column} {100 * error:.3f} % RMS")
        assert error < limit, f"{column}: {100 * error:.2f} % RMS over the first 10 s"
    for column, limit in ((speed, 0.03), (WOB, 0.01)):
        error = tool_masters.rms_at_communication_points(times, values[column], ref["time"], ref[column])
        print(f"libcosim vertical, 1-20 s: {column} {100 * error:.3f} % RMS")
        assert error < limit, f"{column}: {100 * error:.2f} % RMS"


@pytest.mark.parametrize("order", ["bottom-up", "top-down"])
def test_initializing_each_unit_once_starts_at_the_iterated_equilibrium(full_set, order):
    """Each FMU entered and left initialization mode once, in chain order or reversed, without
    any port exchanged during initialization: the start values the exporter wrote are the
    settled port values, so hook load, WOB and bit speed at 1 s match the iterated start (1 %),
    and so do their time series up to 3 s, once the auto-driller has put weight on the bit (RMS
    difference within 1 % of the largest value: the bit's first taps on the rock are impacts a
    few ms long sampled every 10 ms, whose sampled peaks move with a 6e-5 difference in the
    start; measured: WOB RMS 0.6 %, its largest sample difference 3.7 %)."""
    iterated = master.simulate(full_set, 3.0, 1e-4, motion=None, record=1e-2)
    once = master.simulate(full_set, 3.0, 1e-4, motion=None, record=1e-2, init=f"once-{order}")
    at_1s = int(round(1.0 / 1e-2))
    for name in ("topdrive.hook_load", WOB, BIT_SPEED):
        a = iterated[1][:, iterated[0].index(name)]
        b = once[1][:, once[0].index(name)]
        print(f"{name} at 1 s: iterated {a[at_1s]:.6g}, once {order} {b[at_1s]:.6g}; at 3 s {a[-1]:.6g} vs {b[-1]:.6g}")
        assert b[at_1s] == pytest.approx(a[at_1s], rel=0.01, abs=1e-9), name
        assert np.sqrt(np.mean((b - a) ** 2)) <= 0.01 * np.max(np.abs(a)), name
    assert iterated[1][-1, iterated[0].index(WOB)] > 1e3, "the bit is loaded by 3 s"
