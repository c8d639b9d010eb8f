"""The coupled system against the thesis (issue 6): equilibrium start, V10, V7, V9,
co-simulation quality against the monolithic reference. Each test needs all four units and is
skipped, with the reason, until `drillsim build` exports them. Simulated times are kept short
for the 2-core CI; DRILLSIM_SYSTEM_SCALE multiplies them for a longer look."""

import math
import os

import numpy as np
import pytest

from drillsim_run import SCENARIOS, UNITS, drillsim, require

SCALE = float(os.environ.get("DRILLSIM_SYSTEM_SCALE", "1"))


def seconds(t):
    return t * SCALE


@pytest.fixture
def full_set(fmu_dir):
    require(fmu_dir, *UNITS)
    return fmu_dir


def scenario_file(tmp_path, name, replacements):
    """The default scenario with text replacements."""
    text = (SCENARIOS / "septimus-horizontal.toml").read_text()
    for old, new in replacements:
        assert old in text, old
        text = text.replace(old, new, 1)
    text = text.replace('name = "septimus-horizontal"', f'name = "{name}"', 1)
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def test_equilibrium_start_stays_at_rest(full_set, tmp_path):
    """No rotation, block held, pumps off, bit just off bottom: the connected set starts at its
    static equilibrium and stays there (bit within 1 mm, hook load within 0.5 %) for 2 s."""
    path = scenario_file(
        tmp_path,
        "at-rest",
        [
            ('mode = "auto_driller_wob"', 'mode = "prescribed_velocity"'),
            ("pumps_on = true", "pumps_on = false"),
            ('mode = "constant_speed"', 'mode = "none"'),
            ("off_bottom = 0.0", "off_bottom = 0.05"),
            ("rotor_mass = 70.0", "rotor_mass = 0.0"),  # no motor, no power section
        ],
    )
    run = drillsim(None, tmp_path / "run", scenario=path, stop=2.0, sets=["topdrive.speed_setpoint=0"])
    bit = run["bitrock.bit_position"]
    assert np.max(np.abs(bit)) < 1e-3, f"bit moved {np.max(np.abs(bit)) * 1e3:.3f} mm"
    hook = run["topdrive.hook_load"]
    drift = np.max(np.abs(hook - hook[0])) / abs(hook[0])
    assert drift < 5e-3, f"hook load {hook[0]:.0f} N drifted {100 * drift:.2f} %"


V10_STOP, V10_WINDOW = 40.0, 5.0
_v10 = {}


def v10(fmu_dir, tmp_path_factory):
    require(fmu_dir, *UNITS)
    if "run" not in _v10:
        _v10["run"] = drillsim(None, tmp_path_factory.mktemp("v10"), stop=seconds(V10_STOP), window=V10_WINDOW)
    return _v10["run"]


def test_v10_bit_speed_settles_at_top_drive_plus_mud_motor(fmu_dir, tmp_path_factory):
    """Thesis §5.5.1: the bit turns steadily at 5.2 + 13.7 = 18.9 rad/s (within 2 %)."""
    s = v10(fmu_dir, tmp_path_factory).summary
    assert s["bit_speed"]["mean"] == pytest.approx(18.9, rel=0.02)
    assert s["stick_slip"]["severity"] < 0.2


def test_v10_bit_and_collars_snake_on_the_low_side(fmu_dir, tmp_path_factory):
    """Figs 5.29, 5.31, 5.32: bit and collars (17 m, 28 m) slide to and fro on the low side.
    Each stays on the wall most of the time without whirling round the hole, its centre
    sweeps sideways by more than 5 mm and stays low (mean height y below minus half its mean
    distance from the axis, which on the wall is its clearance). Measured over 35-40 s: sweeps
    37, 15, 24 mm; mean heights -0.68, -0.98, -0.96 of the clearance."""
    run = v10(fmu_dir, tmp_path_factory)
    probes = run.summary.get("probes", [])
    snakes = [p for p in probes if (p["distance_behind_bit"] or 0) == 0 or (p["distance_behind_bit"] or 0) > 10]
    assert len(snakes) == 3, "the BHA offers probes at the bit and behind the motor (docs/MODEL.md §4.8: 17 and 28 m)"
    for p in snakes:
        assert p["whirl"] == "none" and p["contact_fraction"] > 0.5, p
        x = run.tail(f"bha.probe[{p['probe']}].x", V10_WINDOW)
        y = run.tail(f"bha.probe[{p['probe']}].y", V10_WINDOW)
        assert np.ptp(x) > 5e-3, (p, np.ptp(x))
        assert np.mean(y) < -0.5 * p["mean_radial_offset"], (p, np.mean(y))


def test_v10_bit_whirl_speed_oscillates_most_and_presses_hardest(fmu_dir, tmp_path_factory):
    """Figs 5.33-5.34: "high oscillation in the bit whirling speed" and "higher contact force at
    the bit": over the last 5 s the bit's whirl speed swings (RMS) more than three times as much
    as at any probe behind it, and its RMS contact force is more than twice theirs. Measured:
    whirl RMS 15.8 against 1.9, 1.8, 3.3 rad/s; contact RMS 3.4 against 1.0, 1.0, 1.0 kN."""
    run = v10(fmu_dir, tmp_path_factory)
    probes = run.summary["probes"]
    whirl = {p["probe"]: math.sqrt(np.mean(run.tail(f"bha.probe[{p['probe']}].whirl_speed", V10_WINDOW) ** 2)) for p in probes}
    bit = next(p for p in probes if p["distance_behind_bit"] == 0)
    for p in probes:
        if p is not bit:
            assert whirl[bit["probe"]] > 3 * whirl[p["probe"]], whirl
            assert bit["rms_contact_force"] > 2 * p["rms_contact_force"], (bit, p)


def test_v10_wob_about_100_kN_under_the_auto_driller(fmu_dir, tmp_path_factory):
    run = v10(fmu_dir, tmp_path_factory)
    assert run.summary["mean_wob"] == pytest.approx(100e3, rel=0.10)
    rop = run.tail("bitrock.rop", V10_WINDOW)
    half = len(rop) // 2
    assert np.mean(rop[half:]) > 0 and np.mean(rop[:half]) == pytest.approx(np.mean(rop[half:]), rel=0.10), "steady ROP"


def housing_probes(run):
    probes = run.summary.get("probes", [])
    housing = [p for p in probes if 0 < (p["distance_behind_bit"] or 0) <= 10]
    assert housing, "the BHA offers a probe on the motor housing (docs/MODEL.md §4.8: 4 m behind the bit)"
    return housing


def test_v10_motor_housing_shows_contact_shocks(fmu_dir, tmp_path_factory):
    """§5.5.1, Fig 5.34: the motor housing 4 m behind the bit strikes the wall again and again:
    at least 10 separate impacts in the 5 s window, in contact under a fifth of the time, peaks
    above 5 kN (a 1 m housing body weighs 750 N in mud). Measured: 25 impacts, 1.7 %, 30.3 kN.
    The default scenario's bit imbalance (1 % of WOB) and rotor nutation shake it."""
    for p in housing_probes(v10(fmu_dir, tmp_path_factory)):
        assert p["wall_impacts"] >= 10, p
        assert p["contact_fraction"] < 0.2, p
        assert p["peak_contact_force"] > 5e3, p


def test_v10_with_the_thesis_balanced_bit_and_ideal_motor_the_housing_stays_off_the_wall(fmu_dir, tmp_path_factory, tmp_path):
    """The finding behind the scenario's two lateral excitations: without them the same FMUs
    drill steadily and the housing hangs between the bit and the collars, clear of the wall
    (measured: 38.0 mm from the axis against its 39.5 mm clearance), with no contact at all."""
    fmus = v10(fmu_dir, tmp_path_factory).out / "fmus"
    quiet = drillsim(fmus, tmp_path, stop=seconds(V10_STOP), window=V10_WINDOW,
                     sets=("bha.bit_imbalance=0", "bha.motor_rotor_mass=0"))
    assert quiet.summary["bit_speed"]["mean"] == pytest.approx(18.9, rel=0.02)
    for p in housing_probes(quiet):
        assert p["peak_contact_force"] == 0 and p["wall_impacts"] == 0, p
        assert p["mean_radial_offset"] < 0.100 - 0.121 / 2, p


def test_v10_cosimulation_matches_the_monolithic_reference(fmu_dir, tmp_path_factory, tmp_path):
    """The default scenario, wall impacts and all: at the default step (1e-3 s) bit speed and
    WOB differ from the monolithic run (1e-4 s) by < 1 % RMS of their means over the last 5 s,
    halving the step changes them by less, and the housing's shocks are no coupling artefact
    (impacts within 20 %, the median strike's peak within 30 %: an artefact would double them
    or take them away). Measured: 0.20 % / 0.06 % against the monolithic run, 0.13 % / 0.05 % on
    halving; 25 / 25 / 24 impacts, median strikes 8.6 / 7.9 / 8.9 kN; with the bit's off-bottom
    expansion (docs/PORTS.md §6.1) 9.1 kN at 1e-3 s against 10.2 kN in a reference run: the
    median of some 25 strikes of a chaotic sequence moves by 10-15 % between runs that agree in
    bit speed and WOB to 0.2 %. Not the largest strike: one event of a chaotic sequence, it
    spreads 24-51 kN over steps from 1e-3 to 1e-4 s, and 37 / 51 / 43 kN among monolithic runs
    alone at 2e-4 / 1e-4 / 5e-5 s (median strikes 8.9 / 8.9 / 9.5 kN). With the BHA's chain
    implicit: 24 / 22 / 21 impacts and median strikes 8.8 / 9.1 / 11.1 kN at 1e-3 s / halved /
    monolithic 1e-4 s (some 22 strikes: the median of so few moves by that much)."""
    cosim = v10(fmu_dir, tmp_path_factory)
    half, mono = assert_matches_monolithic(cosim, tmp_path, "V10", V10_WINDOW, stop=seconds(V10_STOP))
    for run in (half, mono):
        for p, ref in zip(housing_probes(run), housing_probes(cosim)):
            assert p["wall_impacts"] == pytest.approx(ref["wall_impacts"], rel=0.2), (p, ref)
            median, median_ref = (median_strike(r, p["probe"], V10_WINDOW) for r in (run, cosim))
            assert median == pytest.approx(median_ref, rel=0.3), (p["probe"], median, median_ref)


def median_strike(run, probe, window):
    """The median over the window of each strike's peak contact force (a strike: a run of
    records in contact) at a probe [N]."""
    force = run.tail(f"bha.probe[{probe}].contact_force", window)
    on = np.concatenate(([False], force > 0, [False]))
    starts, ends = np.flatnonzero(~on[:-1] & on[1:]), np.flatnonzero(on[:-1] & ~on[1:])
    assert len(starts) > 0, f"probe {probe}: no strike in the last {window} s"
    return float(np.median([force[a:b].max() for a, b in zip(starts, ends)]))


# §3.7 models the vertical well as a lumped string ending in the bit (no 3-D BHA): the cases
# without a mud motor run topdrive -> drillstring -> bitrock (docs/PORTS.md §3 allows the string's
# bottom port on the bit); the mud-motor case needs the BHA, where the motor is.
V7_STOP, V7_WINDOW = 30.0, 10.0
_vertical = {}


def vertical(fmu_dir, tmp_path_factory, name):
    if name == "vertical-mud-motor":
        require(fmu_dir, *UNITS)
        skip = ()
    else:
        require(fmu_dir, "topdrive", "drillstring", "bitrock")
        skip = ("bha",)
    if name not in _vertical:
        _vertical[name] = drillsim(None, tmp_path_factory.mktemp(name), scenario=name, stop=seconds(V7_STOP), window=V7_WINDOW, skip=skip)
    return _vertical[name]


def severity(run):
    return run.summary["stick_slip"]["severity"]


def test_v7_stick_slip_without_mud_motor(fmu_dir, tmp_path_factory):
    """Fig 3.42: 6.28 rad/s, 100 kN, no mud motor: the bit speed reaches zero periodically."""
    run = vertical(fmu_dir, tmp_path_factory, "vertical-stick-slip")
    assert severity(run) > 0.8, run.summary["stick_slip"]
    assert run.summary["stick_slip"]["stuck_fraction"] > 0.0


def test_v7_higher_speed_removes_stick_slip(fmu_dir, tmp_path_factory):
    """Fig 3.43: 14 rad/s: none."""
    assert severity(vertical(fmu_dir, tmp_path_factory, "vertical-14rads")) < 0.2


def test_v7_lower_wob_reduces_stick_slip(fmu_dir, tmp_path_factory):
    """Fig 3.44: 50 kN at 6.28 rad/s: reduced against 100 kN."""
    low = severity(vertical(fmu_dir, tmp_path_factory, "vertical-50kN"))
    high = severity(vertical(fmu_dir, tmp_path_factory, "vertical-stick-slip"))
    assert low < 0.5 * high


def test_v7_mud_motor_turns_the_bit_smoothly(fmu_dir, tmp_path_factory):
    """Fig 3.34: with the 8.48 rad/s motor the bit turns smoothly at 6.28 + 8.48 = 14.76 rad/s."""
    run = vertical(fmu_dir, tmp_path_factory, "vertical-mud-motor")
    assert severity(run) < 0.2
    assert run.summary["bit_speed"]["mean"] == pytest.approx(14.76, rel=0.03)


def test_control_modes_mitigate_v7_stick_slip(fmu_dir, tmp_path):
    """Issue 15 on V7 (100 kN, 6.28 rad/s) with the V/f drive: the stiff speed loop sticks and
    slips, the mitigating modes as tuned at export keep the bit turning at the same WOB and
    speed set-point (docs/MODEL.md §2.7). Measured over the last 10 s of 30 s: severity 1.93
    (stuck 59 %), 0.097 and 0.110, the bit never stopping in either."""
    require(fmu_dir, "topdrive", "drillstring", "bitrock")
    runs = {}
    for mode, number in (("stiff", 0), ("soft_torque", 1), ("z_torque", 2)):
        fmus = None if not runs else tmp_path / "stiff" / "fmus"
        runs[mode] = drillsim(fmus, tmp_path / mode, scenario="vertical-stick-slip", stop=seconds(V7_STOP),
                              window=V7_WINDOW, skip=("bha",), withs=("top_drive.drive_mode=variable_frequency",),
                              sets=(f"topdrive.control_mode={number}",))
    for mode, run in runs.items():
        print(mode, run.summary["stick_slip"], f"WOB {run.summary['mean_wob'] / 1e3:.1f} kN")
    assert severity(runs["stiff"]) > 1.0, runs["stiff"].summary["stick_slip"]
    for mode in ("soft_torque", "z_torque"):
        s = runs[mode].summary
        assert severity(runs[mode]) < 0.2, (mode, s["stick_slip"])
        assert s["stick_slip"]["stuck_fraction"] == 0.0, (mode, s["stick_slip"])
        # The same set-points, held: the bit at the top drive's speed, the WOB at the
        # auto-driller's 100 kN (within its overshoot).
        assert s["bit_speed"]["mean"] == pytest.approx(6.28, rel=0.1), (mode, s["bit_speed"])
        assert s["mean_wob"] == pytest.approx(100e3, rel=0.15), (mode, s["mean_wob"])


def agitator_pair(tmp_path, stop, window, sets=()):
    """The agitator scenario and the same FMUs with the tool's amplitude set to 0."""
    agitated = drillsim(None, tmp_path / "agitator", scenario="horizontal-agitator", stop=stop, window=window, sets=sets)
    base = drillsim(tmp_path / "agitator" / "fmus", tmp_path / "base", scenario="horizontal-agitator", stop=stop,
                    window=window, sets=sets + ("drillstring.agitator_amplitude=0",))
    for name, run in (("with", agitated), ("without", base)):
        print(f"{name} the agitator: WOB {run.summary['mean_wob'] / 1e3:.1f} kN, ROP {run.summary['mean_rop'] * 3600:.2f} m/h")
    return (agitated.summary["mean_wob"] / base.summary["mean_wob"],
            agitated.summary["mean_rop"] / base.summary["mean_rop"])


def test_v9_agitator_raises_wob_and_rop(full_set, tmp_path):
    """§4.8: the agitator (200 kN at 125 rad/s, 650 m behind the bit) raises mean WOB and ROP
    against the same string without it, rotating at 5.2 rad/s (thesis: +32.5 % and +30.7 %).
    Measured over the first 6 s, while the auto-driller brings the weight down: +16 % and
    +15 %. Once it is there (30-40 s) the gain is +0.1 %: rotation has already relieved the
    axial drag the tool would break, and the auto-driller holds the surface WOB it asks for."""
    stop = seconds(6.0)
    wob, rop = agitator_pair(tmp_path, stop, stop)
    print(f"V9 rotating: WOB {100 * (wob - 1):+.1f} %, ROP {100 * (rop - 1):+.1f} % (thesis +32.5 %, +30.7 %)")
    assert wob > 1.05 and rop > 1.05


def test_v9_sliding_the_agitator_gets_the_weight_to_the_bit(full_set, tmp_path):
    """The tool's everyday job: sliding (top drive stopped, the mud motor turning the bit), the
    horizontal section's drag eats almost all of the 100 kN the auto-driller slacks off. Measured
    over 15-20 s: WOB 3.5 kN without the tool, 29.0 kN with it (x8.2); ROP 0.27 -> 4.53 m/h."""
    stop = seconds(20.0)
    wob, rop = agitator_pair(tmp_path, stop, 5.0, sets=("topdrive.speed_setpoint=0",))
    print(f"V9 sliding: WOB x{wob:.1f}, ROP x{rop:.1f}")
    assert wob > 5 and rop > 5


def rms_difference(a, b, name, window):
    x, y = a.tail(name, window), b.tail(name, window)
    n = min(len(x), len(y))
    return math.sqrt(np.mean((x[:n] - y[:n]) ** 2)) / abs(np.mean(y[:n]))


def assert_matches_monolithic(cosim, tmp_path, label, window, **run):
    """The FMUs of `cosim` again at half its step, and the monolithic run at a tenth: bit speed
    and WOB over the last `window` s differ from the monolithic by < 1 % RMS of their means,
    and halving the step changes them by less than that. Returns (half, monolithic)."""
    fmus, h = cosim.out / "fmus", cosim.summary["step_s"]
    half = drillsim(fmus, tmp_path / "half", step=h / 2, window=window, **run)
    mono = drillsim(fmus, tmp_path / "mono", step=h / 10, monolithic=True, window=window, **run)
    for name in ["bitrock.bit_speed", "bitrock.bit_force"]:
        error = rms_difference(cosim, mono, name, window)
        change = rms_difference(cosim, half, name, window)
        print(f"{label} {name}: co-simulation vs monolithic {100 * error:.4f} %, halving the step {100 * change:.4f} %")
        assert error < 0.01
        assert change < 0.01
    return half, mono


@pytest.mark.parametrize(
    "scenario, units, skip, stop, window",
    [
        # steady drilling at 100 kN on the lumped chain (§3.7)
        ("vertical-14rads", ("topdrive", "drillstring", "bitrock"), ("bha",), 20.0, 5.0),
        # the full chain with the BHA and its mud motor
        ("vertical-mud-motor", tuple(UNITS), (), 10.0, 3.0),
    ],
)
def test_cosimulation_matches_the_monolithic_reference(fmu_dir, tmp_path, scenario, units, skip, stop, window):
    """At the default step (1e-4 s), bit speed and WOB differ from the monolithic run (the same
    physics in one process, every coupling updated every 1e-5 s) by < 1 % RMS of their means;
    halving the step changes them by less than that."""
    require(fmu_dir, *units)
    stop, window = seconds(stop), seconds(window)
    cosim = drillsim(None, tmp_path / "cosim", scenario=scenario, stop=stop, step=1e-4, skip=skip)
    assert_matches_monolithic(cosim, tmp_path, scenario, window, scenario=scenario, stop=stop, skip=skip)
