"""Drill-string physics through fmpy: the hanging and rotating string against the soft-string
statics of SPEC §3 written here from the thesis's default string (Appx C) and well (Appx A),
pull-out drag, the agitator, and impossible strings refused with a message that names them."""

import json
import math
import shutil

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi2 import FMU2Slave

from conftest import Log

G, RHO_STEEL, BF = 9.81, 7860.0, 0.85  # Appx C: buoyancy factor fixed at 0.85
KOP, RADIUS = 1720.0, 294.1
DP, HWDP = (0.101, 0.082), (0.132, 0.060)
# Appx C, top down: (length, (OD, ID), segments)
DEFAULT_STRING = [
    (10.0, DP, 1), (1300.0, DP, 6), (390.0, HWDP, 3), (171.0, HWDP, 7),
    (289.0, DP, 13), (1520.0, DP, 15), (9.0, HWDP, 1), (600.0, DP, 6),
]


def tvd(md):
    """Default well: vertical to KOP, circular build of radius 294.1 m to 90°, horizontal."""
    if md <= KOP:
        return md
    return KOP + RADIUS * math.sin(min((md - KOP) / RADIUS, math.pi / 2))


def weight_times_tvd_span():
    """Σ over segments of buoyed weight per length × the segment's TVD span [N]."""
    total, md = 0.0, 0.0
    for length, (od, inner), n in DEFAULT_STRING:
        w = RHO_STEEL * math.pi / 4 * (od**2 - inner**2) * G * BF
        for k in range(n):
            total += w * (tvd(md + (k + 1) * length / n) - tvd(md + k * length / n))
        md += length
    return total


@pytest.fixture
def drillstring(fmu_dir):
    return fmu_dir / "drillstring.fmu"


def quill(stop, velocity=0.0, speed=0.0, ramp=2.0):
    """Quill velocity and speed ramped up linearly over `ramp`, position and angle their
    integrals, as an fmpy input table."""
    t = np.linspace(0.0, stop, int(stop * 100) + 1)
    f = np.clip(t / ramp, 0.0, 1.0)
    integral = np.where(t < ramp, t**2 / (2 * ramp), t - ramp / 2)
    return np.array(
        list(zip(t, velocity * integral, velocity * f, speed * integral, speed * f)),
        dtype=[("time", float), ("top_position", float), ("top_velocity", float), ("top_angle", float), ("top_speed", float)],
    )


def test_hangs_at_rest_with_the_soft_string_hook_load(drillstring):
    result = simulate_fmu(str(drillstring), stop_time=1.0, step_size=1e-3, output=["hook_load", "top_force", "bottom_velocity", "segment[1].tension"])
    expected = weight_times_tvd_span()
    assert result["hook_load"][0] == pytest.approx(expected, rel=1e-3)
    assert result["hook_load"][-1] == pytest.approx(expected, rel=1e-3)
    # PORTS.md: a hanging string pulls on the quill, top_force is negative
    assert result["top_force"][-1] == pytest.approx(-result["hook_load"][-1], rel=1e-12)
    assert abs(result["bottom_velocity"]).max() < 1e-6


def test_rotating_combined_friction_keeps_the_hook_load_and_needs_torque(drillstring):
    stop = 40.0
    result = simulate_fmu(
        str(drillstring), stop_time=stop, step_size=1e-3, input=quill(stop, speed=5.2, ramp=5.0),
        start_values={"friction_mode": 1}, output=["hook_load", "surface_torque", "bottom_speed"],
    )
    tail = result[result["time"] > stop - 5.0]
    assert tail["hook_load"].mean() == pytest.approx(weight_times_tvd_span(), rel=1e-2)
    assert tail["bottom_speed"].mean() == pytest.approx(5.2, rel=1e-2)
    # rotating friction over the build and horizontal: kN·m, not N·m
    assert 1e3 < tail["surface_torque"].mean() < 2e4


def test_pulling_out_drags_more_than_the_weight(drillstring):
    stop = 20.0
    result = simulate_fmu(str(drillstring), stop_time=stop, step_size=1e-3, input=quill(stop, velocity=-0.3), output=["hook_load", "bottom_velocity", "segment[40].stuck"])
    tail = result[result["time"] > stop - 3.0]
    assert tail["bottom_velocity"].mean() == pytest.approx(-0.3, rel=0.05)
    assert tail["hook_load"].mean() > 1.1 * weight_times_tvd_span()
    assert not tail["segment[40].stuck"].any()


def test_agitator_oscillates_at_the_set_frequency_and_amplitude(drillstring):
    result = simulate_fmu(
        str(drillstring), stop_time=1.0, step_size=1e-4, output_interval=1e-4,
        start_values={"agitator_enabled": True, "agitator_amplitude": 100e3},
        output=["agitator_force", "segment[46].tension", "segment[30].tension"],
    )
    force = result["agitator_force"]
    assert abs(force).max() == pytest.approx(100e3, rel=5e-3)
    up = np.where((force[:-1] < 0) & (force[1:] >= 0))[0]
    period = (result["time"][up[-1]] - result["time"][up[0]]) / (len(up) - 1)
    assert 2 * math.pi / period == pytest.approx(125.0, rel=5e-3)
    # the string next to the tool responds, much more than 700 m up
    near = np.ptp(result["segment[46].tension"][5000:])
    far = np.ptp(result["segment[30].tension"][5000:])
    assert near > 1e4 and far < near


def edited_fmu(unit_dir, tmp_path, edit):
    """A copy of the extracted FMU whose resources/drillstring.json went through `edit`."""
    copy = tmp_path / "edited"
    shutil.copytree(unit_dir, copy)
    path = copy / "resources" / "drillstring.json"
    config = json.loads(path.read_text())
    edit(config)
    path.write_text(json.dumps(config))
    return copy


@pytest.mark.parametrize(
    "edit, named",
    [
        (lambda c: c["sections"][1].update(inner_diameter=0.2), "sections[1] (DP vertical).outer_diameter"),
        (lambda c: c["sections"][2].update(segments=0), "sections[2] (HWDP vertical).segments"),
        (lambda c: c["survey"][2].update(md=1000.0), "survey[2].md = 1000"),
    ],
)
def test_impossible_string_is_refused_by_name(units, tmp_path, edit, named):
    unit = units["drillstring"]
    directory = edited_fmu(unit.dir, tmp_path, edit)
    log = Log()
    fmu = FMU2Slave(guid=unit.md.guid, unzipDirectory=str(directory), modelIdentifier="drillstring", instanceName="bad")
    with pytest.raises(Exception):
        fmu.instantiate(callbacks=log.callbacks)
    assert named in log.text(), log.text()


def test_parameter_making_the_pipe_too_big_for_the_hole_is_refused(units):
    unit = units["drillstring"]
    fmu, log = unit.slave()
    fmu.instantiate(callbacks=log.callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([unit.vr["wellbore_radius"]], [0.05])
    with pytest.raises(Exception):
        fmu.exitInitializationMode()
    assert "outer_diameter" in log.text() and "wellbore" in log.text(), log.text()
    fmu.freeInstance()
