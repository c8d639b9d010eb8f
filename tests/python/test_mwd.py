"""MWD-style channels (`drillsim run --mwd RATE`) against an independent resampling of the
run's results.csv in numpy: every sensor channel of mwd.csv at 100 Hz is the mean of the ten
1 kHz records of its period (t - 10 ms, t]; mwd_summary.csv's seconds hold the peaks, RMS,
speeds and shock counts of the full-rate records in them. The default scenario's gauge (12 m
behind the bit) over 30 s, its housing shocks from 25 s on. Rates the record cannot give and
a run without a gauge are refused, naming the problem."""

import numpy as np
import pytest

from drillsim_run import UNITS, drillsim, require, table

G = 9.80665
SENSOR = "bha.sensor[0]."


@pytest.fixture(scope="module")
def gauge(fmu_dir, tmp_path_factory):
    require(fmu_dir, *UNITS)
    return drillsim(fmu_dir, tmp_path_factory.mktemp("mwd"), stop=30.0, record=1e-3, extra=["--mwd", "100 Hz"])


def test_the_channels_are_the_means_of_their_periods(gauge):
    mwd = table(gauge.out / "mwd.csv")
    t = gauge["time"]
    channels = [n for n in gauge.names if n.startswith(SENSOR)]
    assert set(mwd.dtype.names) == {"time", *channels}, mwd.dtype.names
    assert len(channels) >= 4, channels
    per = 10  # 1 kHz records per 100 Hz sample
    samples = (len(t) - 1) // per
    assert len(mwd) == samples
    # Each sample stamped at the end of its period, the last of its records.
    assert np.allclose(mwd["time"], t[per::per][:samples], rtol=0, atol=1e-12)
    for c in channels:
        x = gauge[c][1:1 + samples * per].reshape(samples, per).mean(axis=1)
        # The same ten decimals summed in another order: a few units in the last place of the
        # channel's size; a period off by one record would be off by its change over 1 ms.
        scale = np.sqrt(np.mean(x ** 2))
        assert np.max(np.abs(mwd[c] - x)) <= 1e-12 * scale, (c, np.max(np.abs(mwd[c] - x)), scale)


def test_the_summary_seconds_read_the_full_rate_record(gauge):
    s = table(gauge.out / "mwd_summary.csv")
    t = gauge["time"]
    lateral = np.hypot(gauge[SENSOR + "acceleration_lateral"], gauge[SENSOR + "acceleration_tangential"]) / G
    axial = gauge[SENSOR + "acceleration_axial"] / G
    speed = gauge[SENSOR + "speed"]
    # Whole seconds only: 0-1 ... 29-30 (the record at 30 s opens a second the run ends in).
    assert len(s) == 30 and s["time_start"][0] == 0 and s["time_end"][-1] == 30
    # Shocks: separate excursions above the threshold, each counted in the second it starts in.
    starts = {g: np.flatnonzero((lateral[1:] > g) & ~(lateral[:-1] > g)) + 1 for g in (15, 25, 50)}
    for g in starts:
        if lateral[0] > g:
            starts[g] = np.concatenate([[0], starts[g]])
    for k in range(len(s)):
        second = (t >= k - 1e-9) & (t < k + 1 - 1e-9)
        assert second.sum() == 1000
        for column, expected in [
            ("lateral_peak", lateral[second].max()),
            ("lateral_rms", np.sqrt(np.mean(lateral[second] ** 2))),
            ("axial_peak", np.abs(axial[second]).max()),
            ("axial_rms", np.sqrt(np.mean(axial[second] ** 2))),
            ("speed_min", speed[second].min()),
            ("speed_max", speed[second].max()),
            ("speed_mean", speed[second].mean()),
        ]:
            got = s[SENSOR + column][k]
            assert abs(got - expected) <= 1e-12 * max(abs(expected), 1.0), (k, column, got, expected)
        for g, at in starts.items():
            assert s[SENSOR + f"shocks_above_{g}g"][k] == np.sum((t[at] >= k - 1e-9) & (t[at] < k + 1 - 1e-9)), (k, g)
    # The gauge's housing shocks of the README: a few above 15 g in the run's last seconds.
    total = s[SENSOR + "shocks_above_15g"].sum()
    assert 1 <= total <= 20, total
    # Over the summary's window (its records from 25 s on) the count summary.json's shock rate
    # is made of: the same excursions, counted by the same reading (risk.rs).
    window = gauge.summary["window_s"]
    rate = gauge.summary["sensors"][0]["lateral_shock"]["shocks_per_second"][0]
    records = np.sum(t >= t[-1] - window)
    last = s["time_start"] >= t[-1] - window - 1e-9
    assert abs(s[SENSOR + "shocks_above_15g"][last].sum() - rate * records * 1e-3) < 1e-9
    print(f"{total:.0f} shocks above 15 g in 30 s, peak {s[SENSOR + 'lateral_peak'].max():.2f} g")


@pytest.mark.parametrize("rate, said", [
    ("2 kHz", "--mwd 2000 Hz: above the record's rate, 1000 Hz (a record every 0.001 s)"),
    ("300 Hz", "--mwd 300 Hz: the record's rate, 1000 Hz, is not a whole multiple of it"),
    ("100 rpm", "--mwd 100 rpm: \"100 rpm\" is an angular speed (rpm), but a frequency (Hz) is expected here"),
])
def test_a_rate_the_record_cannot_give_is_refused(tmp_path, rate, said):
    done = drillsim(None, tmp_path, stop=1.0, check=False, extra=["--mwd", rate])
    assert done.returncode != 0 and said in done.stderr, done.stderr


def test_a_run_without_a_gauge_is_refused(tmp_path):
    done = drillsim(None, tmp_path, scenario="vertical-stick-slip", skip=["bha"], monolithic=True, stop=0.1,
                    check=False, extra=["--mwd", "100 Hz"])
    assert done.returncode != 0 and "--mwd: the run has no downhole sensor" in done.stderr, done.stderr
