"""BHA physics through fmpy.simulate_fmu, against hand statics written here independently of
the Rust code: port signs and load paths (WOB → top force, TOB → top torque), the mud motor's
13.7 rad/s on top of the string speed (thesis §5.5: bit ≈ 18.9 rad/s at 5.2 rad/s), and the
BHA resting on the low side of the horizontal hole with the wall carrying its buoyed weight."""

import json
import math
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

# Table 5.3 / Appx C: (length, bodies, OD, ID, mass or None), bit upward; steel 7860 kg/m3.
COMPONENTS = [(0.2, 1, 0.159, 0.0, 65.0), (8, 8, 0.121, 0.0, None), (36, 20, 0.125, 0.06, None),
              (1, 1, 0.136, 0.057, None), (10, 4, 0.101, 0.082, None), (1, 1, 0.136, 0.057, None)]
RHO, G, BUOYANCY = 7860.0, 9.81, 0.85
TOP_SPEED, MOTOR_SPEED = 5.2, 13.7


def buoyed_weight():
    w = 0.0
    for length, _, od, id_, mass in COMPONENTS:
        m = mass if mass is not None else RHO * math.pi / 4 * (od**2 - id_**2) * length
        w += m * G * BUOYANCY
    return w


@pytest.fixture
def bha(fmu_dir):
    path = fmu_dir / "bha.fmu"
    if not path.exists():
        pytest.skip("bha.fmu not exported")
    return path


def drill(fmu_path, wob, tob, stop, start_values=None, output=None, wob_from=0.0):
    """String bottom turning at TOP_SPEED and held axially; TOB at the bit, WOB ramped in over
    0.3 s from `wob_from` seconds on (0: from the start, so the BHA settles under it)."""
    t = np.array([0.0, wob_from, wob_from + 0.3, stop]) if wob_from > 0 else np.linspace(0.0, stop, 11)
    w = np.where(np.arange(len(t)) >= 2, wob, 0.0) if wob_from > 0 else np.full_like(t, wob)
    signals = np.array(
        list(zip(t, TOP_SPEED * t, np.full_like(t, TOP_SPEED), w, np.full_like(t, tob))),
        dtype=[("time", float), ("top_angle", float), ("top_speed", float), ("bit_force", float), ("bit_torque", float)],
    )
    return simulate_fmu(
        str(fmu_path),
        stop_time=stop,
        step_size=1e-4,
        output_interval=1e-2,
        input=signals,
        start_values=start_values or {},
        output=output or ["top_force", "top_torque", "bit_speed", "bit_position", "motor_torque"],
    )


def test_model_description_has_ports_bodies_and_probes(bha):
    md = read_model_description(str(bha))
    names = {v.name: v for v in md.modelVariables}
    for port in ["top_position", "top_velocity", "top_angle", "top_speed", "bit_force", "bit_torque", "mud_flow_rate"]:
        assert names[port].causality == "input"
    for port in ["top_force", "top_torque", "bit_position", "bit_velocity", "bit_angle", "bit_speed"]:
        assert names[port].causality == "output"
    bodies = sum(c[1] for c in COMPONENTS)
    assert f"body[{bodies - 1}].contact_force" in names and f"body[{bodies}].x" not in names
    assert f"joint[{bodies - 2}].bending_moment" in names
    for k in range(4):
        assert f"probe[{k}].whirl_speed" in names


def test_wob_and_tob_reach_the_top_and_the_motor_adds_its_speed(bha):
    # Friction off: the axial and torsional load paths are then exact (fluid spin damping
    # 0.1 N·m·s/rad per body is the only other torque, < 1 % of 2 kN·m).
    no_friction = {name: 0.0 for name in ["tangential_static_friction", "tangential_kinetic_friction",
                                          "axial_static_friction", "axial_kinetic_friction"]}
    wob, tob = 100e3, 2e3
    r = drill(bha, wob, tob, stop=1.5, start_values=no_friction)
    tail = r[r["time"] > 1.0]
    assert np.mean(tail["top_force"]) == pytest.approx(wob, rel=0.01)  # compression positive
    assert np.mean(tail["top_torque"]) == pytest.approx(tob, rel=0.02)  # resisting positive
    assert np.mean(tail["motor_torque"]) == pytest.approx(tob, rel=0.02)
    assert np.mean(tail["bit_speed"]) == pytest.approx(TOP_SPEED + MOTOR_SPEED, rel=0.01)


def test_wob_shortens_the_bha_like_springs_in_series(bha):
    # WOB ramped in over 0.3–0.6 s on a BHA settled without it: the bit moves uphole (negative) by
    # WOB · Σ L/(E A) from the bit centre to the port (bit: its upper half only). In a vertical
    # hole, so the BHA hangs straight (in the horizontal hole the S-bend where the top
    # connection lifts it off the wall adds ≈3 % of bending compliance under compression).
    no_friction = {"inclination": 0.0, "axial_static_friction": 0.0, "axial_kinetic_friction": 0.0}
    wob = 100e3
    r = drill(bha, wob, 0.0, stop=1.2, start_values=no_friction, wob_from=0.3)
    compliance = 0.0
    for k, (length, _, od, id_, _) in enumerate(COMPONENTS):
        area = math.pi / 4 * (od**2 - id_**2)
        compliance += (0.5 * length if k == 0 else length) / (2.11e11 * area)
    # The exporter makes the top link the drill string's last half segment in series with the
    # top body's upper half (so the split does not change the string): add what it adds.
    with zipfile.ZipFile(bha) as z:
        top_stiffness = json.loads(z.read("resources/bha.json"))["top"]["axial_stiffness"]
    if top_stiffness is not None:
        length, bodies, od, id_, _ = COMPONENTS[-1]
        top_half = 0.5 * length / bodies / (2.11e11 * math.pi / 4 * (od**2 - id_**2))
        compliance += 1.0 / top_stiffness - top_half
    assert np.mean(r[r["time"] > 0.8]["bit_position"]) == pytest.approx(-wob * compliance, rel=0.03)


def test_bha_rests_on_the_low_side_with_the_wall_carrying_its_weight(bha):
    bodies = sum(c[1] for c in COMPONENTS)
    out = [f"body[{i}].contact_force" for i in range(bodies)] + [f"body[{i}].y" for i in range(bodies)]
    r = drill(bha, 0.0, 0.0, stop=0.05, output=out)
    last = r[-1]
    total = sum(last[f"body[{i}].contact_force"] for i in range(bodies))
    # The top connection holds the top few metres up; the wall carries most of the weight.
    assert 0.8 * buoyed_weight() < total < 1.02 * buoyed_weight()
    # The bit and the collars lie on the low side (y < 0), at their clearance.
    assert last["body[0].y"] == pytest.approx(-(0.10 - 0.159 / 2), rel=0.05)
    assert last["body[20].y"] == pytest.approx(-(0.10 - 0.125 / 2), rel=0.05)
