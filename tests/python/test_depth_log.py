"""The drilling log (depth_log.csv) against an independent reading of the run's results.csv:
its bins cover the hole drilled, edge to edge, and each bin's ROP is its length over the time
the hole bottom took through it (bitrock.hole_depth, linearly between records), and agrees
with the recorded ROP's time mean over that time; its channels are the means of the records
in it. On the default scenario (steady drilling while the WOB comes on) and on the vertical
stick-slip case in field units (the bit standing for seconds in one bin)."""

import numpy as np
import pytest

from drillsim_run import UNITS, drillsim, require, table

FT = 0.3048
HOUR = 3600.0


@pytest.fixture(scope="module")
def steady(fmu_dir, tmp_path_factory):
    require(fmu_dir, *UNITS)
    return drillsim(fmu_dir, tmp_path_factory.mktemp("steady"), stop=20.0)


@pytest.fixture(scope="module")
def sticking(tmp_path_factory):
    return drillsim(None, tmp_path_factory.mktemp("sticking"), scenario="vertical-stick-slip", skip=["bha"],
                    monolithic=True, stop=30.0, record=1e-3, extra=["--units", "field", "--log-interval", "2 mm"])


def passed(t, h, depth):
    """When the hole bottom passed `depth`: linearly between the record before the first one
    deeper than it and that one (the start: the last record before the hole deepened)."""
    i = int(np.argmax(h > depth))
    assert h[i] > depth and i > 0
    return t[i - 1] + (depth - h[i - 1]) / (h[i] - h[i - 1]) * (t[i] - t[i - 1])


def log_of(run, length=1.0, rate=HOUR):
    """depth_log.csv's bins in SI: (top, bottom) [m], ROP [m/s], and the table."""
    log = table(run.out / "depth_log.csv")
    return log["md_top"] * length, log["md_bottom"] * length, log["rop"] / rate, log


def check_log(run, length=1.0, rate=HOUR, force=1e3):
    t = run["time"]
    # the hole does not fill in: its depth never less than before (it is not, here)
    h = np.maximum.accumulate(run["bitrock.hole_depth"])
    top, bottom, rop, log = log_of(run, length, rate)
    # The bins cover the drilled interval, edge to edge.
    assert abs(top[0] - h[0]) < 1e-9 and abs(bottom[-1] - h[-1]) < 1e-9, (top[0], h[0], bottom[-1], h[-1])
    assert np.all(top[1:] == bottom[:-1])
    assert np.all(bottom > top)
    # (a depth read back from ft is a rounding off the hole's: its ends are the hole's own)
    top[0], bottom[-1] = h[0], h[-1]
    worst_time_mean = 0.0
    for k in range(len(top)):
        t_top = passed(t, h, top[k])
        t_bottom = passed(t, h, bottom[k]) if k + 1 < len(top) else t[-1]
        assert abs(log["time_top"][k] - t_top) < 1e-9 and abs(log["time_bottom"][k] - t_bottom) < 1e-9
        # The ROP by its definition: the same decimals, the same arithmetic in another order.
        expected = (bottom[k] - top[k]) / (t_bottom - t_top)
        assert abs(rop[k] / expected - 1) < 1e-9, (k, rop[k], expected)
        # The recorded ROP's time mean over the bin (trapezoids, the ends interpolated). The
        # hole depth is the bit-rock unit's own integral of its ROP over its internal steps;
        # results.csv samples the ROP once a record. Where the ROP moves one way between two
        # records, its integral over them lies within dt |its change| / 2 of the trapezoid;
        # the bin's ends, between records, add at most a record's drilling each, ROP dt.
        inside = (t > t_top) & (t < t_bottom)
        times = np.concatenate([[t_top], t[inside], [t_bottom]])
        rates = np.interp(times, t, run["bitrock.rop"])
        mean = np.trapezoid(rates, times) / (t_bottom - t_top)
        dt = t[1] - t[0]
        bound = dt * (0.5 * np.abs(np.diff(rates)).sum() + 2 * rates.max()) / (rop[k] * (t_bottom - t_top))
        off = abs(mean / rop[k] - 1)
        worst_time_mean = max(worst_time_mean, off / bound)
        assert off < bound, (k, rop[k], mean, bound)
        # Each channel: the mean of the records in the bin's time.
        last = k + 1 == len(top)
        records = (t >= t_top) & ((t <= t_bottom) if last else (t < t_bottom))
        assert log["records"][k] == records.sum()
        wob = run["bitrock.bit_force"][records].mean()
        assert abs(log["wob"][k] * force - wob) <= 1e-9 * abs(wob), (k, log["wob"][k], wob)
    return top, bottom, worst_time_mean


def test_the_default_runs_log_covers_what_it_drilled_in_a_few_tens_of_round_bins(steady):
    top, bottom, worst = check_log(steady)
    widest = (bottom - top).max()
    # The automatic interval: 1, 2 or 5 x 10^k m, a few tens of bins, whole multiples inside.
    decade = 10 ** np.floor(np.log10(widest))
    nice = min((1, 2, 5), key=lambda m: abs(widest / decade - m))
    assert abs(widest / decade - nice) < 1e-9, widest
    interval = nice * decade
    assert 15 <= len(top) <= 60, len(top)
    edges = top[1:] / interval
    assert np.all(np.abs(edges - np.round(edges)) < 1e-6), edges
    assert "chosen for the depth drilled" in steady.stderr
    print(f"{len(top)} bins of {interval} m over {bottom[-1] - top[0]:.4f} m; the recorded ROP's time mean "
          f"within {worst:.3f} of its bound")


def test_the_stick_slip_log_in_field_units_keeps_the_stalls_in_their_bins(sticking):
    top, bottom, worst = check_log(sticking, length=FT, rate=HOUR / FT, force=4448.2216152605)
    # 2 mm bins, in ft; every one but the first and last whole.
    widths = bottom[1:-1] - top[1:-1]
    assert np.all(np.abs(widths - 0.002) < 1e-9), widths
    # The bit stands in some bins (stuck most of their time, drilled at a crawl) and slips
    # through others: what a log against depth shows of stick-slip.
    log = table(sticking.out / "depth_log.csv")
    stalls = log["stuck_fraction"] > 0.5
    assert stalls.any() and (~stalls).any()
    assert log["rop"][stalls].max() < 0.2 * log["rop"][~stalls].max()
    print(f"{len(top)} bins, {stalls.sum()} stalled; the recorded ROP's time mean within {worst:.3f} of its bound")


def test_a_run_that_does_not_drill_has_a_note_not_a_log(tmp_path):
    run = drillsim(None, tmp_path, scenario="vertical-stick-slip", skip=["bha"], monolithic=True, stop=1.0,
                   record=0.01, withs=["bit_rock.off_bottom=2"])
    assert not (tmp_path / "depth_log.csv").exists()
    assert "no depth log: the hole did not deepen from 1722.000 m in 0–1 s" in run.stderr, run.stderr


@pytest.mark.parametrize("interval, said", [
    ("5 s", "--log-interval 5 s: \"5 s\" is a time (s), but a length (m) is expected here"),
    ("-1 m", "--log-interval -1 m: must be a positive length"),
])
def test_a_bad_interval_is_refused_naming_it(tmp_path, interval, said):
    done = drillsim(None, tmp_path, scenario="vertical-stick-slip", skip=["bha"], monolithic=True, stop=0.1,
                    check=False, extra=[f"--log-interval={interval}"])
    assert done.returncode != 0 and said in done.stderr, done.stderr
