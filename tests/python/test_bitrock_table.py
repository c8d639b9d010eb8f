"""The measured-table bit–rock unit (bitrock_table.fmu, `[bit_rock] law = "table"`) through
drillsim's master: drilling steadily, it reads its table (interpolated here, independently of
the Rust code, from the CSV the scenario names); in the vertical well it sticks and slips like
the thesis law the table was sampled from; it passes check-fmu in the bitrock role."""

import subprocess

import numpy as np
import pytest

from conftest import ROOT
from drillsim_run import SCENARIOS, drillsim

TABLE = SCENARIOS / "bit-performance-yc.csv"
RPM = 2 * np.pi / 60


def read_table(path):
    """The CSV as SI grids: WOB [N], speed [rad/s] → ROP [m/s], TOB [N·m]. Written for the
    units this file uses (kN, rpm, m/h, kN.m), which the header must name."""
    lines = [l for l in path.read_text().splitlines() if l.strip() and not l.startswith("#")]
    assert [c.strip() for c in lines[0].split(",")] == ["wob [kN]", "speed [rpm]", "rop [m/h]", "tob [kN.m]"]
    rows = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    wob, speed = np.unique(rows[:, 0]) * 1e3, np.unique(rows[:, 1]) * RPM
    rop, tob = np.zeros((len(wob), len(speed))), np.zeros((len(wob), len(speed)))
    for w, s, r, t in rows:
        i, j = np.searchsorted(wob, w * 1e3), np.argmin(abs(speed - s * RPM))
        rop[i, j], tob[i, j] = r / 3600, t * 1e3
    return wob, speed, rop, tob


def bilinear(wob_axis, speed_axis, grid, wob, speed):
    i = np.clip(np.searchsorted(wob_axis, wob) - 1, 0, len(wob_axis) - 2)
    j = np.clip(np.searchsorted(speed_axis, speed) - 1, 0, len(speed_axis) - 2)
    u = (wob - wob_axis[i]) / (wob_axis[i + 1] - wob_axis[i])
    v = (speed - speed_axis[j]) / (speed_axis[j + 1] - speed_axis[j])
    return ((1 - u) * (1 - v) * grid[i, j] + u * (1 - v) * grid[i + 1, j]
            + (1 - u) * v * grid[i, j + 1] + u * v * grid[i + 1, j + 1])


def test_drilling_steadily_the_unit_reads_its_table(tmp_path):
    """The bit alone, fed by the prescribed source at the law's steady ROP for the WOB set-point
    (100 kN) at 6.28 rad/s: the WOB settles at the set-point and TOB and ROP are the table's
    there (100 kN is a grid WOB, 59.97 rpm lies 0.05 % of a cell from the 60 rpm column)."""
    run = drillsim(None, tmp_path, scenario="vertical-table", stop=3.0, window=1.0,
                   skip=("topdrive", "drillstring", "bha"))
    wob_axis, speed_axis, rop, tob = read_table(TABLE)
    assert run.summary["mean_wob"] == pytest.approx(100e3, rel=1e-9)
    speed = run.summary["bit_speed"]["mean"]
    assert speed == pytest.approx(6.28, rel=1e-9)
    assert run.summary["mean_tob"] == pytest.approx(bilinear(wob_axis, speed_axis, tob, 100e3, speed), rel=1e-9)
    assert run.summary["mean_rop"] == pytest.approx(bilinear(wob_axis, speed_axis, rop, 100e3, speed), rel=1e-9)
    # The unit's own FMU plays the bitrock role by the port contract.
    fmu = tmp_path / "fmus" / "bitrock_table.fmu"
    done = subprocess.run(["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "check-fmu", str(fmu), "--role", "bitrock"],
                          cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_in_the_vertical_well_it_sticks_like_the_law_it_was_sampled_from(tmp_path):
    """V7 (vertical-stick-slip.toml: 6.28 rad/s, 100 kN, string on the bit as §3.7 models it)
    with the thesis law and with the table sampled from it: both stick and slip. Measured at
    1e-4 s over the last 10 of 30 s: severity 2.08 / 1.86, stuck 64 % / 57 %, WOB 116.2 / 113.7
    kN, TOB 5.2 / 4.6 kN·m, ROP 24.4 / 27.9 m/h. The table resolves the low speeds where the
    bit sticks only at 0, 1 and 20 rpm, so torque and ROP agree to the tolerances below, not
    to the interpolation error of steady drilling."""
    law = drillsim(None, tmp_path / "law", scenario="vertical-stick-slip", stop=30.0, window=10.0, skip=("bha",))
    table = drillsim(None, tmp_path / "table", scenario="vertical-table", stop=30.0, window=10.0, skip=("bha",))
    for run in (law, table):
        assert run.summary["stick_slip"]["severity"] > 0.8, run.summary["stick_slip"]
        assert run.summary["stick_slip"]["stuck_fraction"] > 0.2, run.summary["stick_slip"]
    assert table.summary["mean_wob"] == pytest.approx(law.summary["mean_wob"], rel=0.05)
    assert table.summary["mean_tob"] == pytest.approx(law.summary["mean_tob"], rel=0.2)
    assert table.summary["mean_rop"] == pytest.approx(law.summary["mean_rop"], rel=0.25)
