"""`drillsim td` against an independent soft-string torque and drag written here, on the
Septimus well: pick-up, slack-off and rotating hook loads and the off-bottom surface torque
within 1 % at three friction factors; and the friction factors back-calculated from synthetic
rig readings (made by this reference with noise, in field units) within 0.01.

The reference reads the scenario file itself and integrates the soft-string equations
(Johancsik et al. 1984, in vector form) up from the bit in 0.5 m steps along a minimum-curvature
path of its own: dT = w cos(inc) ds + F_fluid ± mu |T dt + w_perp ds|, dM = mu N r_o +
(fluid torque). It shares no code with the string unit. The conventions it copies are what
`drillsim td` documents: the BHA as soft string below the string, the string at a shallower bit
depth the scenario's lowest metres, tripping at 0.3 m/s with the pumps off, rotating at the
quill's set-point speed, friction wherever the pipe touches (`vertical_section_friction` on,
so neither side needs the 1° vertical rule)."""

import json
import math
import pathlib
import subprocess
import tomllib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "septimus-horizontal.toml"
TRIP = 0.3  # m/s
G = 9.81
STEEL = 7860.0
LBF = 4.4482216152605
FT = 0.3048


def drillsim_td(out, *args):
    cmd = ["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "td", str(SCENARIO), "--out", str(out),
           "--with", "string.friction.vertical_section_friction=true", "--no-plots", *args]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def read_csv(path):
    with open(path) as f:
        header = [h.split(" [")[0] for h in f.readline().strip().split(",")]
    data = np.genfromtxt(path, delimiter=",", skip_header=1)
    return {name: data[:, k] for k, name in enumerate(header)}


class Well:
    """Minimum-curvature path through the scenario's survey stations: tangent at any MD."""

    def __init__(self, stations):
        self.md = [s["md"] for s in stations]
        self.t = [self.unit(math.radians(s["inclination"]), math.radians(s["azimuth"])) for s in stations]

    @staticmethod
    def unit(inc, azi):
        return np.array([math.sin(inc) * math.cos(azi), math.sin(inc) * math.sin(azi), math.cos(inc)])

    def tangent(self, md):
        k = max(i for i in range(len(self.md) - 1) if self.md[i] <= md or i == 0)
        k = min(k, len(self.md) - 2)
        a, b = self.t[k], self.t[k + 1]
        f = (md - self.md[k]) / (self.md[k + 1] - self.md[k])
        angle = math.acos(max(-1.0, min(1.0, float(a @ b))))
        if angle < 1e-12:
            return a
        # the arc between the two station directions, at the fraction of its length
        return (math.sin((1 - f) * angle) * a + math.sin(f * angle) * b) / math.sin(angle)


class Reference:
    """The scenario's string and BHA as soft string, bit at the bottom."""

    def __init__(self, scenario_path):
        s = tomllib.loads(pathlib.Path(scenario_path).read_text())
        self.well = Well(s["well"]["survey"])
        self.mud = s["fluid"]["density"]
        self.hole = s["well"]["hole_radius"]
        self.alpha_pipe = s["fluid"]["pipe_friction_factor"]
        self.alpha_annulus = s["fluid"]["annulus_friction_factor"]
        self.viscosity = s["fluid"]["viscosity"]
        self.speed = s["operation"]["speed_setpoint"]
        # (length, od, id, steel density) top down
        self.tubes = [(x["length"], x["outer_diameter"], x["inner_diameter"], STEEL) for x in s["string"]["sections"]]
        bha_steel = s["bha"]["material"]["density"]
        for c in reversed(s["bha"]["components"]):
            area = math.pi / 4 * (c["outer_diameter"] ** 2 - c["inner_diameter"] ** 2)
            density = c["mass"] / (area * c["length"]) if "mass" in c else bha_steel
            self.tubes.append((c["length"], c["outer_diameter"], c["inner_diameter"], density))
        self.total = sum(t[0] for t in self.tubes)

    def elements(self, bit_depth, ds):
        """The string in the hole with the bit at `bit_depth`, bottom up, as elements of at most
        `ds` that do not straddle two tubes: (lower md, upper md, tube)."""
        out, cut = [], self.total - bit_depth  # what a trip has taken off at the top
        top = 0.0
        for tube in self.tubes:
            start = max(top, cut)
            end = top + tube[0]
            top = end
            if end <= start:
                continue
            n = math.ceil((end - start) / ds)
            for k in range(n):
                # depths in the hole: shifted up by what was taken off
                a, b = start + k * (end - start) / n - cut, start + (k + 1) * (end - start) / n - cut
                out.append((b, a, tube))
        return list(reversed(out))

    def loads(self, bit_depth, mu_at, velocity, speed, ds=0.5):
        """(hook load [N], surface torque [N m]) of the string moving at `velocity` (downhole +)
        and `speed`, free at the bit, no mud flow; `mu_at(md)` the friction factor there."""
        down = np.array([0.0, 0.0, 1.0])
        tension, torque = 0.0, 0.0
        for lower, upper, (_, od, id_, density) in self.elements(bit_depth, ds):
            length = lower - upper
            mu = mu_at(0.5 * (lower + upper))
            ro, ri = od / 2, id_ / 2
            w = density * math.pi * (ro * ro - ri * ri) * G * (1 - self.mud / density)
            t_low, t_up = self.well.tangent(lower), self.well.tangent(upper)
            t_mid = self.well.tangent(0.5 * (lower + upper))
            w_perp = w * length * (down - (down @ t_mid) * t_mid)
            # mud drag on the moving pipe with no flow (Darcy-Weisbach on the pipe's own speed)
            drag = (self.alpha_pipe * self.mud * math.pi * ri / 4
                    + self.alpha_annulus * self.mud * math.pi * (self.hole + ro) / 4) * length
            fluid = -drag * velocity * abs(velocity)
            t_new = tension + w * length * (down @ t_mid) + fluid
            sliding = math.hypot(velocity, speed * ro)
            for _ in range(3):  # the normal force at the element's mean tension
                mean = 0.5 * (tension + t_new)
                normal = np.linalg.norm(mean * (t_low - t_up) + w_perp)
                axial = mu * normal * velocity / sliding if sliding > 0 else 0.0
                t_new = tension + w * length * (down @ t_mid) + fluid - axial
            tangential = mu * normal * speed * ro / sliding if sliding > 0 else 0.0
            viscous = 2 * math.pi * self.viscosity * ro ** 3 / (self.hole - ro) * length * speed
            torque += tangential * ro + viscous
            tension = t_new
        return tension, torque

    def cases(self, bit_depth, mu_at):
        rotating = self.loads(bit_depth, mu_at, 0.0, self.speed)
        return {
            "pick-up hook load": self.loads(bit_depth, mu_at, -TRIP, 0.0)[0],
            "slack-off hook load": self.loads(bit_depth, mu_at, TRIP, 0.0)[0],
            "rotating off-bottom hook load": rotating[0],
            "off-bottom surface torque": rotating[1],
        }


DEPTHS = [1900.0, 2500.0, 3400.0]
FACTORS = [0.15, 0.25, 0.35]


def test_td_matches_an_independent_soft_string_at_three_friction_factors(tmp_path):
    ref = Reference(SCENARIO)
    printed = drillsim_td(tmp_path, "--friction", ",".join(map(str, FACTORS)), "--from", "1900 m", "--every", "300 m")
    table = read_csv(tmp_path / "torque_drag.csv")
    depths = list(DEPTHS) + [float(table["bit depth"].max())]
    assert abs(depths[-1] - ref.total) < 1e-6, (depths[-1], ref.total)
    assert "FF 0.25" in printed
    worst = {}
    for mu in FACTORS:
        for d in depths:
            rows = np.where((np.abs(table["bit depth"] - d) < 1e-6) & (table["open-hole friction factor"] == mu))[0]
            assert len(rows) == 1, (d, mu)
            expected = ref.cases(d, lambda md, mu=mu: mu)
            for name, want in expected.items():
                got = table[name][rows[0]] * 1e3  # the CSV is in kN and kN·m
                error = abs(got - want) / abs(want)
                worst[name] = max(worst.get(name, 0.0), error)
                assert error < 0.01, f"{name} at {d} m, FF {mu}: td {got:.1f}, reference {want:.1f} ({error:.2%})"
    print("largest relative differences:", {k: f"{v:.3%}" for k, v in worst.items()})


def test_friction_factors_are_recovered_from_noisy_field_unit_readings(tmp_path):
    ref = Reference(SCENARIO)
    shoe, cased, open_hole = 2000.0, 0.18, 0.27
    rng = np.random.default_rng(7)
    lines = ["Bit depth (ft),Pick-up (klbf),Slack-off (klbf),Rotating (klbf),Torque (kft.lbf)"]
    # ten stands' readings below the shoe, 0.2 % noise (a weight indicator's calibration)
    for d in np.arange(2050.0, 4345.0, 250.0):
        cases = ref.cases(d, lambda md: cased if md < shoe else open_hole)
        noisy = {k: v * (1 + 0.002 * rng.standard_normal()) for k, v in cases.items()}
        lines.append(
            f"{d / FT:.1f},{noisy['pick-up hook load'] / LBF / 1e3:.3f},{noisy['slack-off hook load'] / LBF / 1e3:.3f},"
            f"{noisy['rotating off-bottom hook load'] / LBF / 1e3:.3f},{noisy['off-bottom surface torque'] / (LBF * FT) / 1e3:.4f}"
        )
    measured = tmp_path / "rig.csv"
    measured.write_text("\n".join(lines) + "\n")
    drillsim_td(tmp_path, "--measured", str(measured), "--shoe", f"{shoe / FT} ft", "--every", "500 m")
    fit = json.loads((tmp_path / "friction_fit.json").read_text())
    print("fitted:", fit)
    assert abs(fit["open_hole_friction"] - open_hole) < 0.01, fit
    assert abs(fit["cased_hole_friction"] - cased) < 0.01, fit
    # the stated errors cover the truth (3 sigma) and are not vacuous
    for key, truth in [("open_hole", open_hole), ("cased_hole", cased)]:
        error = fit[f"{key}_standard_error"]
        assert 0 < error < 0.01 and abs(fit[f"{key}_friction"] - truth) < 3 * error, fit
