"""Linear torsional stability of a scenario's string under each top-drive control (docs/MODEL.md
§2.7): the drill string lumped exactly as fmu-drillstring lumps it (cell-centred segments, the
links' dampers, the mud's rotational damping), the top drive at the quill (its inertia, the
rotor damping, the drive's speed loop for the control mode, the motor's torque lag) and at the
bottom node the bit's torque-speed slope ∂TOB/∂φ̇ at the WOB held (fmu-bitrock's law, eq
3.27-3.34: on the stick-slip period the WOB cannot follow the speed, its time constant
1/(k_axial C1 √φ̇) being tens of seconds).

Two questions, both on the same linear system:
- steady drilling: the eigenvalues give the damping ratio of each torsional mode; a negative one
  grows into stick-slip;
- the start-up: the auto-driller brings the WOB on, W(t) = W*(1 − e^(−t/τ_AD)) (its loop on the
  string's axial stiffness, `autodriller_wob_response_time`), so the bit's torque rises while its
  speed is held, and the string, the top drive and the bit's slope answer that rising torque; the
  forced response gives the bit's lowest speed through the ramp. Below about a third of the
  set-point the bit's slope steepens so fast (the depth of cut grows as φ̇^(−1/2)) that the
  linear answer no longer holds and the bit sticks: the margin is the lowest bit speed over the
  set-point. The same for a step of the speed set-point (`--step-setpoint`).

    .venv/bin/python tools/torsional_stability.py scenarios/vertical-stick-slip.toml \
        [--wob 100e3] [--speed 6.28] [--set soft_torque_gain=145 ...] [--with key.path=value]

Without --set, the gains are the export's tuning (drillsim/src/configs.rs, control.rs
`Tuning::gains`); --set takes the topdrive FMU parameter names. --with changes the scenario as
`drillsim run --with` does, and also takes an array element: `string.sections[1].length=2800`.
"""

import argparse
import math
import re
import tomllib

import numpy as np

# The drive's speed-loop defaults, motor side (fmu-topdrive/src/supply.rs VfdParams).
SPEED_GAIN = 220.0
SPEED_INTEGRAL_TIME = 0.25
# The unit defaults a scenario may leave out (fmu-topdrive motor.rs and hoist.rs, fmu-bitrock
# bit_rock.rs, fmu-drillstring config.rs): the thesis's rig, bit and steel.
MOTOR = dict(rotor_resistance=0.187, stator_leakage_inductance=0.0032, rotor_leakage_inductance=0.0032,
             magnetizing_inductance=0.14329, inertia=11.06, damping=0.05)
AUTODRILLER = dict(wob_response_time=6.7)
BIT = dict(friction_mu0=0.06, friction_alpha=2.0, friction_beta=1.0, friction_gamma=1.0, friction_nu=0.01,
           cutting_xi=1.0, rop_c1=1.35e-8, rop_c2=-1.9e-4, cutting_threshold_wob=10e3)
STEEL = dict(shear_modulus=8e10, density=7860.0)
# The bit's slope beyond which the linear start-up answer is not trusted: below a third of the
# set-point the slope is more than 1.3 times its value at the set-point (∝ φ̇^(−1/4) cutting
# torque) and grows without bound as the bit stops.
STICK_MARGIN = 1 / 3


def with_overrides(doc, overrides):
    """`key.path=value` changes, as drillsim's --with, plus `name[i]` for an array's element."""
    for o in overrides:
        path, value = o.split("=", 1)
        try:
            value = tomllib.loads(f"v = {value.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = value.strip()
        node = doc
        keys = path.strip().split(".")
        for k in keys[:-1]:
            m = re.fullmatch(r"(\w+)\[(\d+)\]", k)
            node = node[m[1]][int(m[2])] if m else node.setdefault(k, {})
        node[keys[-1]] = value
    return doc


def load(path, overrides=()):
    """The scenario (the layout of scenarios/*.toml) as the tool needs it, the units' defaults
    where it leaves a key out."""
    with open(path, "rb") as f:
        sc = with_overrides(tomllib.load(f), overrides)
    td = sc.get("top_drive", {})
    vfd = td.get("vfd", {})
    sections = []
    for s in sc["string"]["sections"]:
        material = {**STEEL, **s.get("material", {})}
        damping = s.get("damping", {"per_length": {"torsional": 0.0}})
        sections.append(dict(length=s["length"], od=s["outer_diameter"], id=s["inner_diameter"],
                             segments=s["segments"], g=material["shear_modulus"], rho=material["density"],
                             damping=damping))
    bha = [(b["length"], b["outer_diameter"], b["inner_diameter"]) for b in sc["bha"]["components"]]
    bit = {**BIT, **{k: v for k, v in sc.get("bit_rock", {}).items() if k in BIT}}
    bit["radius"] = sc["bit_rock"].get("bit_radius", bha[0][1] / 2)
    op = sc["operation"]
    return dict(sections=sections, bha=bha, bit=bit, motor={**MOTOR, **td.get("motor", {})},
                speed_gain=vfd.get("speed_gain", SPEED_GAIN),
                speed_integral_time=vfd.get("speed_integral_time", SPEED_INTEGRAL_TIME),
                autodriller={**AUTODRILLER, **td.get("autodriller", {})},
                speed=op["speed_setpoint"], wob=op["wob_setpoint"],
                viscosity=sc["fluid"]["viscosity"], hole_radius=sc["well"]["hole_radius"])


def bit_torque(bit, wob, speed):
    """TOB [N·m] of fmu-bitrock's law at a WOB and bit speed."""
    r = bit["radius"]
    w = speed
    mu = bit["friction_mu0"] * (math.tanh(w) + bit["friction_alpha"] * w / (
        1 + bit["friction_beta"] * abs(w) ** (2 * bit["friction_gamma"])) + bit["friction_nu"] * w)
    rop = bit["rop_c1"] * wob * math.sqrt(w) + bit["rop_c2"]
    cutting = 0.0
    if wob > bit["cutting_threshold_wob"] and rop > 0:
        depth = min(2 * math.pi * rop / w, r)
        cutting = wob * r * bit["cutting_xi"] * math.sqrt(depth / r)
    return wob * r * mu + cutting


def bit_slope(bit, wob, speed):
    """∂TOB/∂φ̇ [N·m·s/rad] at the WOB held, by central difference of the law's torque."""
    h = 1e-4 * speed
    return (bit_torque(bit, wob, speed + h) - bit_torque(bit, wob, speed - h)) / (2 * h), bit_torque(bit, wob, speed)


def string_model(case):
    """Node inertias, the links' (stiffness, damping) top down (link 0: quill to node 0), and
    each node's damping to the hole, as fmu-drillstring/src/section.rs builds them."""
    inertia, halves, ground = [], [], []
    for s in case["sections"]:
        dx = s["length"] / s["segments"]
        jp = math.pi / 32 * (s["od"] ** 4 - s["id"] ** 4)
        r_o = s["od"] / 2
        for _ in range(s["segments"]):
            inertia.append(s["rho"] * jp * dx)
            halves.append((0.5 * dx / (s["g"] * jp), s["damping"], dx))
            ground.append(2 * math.pi * case["viscosity"] * r_o ** 3 / (case["hole_radius"] - r_o) * dx)

    def link(hs):
        # The per-length dampers R = r·Δx of the segments a link spans are averaged; Kelvin–Voigt
        # scales the link's own stiffness (section.rs `link`).
        k = 1 / sum(h[0] for h in hs)
        c = 0.0
        for _, damping, dx in hs:
            if "per_length" in damping:
                c += damping["per_length"]["torsional"] * dx / len(hs)
            else:
                c += damping["kelvin_voigt"]["retardation_time"] * k / len(hs)
        return k, c

    links = [link(halves[:1])] + [link([up, down]) for up, down in zip(halves, halves[1:])]
    return np.array(inertia), links, np.array(ground)


def top_drive(case):
    m = case["motor"]
    ratio = 188.4 / case["speed"]
    lm, ll_s, ll_r, r_r = (m["magnetizing_inductance"], m["stator_leakage_inductance"],
                           m["rotor_leakage_inductance"], m["rotor_resistance"])
    l_s, l_r = lm + ll_s, lm + ll_r
    # The motor's torque lag: with the slip set by the drive the torque follows through the
    # rotor's transient inductance, σ L_r/R_r (σ = 1 − L_m²/(L_s L_r)); 34 ms for the 500 hp motor.
    lag = (1 - lm * lm / (l_s * l_r)) * l_r / r_r
    return dict(ratio=ratio, inertia=m["inertia"] * ratio ** 2, damping=m["damping"] * ratio ** 2, lag=lag)


def tuning(case):
    """The export's tuning inputs (drillsim/src/configs.rs `control_tuning`): Z of the top
    section, ω_s, the first root of the string and BHA's wave transfer matrices clamped at the
    top, free at the bit (control.rs `lowest_mode`), all in the top section's steel, and the
    string's torsional stiffness Σ(L/GJ_p)⁻¹."""
    top = case["sections"][0]
    g, rho = top["g"], top["rho"]
    c = math.sqrt(g / rho)
    sections = [(s["length"], s["od"], s["id"]) for s in case["sections"]] + case["bha"]

    def polar(od, i_d):
        return math.pi / 32 * (od ** 4 - i_d ** 4)

    def residual(w):
        theta, torque = 0.0, 1.0
        for length, od, i_d in sections:
            z, k = polar(od, i_d) * math.sqrt(g * rho), w * length / c
            theta, torque = (math.cos(k) * theta + math.sin(k) / (z * w) * torque,
                             -z * w * math.sin(k) * theta + math.cos(k) * torque)
        return torque

    lo = 1e-3
    while residual(lo) * residual(lo * 1.001) > 0:
        lo *= 1.001
    hi = lo * 1.001
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if residual(mid) * residual(lo) > 0 else (lo, mid)
    stiffness = 1 / sum(length / (g * polar(od, i_d)) for length, od, i_d in sections)
    return polar(top["od"], top["id"]) * math.sqrt(g * rho), 0.5 * (lo + hi), stiffness


def system(case, gains, mode, slope):
    """The state matrix A of dx/dt = A x + B u, x = (θ nodes, ω nodes, θ_q, ω_q, integrator,
    motor torque, torque filter states), all quill side, and B's columns for u = (a torque on
    the bit, the speed set-point)."""
    inertia, links, ground = string_model(case)
    td = top_drive(case)
    n = len(inertia)
    # State indices.
    th, om = np.arange(n), n + np.arange(n)
    tq, wq, xi, tm = 2 * n, 2 * n + 1, 2 * n + 2, 2 * n + 3
    mean, band = 2 * n + 4, 2 * n + 5  # T̄ and z_torque's low-passed T − T̄
    nx = 2 * n + 6
    a = np.zeros((nx, nx))
    b = np.zeros((nx, 2))
    a[th, om] = 1.0
    a[tq, wq] = 1.0
    unit = np.eye(nx)

    def link_torque(j):
        """Row vector of τ_j = k (θ_up − θ_down) + c (ω_up − ω_down) in the state."""
        row = np.zeros(nx)
        k, c = links[j]
        up_th, up_om = (tq, wq) if j == 0 else (th[j - 1], om[j - 1])
        row[up_th] += k
        row[th[j]] -= k
        row[up_om] += c
        row[om[j]] -= c
        return row

    tau = [link_torque(j) for j in range(n)]
    for i in range(n):
        below = tau[i + 1] if i + 1 < n else unit[om[i]] * slope
        a[om[i]] = (tau[i] - below) / inertia[i]
        a[om[i], om[i]] -= ground[i] / inertia[i]
    b[om[n - 1], 0] = -1.0 / inertia[n - 1]
    j_td = td["inertia"]
    a[wq] = -tau[0] / j_td
    a[wq, tm] += 1.0 / j_td
    a[wq, wq] -= td["damping"] / j_td

    # The mean torque T̄, a first-order low-pass of τ; the fluctuation T − T̄ is what the
    # mitigating modes act on.
    fluctuation = tau[0] - unit[mean]
    a[mean] = fluctuation / gains["torque_filter_time"]

    # The speed loop's torque demand d = Kp e + x_I + ff, e = Ω_ref − Ω_q; dx_I/dt = Ki e.
    stiff_kp = case["speed_gain"] * td["ratio"] ** 2
    stiff_ki = stiff_kp / case["speed_integral_time"]
    error = np.zeros(nx)
    error[wq] = -1.0
    setpoint = 1.0  # ∂e/∂Ω*
    feedforward = np.zeros(nx)
    if mode == "stiff":
        kp, ki = stiff_kp, stiff_ki
    elif mode == "soft_torque":
        kept = min(gains["soft_torque_inertia"] / j_td, 1.0)
        kp = gains["soft_torque_gain"] / kept
        ki = gains["soft_torque_integral_gain"] / kept
        # The mean torque fed forward and the rest compensated: J_a dΩ/dt = PI − (T − T̄).
        feedforward = -(1 - kept) / kept * tau[0] + unit[mean] / kept
    elif mode == "z_torque":
        kp, ki = stiff_kp, stiff_ki
        # Ω_ref = Ω* − L(T − T̄)/Z_z, L the first-order low-pass of τ_b.
        z = gains["z_torque_impedance"]
        t_b = gains["z_torque_lowpass_time"]
        if t_b > 0:
            a[band] = (fluctuation - unit[band]) / t_b
            error = error - unit[band] / z
        else:
            error = error - fluctuation / z
    else:
        raise ValueError(mode)
    a[xi] = ki * error
    b[xi, 1] = ki * setpoint
    demand = kp * error + feedforward
    demand[xi] += 1.0
    a[tm] = (demand - unit[tm]) / td["lag"]
    b[tm, 1] = kp * setpoint / td["lag"]
    # Outputs: the bit's and the quill's speed.
    return a, b, dict(bit=om[n - 1], quill=wq)


def modes(a, below=30.0):
    """(frequency [rad/s], damping ratio) of the oscillatory eigenvalues under `below`, lowest
    first, and the largest real part of any eigenvalue."""
    lam = np.linalg.eigvals(a)
    osc = sorted((abs(l.imag), -l.real / abs(l)) for l in lam if 1e-6 < l.imag < below)
    return osc, max(l.real for l in lam if abs(l) > 1e-9)


def expm(m):
    """e^m by scaling and squaring of its Taylor series (numpy has no expm)."""
    norm = np.abs(m).sum(axis=1).max()
    k = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0 else 0
    m = m / 2 ** k
    term, out = np.eye(len(m)), np.eye(len(m))
    for i in range(1, 20):
        term = term @ m / i
        out = out + term
    for _ in range(k):
        out = out @ out
    return out


def forced(a, b, u, dt):
    """The linear response x(t) to inputs u(t) (rows at step dt), held over each step (zero-order
    hold), from x = 0."""
    n = len(a)
    aug = np.zeros((n + b.shape[1], n + b.shape[1]))
    aug[:n, :n], aug[:n, n:] = a * dt, b * dt
    e = expm(aug)
    phi, gamma = e[:n, :n], e[:n, n:]
    x, out = np.zeros(n), []
    for row in u:
        out.append(x)
        x = phi @ x + gamma @ row
    return np.array(out)


def wob_ramp(case, wob, speed, stop=None, dt=0.01):
    """The WOB ramp's torque at the bit with its speed held, T(W(t), Ω) − T(W*, Ω), W(t) the
    auto-driller's first-order approach W*(1 − e^(−t/τ_AD)), as the input of the linear system
    linearised at the end (W*, Ω): how far the string, top drive and bit let the bit's speed
    fall while the torque comes on."""
    t_ad = case["autodriller"]["wob_response_time"]
    t = np.arange(0.0, stop or 3 * t_ad, dt)
    w = wob * (1 - np.exp(-t / t_ad))
    final = bit_torque(case["bit"], wob, speed)
    return t, np.array([bit_torque(case["bit"], x, speed) for x in w]) - final


def startup(case, gains, mode, wob, speed, dt=0.01):
    """The lowest bit and quill speeds [rad/s] through the WOB ramp (and the time of the bit's
    lowest), the system linearised at (W*, Ω) with the bit's slope there. The system starts in
    steady drilling at the speed set-point with the torque of the full WOB already carried, less
    the torque the ramp has yet to bring: x = 0 is the end state, the input the missing torque."""
    slope, _ = bit_slope(case["bit"], wob, speed)
    a, b, out = system(case, gains, mode, slope)
    t, torque = wob_ramp(case, wob, speed, dt=dt)
    # From steady drilling with the torque ΔT(0) less (every speed at the set-point, the string
    # twisted less: an equilibrium, whose speeds the linear system leaves at 0), the response to
    # the torque the ramp brings on, ΔT(t) − ΔT(0).
    u = np.column_stack([torque - torque[0], np.zeros_like(torque)])
    x = forced(a, b, u, dt)
    bit, quill = speed + x[:, out["bit"]], speed + x[:, out["quill"]]
    k = int(np.argmin(bit))
    return dict(bit=bit[k], at=t[k], quill=quill.min(), slope=slope)


def setpoint_step(case, gains, mode, wob, speed, step, dt=0.01, stop=40.0):
    """The lowest bit speed [rad/s] after the speed set-point steps from Ω − step to Ω with the
    WOB held, linearised at (W, Ω)."""
    slope, _ = bit_slope(case["bit"], wob, speed)
    a, b, out = system(case, gains, mode, slope)
    n = int(stop / dt)
    # From the equilibrium at Ω − step (every speed there, the set-point's deviation −step), the
    # response to the step.
    u = np.zeros((n, 2))
    u[:, 1] = step
    x = forced(a, b, u, dt)
    bit = speed - step + x[:, out["bit"]]
    return bit.min()


def default_gains(z, w_s):
    """The export's tuning, as control.rs `Tuning::gains` writes it."""
    inertia = 4 * z / w_s
    return dict(soft_torque_gain=3 * z, soft_torque_integral_gain=inertia * (w_s / 2) ** 2,
                soft_torque_inertia=inertia, z_torque_impedance=3 * z,
                torque_filter_time=3.5 / w_s, z_torque_lowpass_time=1.4 / w_s)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario")
    ap.add_argument("--wob", type=float)
    ap.add_argument("--speed", type=float)
    ap.add_argument("--mode", action="append", choices=["stiff", "soft_torque", "z_torque"])
    ap.add_argument("--set", action="append", default=[], help="gain=value (topdrive parameter names)")
    ap.add_argument("--with", dest="withs", action="append", default=[],
                    help="key.path=value: change the scenario as drillsim run --with does (also name[i])")
    ap.add_argument("--step-setpoint", type=float, default=0.0,
                    help="also the lowest bit speed after the speed set-point steps up by this much [rad/s]")
    args = ap.parse_args()
    case = load(args.scenario, args.withs)
    wob = args.wob or case["wob"]
    # The operating speed (the bit's slope); the gear ratio stays the scenario's, as in a sweep
    # over topdrive.speed_setpoint.
    speed = args.speed or case["speed"]
    slope, tob = bit_slope(case["bit"], wob, speed)
    z, w_s, k = tuning(case)
    gains = default_gains(z, w_s)
    for s in args.set:
        key, v = s.split("=")
        gains[key] = float(v)
    print(f"Z {z:.2f} N·m·s/rad, ω_s {w_s:.3f} rad/s, string {k:.0f} N·m/rad, top-drive J "
          f"{top_drive(case)['inertia']:.0f} kg·m², bit at {wob / 1e3:.0f} kN, {speed} rad/s: "
          f"TOB {tob:.0f} N·m, slope {slope:.1f} N·m·s/rad")
    print(" ".join(f"{key} {v:.4g}" for key, v in gains.items()))
    for mode in args.mode or ["stiff", "soft_torque", "z_torque"]:
        unstable = False
        for label, s in (("with the bit", slope), ("bit slope 0", 0.0)):
            osc, growth = modes(system(case, gains, mode, s)[0])
            unstable |= label == "with the bit" and growth > 0
            text = ", ".join(f"{w:.2f} rad/s ζ {zeta:+.3f}" for w, zeta in osc[:3])
            print(f"{mode:12s} {label}: {text}; largest Re λ {growth:+.3f} 1/s")
        r = startup(case, gains, mode, wob, speed)
        # An unstable steady state sticks sooner or later whatever the ramp does.
        verdict = ("steady drilling grows into stick-slip" if unstable
                   else "turns" if r["bit"] > STICK_MARGIN * speed else "sticks")
        print(f"{mode:12s} WOB ramp (τ_AD {case['autodriller']['wob_response_time']} s): bit down to "
              f"{r['bit']:.2f} rad/s at {r['at']:.1f} s, quill to {r['quill']:.2f}: {verdict}")
        if args.step_setpoint:
            low = setpoint_step(case, gains, mode, wob, speed, args.step_setpoint)
            print(f"{mode:12s} set-point step +{args.step_setpoint} rad/s: bit down to {low:.2f} rad/s")


if __name__ == "__main__":
    main()
