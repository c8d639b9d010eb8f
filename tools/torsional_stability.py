"""Linear torsional stability of a scenario's string under each top-drive control (docs/MODEL.md
§2.7): the drill string lumped exactly as fmu-drillstring lumps it (cell-centred segments, the
links' per-length dampers, the mud's rotational damping), the top drive at the quill (its
inertia, the rotor damping, the drive's speed loop for the control mode, the motor's torque lag)
and at the bottom node the bit's torque-speed slope ∂TOB/∂φ̇ at the WOB held (fmu-bitrock's law,
eq 3.27-3.34: on the stick-slip period the WOB cannot follow the speed, its time constant
1/(k_axial C1 √φ̇) being tens of seconds). The eigenvalues of the linearised system give the
damping ratio of each torsional mode; a negative one grows into stick-slip. Strings with the
per-length damping of the thesis (`torsional_damping`) only.

    .venv/bin/python tools/torsional_stability.py scenarios/vertical-stick-slip.toml \
        [--wob 100e3] [--speed 6.28] [--set soft_torque_gain=145 ...]

Without --set, the gains are the export's tuning (drillsim/src/configs.rs, control.rs
`Tuning::gains`); --set takes the topdrive FMU parameter names.
"""

import argparse
import math
import tomllib

import numpy as np

# The drive's speed-loop defaults, motor side (fmu-topdrive/src/supply.rs VfdParams).
SPEED_GAIN = 220.0
SPEED_INTEGRAL_TIME = 0.25


def bit_slope(bit, wob, speed):
    """∂TOB/∂φ̇ [N·m·s/rad] at the WOB held, by central difference of the law's torque."""
    r = bit["radius"]

    def torque(w):
        mu = bit["friction_mu0"] * (math.tanh(w) + bit["friction_alpha"] * w / (
            1 + bit["friction_beta"] * abs(w) ** (2 * bit["friction_gamma"])) + bit["friction_nu"] * w)
        rop = bit["rop_c1"] * wob * math.sqrt(w) + bit["rop_c2"]
        cutting = 0.0
        if wob > bit["cutting_threshold_wob"] and rop > 0:
            depth = min(2 * math.pi * rop / w, r)
            cutting = wob * r * bit["cutting_xi"] * math.sqrt(depth / r)
        return wob * r * mu + cutting

    h = 1e-4 * speed
    return (torque(speed + h) - torque(speed - h)) / (2 * h), torque(speed)


def string_model(sc):
    """Node inertias, the links' (stiffness, damping) top down (link 0: quill to node 0), and
    each node's damping to the hole, as fmu-drillstring/src/section.rs builds them."""
    g = sc["string"]["material"]["shear_modulus"]
    rho = sc["string"]["material"]["density"]
    fluid_mu = sc["fluid"]["viscosity"]
    r_w = sc["well"]["hole_radius"]
    inertia, halves, ground = [], [], []
    for s in sc["string"]["section"]:
        dx = s["length"] / s["segments"]
        jp = math.pi / 32 * (s["od"] ** 4 - s["id"] ** 4)
        r_o = s["od"] / 2
        for _ in range(s["segments"]):
            inertia.append(rho * jp * dx)
            halves.append((0.5 * dx / (g * jp), s["torsional_damping"] * dx))
            ground.append(2 * math.pi * fluid_mu * r_o ** 3 / (r_w - r_o) * dx)
    links = [(1 / halves[0][0], halves[0][1])]
    for up, down in zip(halves, halves[1:]):
        links.append((1 / (up[0] + down[0]), 0.5 * (up[1] + down[1])))
    return np.array(inertia), links, np.array(ground)


def top_drive(sc):
    td = sc["rig"]["top_drive"]
    ratio = 188.4 / td["speed_setpoint"]
    inertia = td["rotor_inertia"] * ratio ** 2
    lm, ll_s, ll_r, r_r = (td["magnetizing_inductance"], td["stator_leakage_inductance"],
                           td["rotor_leakage_inductance"], td["rotor_resistance"])
    l_s, l_r = lm + ll_s, lm + ll_r
    # The motor's torque lag: with the slip set by the drive the torque follows through the
    # rotor's transient inductance, σ L_r/R_r (σ = 1 − L_m²/(L_s L_r)); 34 ms for the 500 hp motor.
    lag = (1 - lm * lm / (l_s * l_r)) * l_r / r_r
    return dict(ratio=ratio, inertia=inertia, damping=td["rotor_damping"] * ratio ** 2, lag=lag)


def tuning(sc):
    """The export's tuning inputs (drillsim/src/configs.rs `control_tuning`): Z of the top
    section and ω_s, the first root of the string and BHA's wave transfer matrices clamped at
    the top, free at the bit (control.rs `lowest_mode`)."""
    g = sc["string"]["material"]["shear_modulus"]
    rho = sc["string"]["material"]["density"]
    c = math.sqrt(g / rho)
    sections = [(s["length"], s["od"], s["id"]) for s in sc["string"]["section"]]
    sections += [(b["length"], b["od"], b["id"]) for b in sc["bha"]["component"]]

    def impedance(od, i_d):
        return math.pi / 32 * (od ** 4 - i_d ** 4) * math.sqrt(g * rho)

    def residual(w):
        theta, torque = 0.0, 1.0
        for length, od, i_d in sections:
            z, k = impedance(od, i_d), w * length / c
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
    top = sc["string"]["section"][0]
    return impedance(top["od"], top["id"]), 0.5 * (lo + hi)


def system(sc, gains, mode, slope):
    """The state matrix A of dx/dt = A x, x = (θ nodes, ω nodes, θ_q, ω_q, integrator, motor
    torque, torque filter states), all quill side."""
    inertia, links, ground = string_model(sc)
    td = top_drive(sc)
    n = len(inertia)
    # State indices.
    th, om = np.arange(n), n + np.arange(n)
    tq, wq, xi, tm = 2 * n, 2 * n + 1, 2 * n + 2, 2 * n + 3
    nx = 2 * n + 4 + 2
    mean, band = 2 * n + 4, 2 * n + 5  # T̄ and z_torque's low-passed T − T̄
    a = np.zeros((nx, nx))
    a[th, om] = 1.0
    a[tq, wq] = 1.0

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
        below = tau[i + 1] if i + 1 < n else np.eye(nx)[om[i]] * slope
        a[om[i]] = (tau[i] - below) / inertia[i]
        a[om[i], om[i]] -= ground[i] / inertia[i]
    j_td = td["inertia"]
    a[wq] = -tau[0] / j_td
    a[wq, tm] += 1.0 / j_td
    a[wq, wq] -= td["damping"] / j_td

    # The speed loop's torque demand d = Kp e + x_I + ff, e = Ω_ref − Ω_q; dx_I/dt = Ki e.
    stiff_kp = SPEED_GAIN * td["ratio"] ** 2
    stiff_ki = stiff_kp / SPEED_INTEGRAL_TIME
    error = np.zeros(nx)
    error[wq] = -1.0
    feedforward = np.zeros(nx)
    if mode == "stiff":
        kp, ki = stiff_kp, stiff_ki
    elif mode == "soft_torque":
        kept = min(gains["soft_torque_inertia"] / j_td, 1.0)
        kp = gains["soft_torque_gain"] / kept
        ki = gains["soft_torque_integral_gain"] / kept
        feedforward = -(1 - kept) / kept * tau[0]
        # The mean torque T̄ (first-order low-pass) fed forward: J_a dΩ/dt = PI − (T − T̄).
        a[mean] = (tau[0] - np.eye(nx)[mean]) / gains["torque_filter_time"]
        feedforward = feedforward + np.eye(nx)[mean] / kept
    elif mode == "z_torque":
        kp, ki = stiff_kp, stiff_ki
        # Ω_ref = −L(T − T̄)/Z_z, T̄ the first-order low-pass (τ) of T, L that of τ_b.
        z, t_f = gains["z_torque_impedance"], gains["torque_filter_time"]
        a[mean] = (tau[0] - np.eye(nx)[mean]) / t_f
        fluctuation = tau[0] - np.eye(nx)[mean]
        t_b = gains["z_torque_lowpass_time"]
        if t_b > 0:
            a[band] = (fluctuation - np.eye(nx)[band]) / t_b
            error = error - np.eye(nx)[band] / z
        else:
            error = error - fluctuation / z
    else:
        raise ValueError(mode)
    a[xi] = ki * error
    demand = kp * error + feedforward
    demand[xi] += 1.0
    a[tm] = (demand - np.eye(nx)[tm]) / td["lag"]
    return a


def modes(a, below=30.0):
    """(frequency [rad/s], damping ratio) of the oscillatory eigenvalues under `below`, lowest
    first, and the largest real part of any eigenvalue."""
    lam = np.linalg.eigvals(a)
    osc = sorted((abs(l.imag), -l.real / abs(l)) for l in lam if 1e-6 < l.imag < below)
    return osc, max(l.real for l in lam if abs(l) > 1e-9)


def default_gains(z, w_s):
    """The export's tuning, as control.rs `Tuning::gains` writes it."""
    inertia = 4 * z / w_s
    return dict(soft_torque_gain=3 * z, soft_torque_integral_gain=inertia * (w_s / 2) ** 2,
                soft_torque_inertia=inertia, z_torque_impedance=3 * z,
                torque_filter_time=3.5 / w_s, z_torque_lowpass_time=1.4 / w_s)


def load(path):
    with open(path, "rb") as f:
        sc = tomllib.load(f)
    b = sc["bit_rock"]
    bit = {k: b[k] for k in ("friction_mu0", "friction_alpha", "friction_beta", "friction_gamma",
                             "friction_nu", "cutting_xi", "rop_c1", "rop_c2", "cutting_threshold_wob")}
    bit["radius"] = sc["bha"]["component"][0]["od"] / 2
    return sc, bit


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario")
    ap.add_argument("--wob", type=float)
    ap.add_argument("--speed", type=float)
    ap.add_argument("--mode", action="append", choices=["stiff", "soft_torque", "z_torque"])
    ap.add_argument("--set", action="append", default=[], help="gain=value (topdrive parameter names)")
    args = ap.parse_args()
    sc, bit = load(args.scenario)
    wob = args.wob or sc["rig"]["hoist"]["wob_setpoint"]
    # The operating speed (the bit's slope); the gear ratio stays the scenario's, as in a sweep
    # over topdrive.speed_setpoint.
    speed = args.speed or sc["rig"]["top_drive"]["speed_setpoint"]
    slope, tob = bit_slope(bit, wob, speed)
    z, w_s = tuning(sc)
    gains = default_gains(z, w_s)
    for s in args.set:
        k, v = s.split("=")
        gains[k] = float(v)
    print(f"Z {z:.2f} N·m·s/rad, ω_s {w_s:.3f} rad/s, top-drive J {top_drive(sc)['inertia']:.0f} kg·m², "
          f"bit at {wob / 1e3:.0f} kN, {speed} rad/s: TOB {tob:.0f} N·m, slope {slope:.1f} N·m·s/rad")
    print(" ".join(f"{k} {v:.4g}" for k, v in gains.items()))
    for mode in args.mode or ["stiff", "soft_torque", "z_torque"]:
        for label, s in (("with the bit", slope), ("bit slope 0", 0.0)):
            osc, growth = modes(system(sc, gains, mode, s))
            text = ", ".join(f"{w:.2f} rad/s ζ {zeta:+.3f}" for w, zeta in osc[:3])
            print(f"{mode:12s} {label}: {text}; largest Re λ {growth:+.3f} 1/s")


if __name__ == "__main__":
    main()
