"""The operation sequence (`[[schedule]]`): scenarios/vertical-rpm-ramp.toml ramps the rotary
speed from 60 to 160 rpm at 100 kN, the string on the bit. Stick-slip at the start, none at the
end, under the Rust master and under the fmpy master alike; the fmpy master reads the schedule
from the exported SSP's `drillsim.schedule` annotation, so the file carries it."""

import numpy as np

import master
from drillsim_run import drillsim, require

STOP = 50.0
STEP = 1e-3
START_WINDOW = (15.0, 25.0)  # 60 rpm, stick-slip developed (the ramp starts at 25 s)
END_WINDOW = (45.0, 50.0)  # 160 rpm, 10 s after the ramp


def severity(time, speed, window):
    """(max - min) / (2 mean) of the bit speed over the window, and the stuck fraction."""
    w = speed[(time >= window[0]) & (time <= window[1])]
    return (w.max() - w.min()) / (2 * w.mean()), float(np.mean(np.abs(w) < 0.1))


def test_rpm_ramp_cures_stick_slip_in_both_masters(fmu_dir, tmp_path):
    require(fmu_dir, "topdrive", "drillstring", "bitrock")
    rust = drillsim(None, tmp_path / "rust", scenario="vertical-rpm-ramp", step=STEP, skip=("bha",), record=0.01)
    t = rust["time"]
    quill = rust["topdrive.quill_speed"]
    # The set-point the schedule gives: 6.28 rad/s, then linear to 16.76 rad/s over 25-35 s.
    for at, want in ((20.0, 6.28), (30.0, 6.28 + 0.5 * (16.76 - 6.28)), (40.0, 16.76)):
        k = np.argmin(np.abs(t - at))
        assert abs(quill[k] - want) < 0.03 * want, f"quill {quill[k]:.3f} rad/s at {at} s, set-point {want:.3f}"
    start, stuck = severity(t, rust["bitrock.bit_speed"], START_WINDOW)
    end, _ = severity(t, rust["bitrock.bit_speed"], END_WINDOW)
    print(f"Rust master: severity {start:.3f} (stuck {100 * stuck:.0f} %) at 60 rpm, {end:.3f} at 160 rpm")
    assert start > 1.0 and stuck > 0.2, (start, stuck)
    assert end < 0.2, end

    fmus = tmp_path / "rust" / "fmus"
    schedule = master.read_schedule(fmus / "drilling.ssp")
    assert schedule == [{"at": 25.0, "ramp": 10.0, "component": "topdrive", "variable": "speed_setpoint", "value": 16.76, "when": None}]
    still = {"velocity": 0.0, "speed": 0.0, "flow_mean": 0.0, "flow_amplitude": 0.0, "flow_frequency": 0.0}
    names, rows, _ = master.simulate(fmus, STOP, STEP, still, record=0.01, skip=("bha",), schedule=schedule)
    assert names == rust.names
    # The same FMUs, scheme and points: the same numbers, the schedule's included.
    for k, name in enumerate(names):
        scale = max(np.max(np.abs(rust[name])), 1e-12)
        assert np.max(np.abs(rows[:, k] - rust[name])) / scale < 1e-9, name
    assert severity(rows[:, 0], rows[:, names.index("bitrock.bit_speed")], END_WINDOW)[0] < 0.2


def test_pick_up_rotate_off_bottom_and_tag_bottom(fmu_dir, tmp_path):
    """scenarios/vertical-pickup-tag.toml: drill, pick up 1 m at 20-25 s, rotate off bottom to
    40 s, give the brake back to the auto-driller at 50 kN, which tags bottom; once on bottom
    (a schedule entry on a condition) the set-point ramps to 100 kN over 5 s and it drills
    again. The fmpy master, reading the schedule and its condition from the SSP, gives the same
    series."""
    require(fmu_dir, "topdrive", "drillstring", "bitrock")
    run = drillsim(None, tmp_path / "run", scenario="vertical-pickup-tag", step=STEP, skip=("bha",), record=0.01)
    t, wob, hook = run["time"], run["bitrock.bit_force"], run["topdrive.hook_load"]

    def over(name, a, b):
        return run[name][(t >= a) & (t <= b)]

    on_bottom = over("bitrock.bit_force", 19.0, 20.0).mean()
    assert on_bottom > 80e3, f"drilling before the pick-up: WOB {on_bottom / 1e3:.1f} kN"
    # Off bottom: no weight on the bit anywhere from 26 s to 40 s, the bit half a metre up at least.
    assert over("bitrock.bit_force", 26.0, 40.0).max() == 0.0
    lifted = over("bitrock.bit_position", 19.9, 20.0).mean() - over("bitrock.bit_position", 30.0, 40.0).max()
    assert lifted > 0.5, f"lifted {lifted:.3f} m"
    # The bit turns freely, with the quill, no stick-slip.
    sev, stuck = severity(t, run["bitrock.bit_speed"], (30.0, 40.0))
    assert sev < 0.05 and stuck == 0.0, (sev, stuck)
    # The weight indicator: the hook load off bottom less the hook load drilling is the WOB.
    off = over("topdrive.hook_load", 30.0, 40.0).mean()
    drilling = over("topdrive.hook_load", 19.0, 20.0).mean()
    assert abs((off - drilling) - on_bottom) < 0.03 * on_bottom, (off, drilling, on_bottom)
    # Tagging: the set-point 50 kN from 40 s; the first record after 40 s with the bit on
    # bottom (> 1 kN) starts the ramp to 100 kN, 5 s long.
    target = run["topdrive.wob_target"]
    tag = t[np.argmax((t > 40.0) & (wob > 1e3))]
    print(f"tagged bottom at {tag:.2f} s")
    assert 42.0 < tag < 66.0, tag
    for at, want in ((tag - 1.0, 50e3), (tag + 2.5, 75e3), (tag + 6.0, 100e3)):
        k = np.argmin(np.abs(t - at))
        assert abs(target[k] - want) < 0.02 * want, f"WOB target {target[k] / 1e3:.1f} kN at {at:.2f} s, not {want / 1e3:.0f}"
    # Back on bottom: the WOB rebuilt and the bit sticking and slipping again.
    assert over("bitrock.bit_force", 65.0, 70.0).mean() > 70e3
    assert severity(t, run["bitrock.bit_speed"], (60.0, 70.0))[0] > 0.8

    fmus = tmp_path / "run" / "fmus"
    schedule = master.read_schedule(fmus / "drilling.ssp")
    assert schedule[-1]["when"] == {"component": "bitrock", "variable": "bit_force", "above": True, "threshold": 1e3}
    still = {"velocity": 0.0, "speed": 0.0, "flow_mean": 0.0, "flow_amplitude": 0.0, "flow_frequency": 0.0}
    names, rows, _ = master.simulate(fmus, 70.0, STEP, still, record=0.01, skip=("bha",), schedule=schedule)
    assert names == run.names
    for k, name in enumerate(names):
        scale = max(np.max(np.abs(run[name])), 1e-12)
        assert np.max(np.abs(rows[:, k] - run[name])) / scale < 1e-9, name
