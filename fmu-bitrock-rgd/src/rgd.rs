//! The Richard–Germay–Detournay drag-bit law with the regenerative depth of cut: T. Richard,
//! C. Germay, E. Detournay, "A simplified model to explore the root cause of stick–slip
//! vibrations in drilling systems with drag bits", J. Sound Vib. 305 (2007) 432–456 (RGD);
//! C. Germay, V. Denoël, E. Detournay, "Multiple mode analysis of the self-excited vibrations
//! of rotary drilling systems", J. Sound Vib. 325 (2009) 362–381. The cutting/friction split is
//! Detournay & Defourny's (Int. J. Rock Mech. Min. Sci. 29, 1992).
//!
//! # The law (rigid, as in RGD)
//!
//! A bit of radius a with n identical blades; d = n·d_n the total depth of cut per revolution.
//! - Cutting (RGD, after Detournay & Defourny): W_c = ζ ε a d, T_c = ½ ε a² d.
//! - Wear-flat friction: W_f = σ a ℓ while the bit advances, anything in [0, σ a ℓ] while it
//!   stalls axially, 0 while it lifts off; T_f = ½ μ γ a W_f.
//! - W = W_c + W_f, T = (T_c + T_f) while the bit turns forward, anywhere in [−T_f, T_c + T_f]
//!   while it does not turn (stick).
//! - Regenerative depth of cut per blade d_n(t) = u(t) − u(t − t_n), with t_n the time the bit
//!   took to turn the last 2π/n ([`crate::surface`]: the history, backwards turning, the cap).
//! - Contact is lost when d_n ≤ 0 (bit bounce): W = T = 0.
//!
//! # Regularisation (this unit's, for co-simulation)
//!
//! The other units own the masses and send the bit's motion; this unit owns the contact and
//! must answer with a force, which a set-valued law cannot give. Each set-valued part becomes
//! an elastic–perfectly-plastic element: a spring–damper (the rock and bit compliance, k =
//! `contact_stiffness`, c = `contact_damping`) in series with a rigid–plastic slider.
//! - Axial: the slider is z, the depth to which the bit has cut (the plastic position of the
//!   bit in the rock). The force is W = k (u − z) + c (u̇ − ż) and the slider moves only at
//!   the law's bounds: it advances (ż > 0) at W = W_c + σ a ℓ, follows the bit up (ż < 0) at
//!   W = W_c, and cannot rise above the surface ahead, z ≥ u(t − t_n): then d_n = 0 and the
//!   spring unloads to W = 0 (bit bounce). The depth of cut uses the slider, d_n = z(t) −
//!   z(t − t_n), so in steady drilling it is exactly v·t_n.
//! - Torsional: the slider is ψ, the angle the cutters have advanced through the rock, on a
//!   torsional spring–damper k_θ = k (a/2)², c_θ = c (a/2)² (the tangential contact taken as
//!   stiff as the normal one, acting at the mean radius a/2 at which T_c = ½ a (ε a d) puts
//!   the tangential cutting force). It advances at T = T_c + T_f and turns back at T = −T_f:
//!   the cutters do not cut backwards, only the wear flats rub.
//!
//! Convergence to the rigid law: the elastic parts are u − z ≤ (W_c + σaℓ)/k and φ − ψ ≤
//! T/k_θ (with the defaults 86 µm and 2.5 mrad at 100 kN and the 8.3 kN·m that go with it;
//! σaℓ/k = 6.7 µm), and the damper's time constant is c/k = 0.13 ms. As k → ∞ with c/k → 0, z → u and ψ → φ, the slider conditions
//! become exactly the set-valued relations above (force at the upper bound when moving
//! forward, at the lower bound when moving back, in between when at rest), and the steady
//! state is the same at every k (see the tests).
//!
//! The element is integrated by backward Euler with a return mapping (linear in z, so solved
//! in closed form), unconditionally stable; the communication step is cut into internal steps
//! of at most [`MAX_INTERNAL_STEP`].

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::surface::{Surface, MAX_ANGLE};

/// Model constants; every one is an FMU parameter. Defaults: the reference case of the RGD
/// line of papers as used by Germay et al. (2009) and Besselink et al. (J. Comput. Nonlinear
/// Dyn. 6, 2011) after RGD (2007): an 8½-in (a = 0.108 m) four-bladed bit, ε = σ = 60 MPa,
/// ζ = 0.6, ℓ = 1.2 mm, μ = 0.6, γ = 1. These are quoted from memory of those papers, not
/// checked against them here: verify before relying on them. Contact stiffness and damping
/// are the other bit–rock unit's rock (thesis Appx C).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RgdParams {
    /// a [m].
    #[serde(deserialize_with = "quantity::de::length")]
    pub bit_radius: f64,
    /// ε [Pa]: energy to cut a unit volume of rock.
    #[serde(deserialize_with = "quantity::de::pressure")]
    pub intrinsic_specific_energy: f64,
    /// ζ [1]: ratio of the axial to the tangential cutting force on a cutter face.
    pub cutter_inclination: f64,
    /// σ [Pa]: contact stress on the wear flats.
    #[serde(deserialize_with = "quantity::de::pressure")]
    pub contact_strength: f64,
    /// ℓ [m]: total wear-flat length.
    #[serde(deserialize_with = "quantity::de::length")]
    pub wear_flat_length: f64,
    /// μ [1]: friction coefficient on the wear flats.
    pub contact_friction: f64,
    /// γ [1]: bit geometry factor (orientation and distribution of the contact forces).
    pub bit_geometry_factor: f64,
    /// n: blades (fixed once initialized: it sizes the surface history).
    pub blades: i32,
    /// k [N/m] of the regularising contact spring.
    pub contact_stiffness: f64,
    /// c [N·s/m] of the regularising contact damper.
    pub contact_damping: f64,
    /// Distance from the bit to the hole bottom at bit_position = 0 [m].
    #[serde(deserialize_with = "quantity::de::length")]
    pub initial_gap: f64,
    /// Measured depth of the hole bottom at the start [m].
    #[serde(deserialize_with = "quantity::de::length")]
    pub initial_hole_depth: f64,
}

impl Default for RgdParams {
    fn default() -> Self {
        RgdParams {
            bit_radius: 0.108,
            intrinsic_specific_energy: 60e6,
            cutter_inclination: 0.6,
            contact_strength: 60e6,
            wear_flat_length: 1.2e-3,
            contact_friction: 0.6,
            bit_geometry_factor: 1.0,
            blades: 4,
            contact_stiffness: 1.16e9,
            contact_damping: 1.5e5,
            initial_gap: 0.0,
            initial_hole_depth: 0.0,
        }
    }
}

type Parameter = fmi2::Parameter<RgdParams>;

/// Physical minima where a value must be positive (as the thesis's bit–rock unit declares
/// them): a 1 cm bit radius, a 1e3 N/m contact spring.
const MIN_BIT_RADIUS: f64 = 0.01;
const MIN_CONTACT_STIFFNESS: f64 = 1e3;
const INF: f64 = f64::INFINITY;
/// Most blades a drag bit has (and the history stays ≥ 2 nodes per blade period below it).
pub const MAX_BLADES: i32 = 64;

#[rustfmt::skip]
pub const PARAMETERS: [Parameter; 12] = [
    Parameter::real("bit_radius", "m", "Bit radius a", (MIN_BIT_RADIUS, INF), |p| &mut p.bit_radius).tunable(),
    Parameter::real("intrinsic_specific_energy", "Pa", "Intrinsic specific energy epsilon: W_c = zeta epsilon a d, T_c = epsilon a^2 d / 2 (RGD 2007)", (0.0, INF), |p| &mut p.intrinsic_specific_energy).tunable(),
    Parameter::real("cutter_inclination", "1", "Cutter inclination zeta, axial/tangential cutting force ratio (RGD 2007)", (0.0, INF), |p| &mut p.cutter_inclination).tunable(),
    Parameter::real("contact_strength", "Pa", "Contact strength sigma: wear-flat force W_f = sigma a l while the bit advances (RGD 2007)", (0.0, INF), |p| &mut p.contact_strength).tunable(),
    Parameter::real("wear_flat_length", "m", "Total wear-flat length l", (0.0, INF), |p| &mut p.wear_flat_length).tunable(),
    Parameter::real("contact_friction", "1", "Wear-flat friction coefficient mu: T_f = mu gamma a W_f / 2 (RGD 2007)", (0.0, INF), |p| &mut p.contact_friction).tunable(),
    Parameter::real("bit_geometry_factor", "1", "Bit geometry factor gamma in T_f = mu gamma a W_f / 2 (RGD 2007)", (0.0, INF), |p| &mut p.bit_geometry_factor).tunable(),
    Parameter::integer("blades", "Number of blades n: depth of cut d = n d_n, delay over 2 pi/n of turn (fixed: sizes the surface history)", (1, MAX_BLADES), |p| &mut p.blades),
    Parameter::real("contact_stiffness", "N/m", "Stiffness k of the contact spring that regularises the set-valued law (torsional: k (a/2)^2)", (MIN_CONTACT_STIFFNESS, INF), |p| &mut p.contact_stiffness).tunable(),
    Parameter::real("contact_damping", "N.s/m", "Damping c of the contact spring (torsional: c (a/2)^2)", (0.0, INF), |p| &mut p.contact_damping).tunable(),
    Parameter::real("initial_gap", "m", "Gap between bit and hole bottom at bit_position = 0 (start off bottom)", (0.0, INF), |p| &mut p.initial_gap),
    Parameter::real("initial_hole_depth", "m", "Measured depth of the hole bottom at the start", (0.0, INF), |p| &mut p.initial_hole_depth),
];

impl RgdParams {
    /// Refuse values outside the physical range, naming the parameter and the value.
    pub fn validate(&self) -> Result<(), String> {
        fmi2::parameter::check(&PARAMETERS, self).map_err(|e| format!("bit-rock (RGD) {e}"))
    }

    /// W_c per unit of d_n: ζ ε a n [N/m] (W_c = ζ ε a d, d = n d_n).
    pub fn cutting_stiffness(&self) -> f64 {
        self.cutter_inclination * self.intrinsic_specific_energy * self.bit_radius * self.blades()
    }

    /// σ a ℓ [N]: the wear flats' force while the bit advances.
    pub fn wear_flat_force(&self) -> f64 {
        self.contact_strength * self.bit_radius * self.wear_flat_length
    }

    fn blades(&self) -> f64 {
        f64::from(self.blades.max(1))
    }

    /// Torsional stiffness and damping of the regularisation, at the mean radius a/2.
    fn torsional(&self) -> (f64, f64) {
        let r2 = 0.25 * self.bit_radius * self.bit_radius;
        (self.contact_stiffness * r2, self.contact_damping * r2)
    }
}

/// The rigid law's steady state at constant ROP v and bit speed ω (both > 0): d = 2π v/ω,
/// W = ζ ε a d + σ a ℓ, T = ½ ε a² d + ½ μ γ a σ a ℓ (RGD). Returns (d, W, T).
pub fn steady_state(p: &RgdParams, velocity: f64, speed: f64) -> (f64, f64, f64) {
    let (a, eps) = (p.bit_radius, p.intrinsic_specific_energy);
    let d = 2.0 * PI * velocity / speed;
    let w_f = p.wear_flat_force();
    let wob = p.cutter_inclination * eps * a * d + w_f;
    let tob = 0.5 * eps * a * a * d + 0.5 * p.contact_friction * p.bit_geometry_factor * a * w_f;
    (d, wob, tob)
}

/// The steady ROP [m/s] at which the rigid law carries `wob` at bit speed `speed`: the inverse
/// of [`steady_state`], 0 below the wear-flat force (the bit only rubs).
pub fn steady_rop(p: &RgdParams, wob: f64, speed: f64) -> f64 {
    let cutting = p.cutter_inclination * p.intrinsic_specific_energy * p.bit_radius;
    if cutting <= 0.0 || speed <= 0.0 {
        return 0.0;
    }
    (wob - p.wear_flat_force()).max(0.0) / cutting * speed / (2.0 * PI)
}

/// The bit's motion as the law sees it (the FMU's inputs): the bit port's.
pub use fmi2::port::BitMotion;

/// Everything the law gives at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RgdForces {
    /// Weight on bit W [N], ≥ 0.
    pub wob: f64,
    /// Torque on bit T [N·m], positive resisting clockwise rotation.
    pub tob: f64,
    /// Cutting part W_c = ζ ε a d [N].
    pub force_cutting: f64,
    /// Wear-flat part W − W_c [N], in [0, σ a ℓ].
    pub force_wear_flat: f64,
    /// T_c = ½ ε a² d [N·m]: what the cutters resist when the bit turns forward.
    pub torque_cutting: f64,
    /// T_f = ½ μ γ a W_f [N·m].
    pub torque_friction: f64,
    /// Depth of cut per revolution d = n d_n [m].
    pub depth_of_cut: f64,
    /// Rate of penetration d ω/(2π) [m/s], ≥ 0.
    pub rop: f64,
    /// t_n [s]: how long ago the surface ahead of the blades was cut.
    pub cut_delay: f64,
    /// Mechanical specific energy W/A + ω T/(A ROP) [Pa]; 0 while the bit does not drill.
    pub mse: f64,
    pub on_bottom: bool,
}

/// Largest internal step [s]: the co-simulation step. The return mapping is stable at any
/// step; this keeps the surface record and the slider bounds (taken at the start of each
/// internal step) within one co-simulation step of the motion.
pub const MAX_INTERNAL_STEP: f64 = 1e-4;

/// The bit–rock unit: parameters, inputs, the contact state (the sliders z, ψ and the
/// surface history), the drilled depth and the outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BitRockRgd {
    pub params: RgdParams,
    pub motion: BitMotion,
    /// z [m]: the depth to which the bit has cut (axial slider), bit-position coordinates.
    pub cut_depth: f64,
    /// ψ [rad]: the angle the cutters have advanced through the rock (torsional slider).
    pub cut_angle: f64,
    pub surface: Surface,
    /// Unit time since initialization [s].
    pub time: f64,
    /// Mean depth drilled since the start, ∫ ROP dt [m].
    pub drilled: f64,
    pub forces: RgdForces,
    /// Measured depth of the hole bottom [m].
    pub hole_depth: f64,
    /// `initialize` has run (the importer left initialization mode).
    pub initialized: bool,
}

/// The contact's answer to a motion: forces and the bounds the sliders moved against.
struct Contact {
    forces: RgdForces,
    /// Surface ahead of the blades [m].
    ahead: f64,
}

impl BitRockRgd {
    pub fn new(params: RgdParams) -> Result<Self, String> {
        params.validate()?;
        let surface = Surface::flat(params.blades as u32, 0.0, params.initial_gap, 0.0);
        let mut unit = BitRockRgd {
            cut_depth: params.initial_gap,
            hole_depth: params.initial_hole_depth,
            params,
            motion: BitMotion::default(),
            cut_angle: 0.0,
            surface,
            time: 0.0,
            drilled: 0.0,
            forces: RgdForces::default(),
            initialized: false,
        };
        unit.update_outputs();
        Ok(unit)
    }

    /// Start again from a flat bottom at `initial_gap` below the bit's start, with the bit at
    /// its current angle (what the importer set before leaving initialization). Sizes the
    /// surface history from `blades`: the only allocation after `new`.
    pub fn initialize(&mut self) -> Result<(), String> {
        self.params.validate()?;
        if self.motion.angle.is_nan() || self.motion.angle.abs() >= MAX_ANGLE {
            return Err(format!(
                "bit_angle = {} at the start: beyond ±{MAX_ANGLE:e} rad, which the surface history cannot index",
                self.motion.angle
            ));
        }
        self.cut_angle = self.motion.angle;
        self.cut_depth = self.params.initial_gap;
        self.surface = Surface::flat(
            self.params.blades as u32,
            self.cut_angle,
            self.params.initial_gap,
            0.0,
        );
        self.time = 0.0;
        self.drilled = 0.0;
        self.initialized = true;
        self.update_outputs();
        Ok(())
    }

    /// Before initialization ends the cutters follow the bit's angle (the bottom is still flat,
    /// so the surface ahead is the same at every angle): an importer iterating the ports in
    /// initialization mode sees no torque from an angle it sets.
    pub fn calculate_outputs(&mut self) {
        if !self.initialized {
            self.cut_angle = self.motion.angle;
        }
        self.update_outputs();
    }

    pub fn update_outputs(&mut self) {
        self.forces = self.contact(&self.motion).forces;
        self.hole_depth = self.params.initial_hole_depth + self.drilled;
    }

    /// The forces for motion `m` with the sliders where they are (the damper lets them move
    /// only over time, so this is the force at this instant).
    fn contact(&self, m: &BitMotion) -> Contact {
        let p = &self.params;
        let (ahead, cut_at) = self.surface.ahead(self.cut_angle);
        // The bit has cut at least to the surface ahead (z ≥ u(t − t_n)).
        let z = self.cut_depth.max(ahead);
        let d_n = z - ahead;
        let w_c = p.cutting_stiffness() * d_n;
        let trial = p.contact_stiffness * (m.position - z) + p.contact_damping * m.velocity;
        // max/min, not clamp: no panic on a degenerate bound.
        let wob = trial.max(w_c).min(w_c + p.wear_flat_force()).max(0.0);
        let w_f = (wob - w_c).max(0.0);
        let a = p.bit_radius;
        let d = p.blades() * d_n;
        let t_c = 0.5 * p.intrinsic_specific_energy * a * a * d;
        let t_f = 0.5 * p.contact_friction * p.bit_geometry_factor * a * w_f;
        let (k_t, c_t) = p.torsional();
        let trial_t = k_t * (m.angle - self.cut_angle) + c_t * m.speed;
        let tob = trial_t.max(-t_f).min(t_c + t_f);
        let rop = d * m.speed.max(0.0) / (2.0 * PI);
        let area = PI * a * a;
        let mse = if rop > 0.0 && d > 0.0 {
            wob / area + 2.0 * PI * tob / (area * d)
        } else {
            0.0
        };
        Contact {
            forces: RgdForces {
                wob,
                tob,
                force_cutting: w_c,
                force_wear_flat: w_f,
                torque_cutting: t_c,
                torque_friction: t_f,
                depth_of_cut: d,
                rop,
                cut_delay: self.time - cut_at,
                mse,
                on_bottom: wob > 0.0,
            },
            ahead,
        }
    }

    /// Advance by `h` with the bit's velocity and speed held and its position and angle
    /// extrapolated from them (PORTS.md). Per internal step: the torsional slider against the
    /// bounds of the contact at the step's start, then the axial slider against the surface
    /// ahead of the new angle, then the surface record. The motion is left at its extrapolated
    /// value, so the outputs belong to `t + h`.
    pub fn step(&mut self, h: f64) {
        let n = (h / MAX_INTERNAL_STEP).ceil().max(1.0);
        let dt = h / n;
        let start = self.motion;
        let p = self.params.clone();
        let (k, c) = (p.contact_stiffness, p.contact_damping);
        let k_c = p.cutting_stiffness();
        let (k_t, c_t) = p.torsional();
        for i in 1..=n as usize {
            let tau = i as f64 * dt;
            let m = start.advanced(tau);
            let (psi0, z0, t0) = (self.cut_angle, self.cut_depth, self.time);
            // Torsion: backward Euler on k_θ(φ − ψ) + c_θ(φ̇ − ψ̇) = bound, when the trial
            // torque (slider held) leaves [−T_f, T_c + T_f].
            let bounds = self.contact(&m).forces;
            let t_hi = bounds.torque_cutting + bounds.torque_friction;
            let t_lo = -bounds.torque_friction;
            let trial_t = k_t * (m.angle - psi0) + c_t * m.speed;
            let excess = if trial_t > t_hi {
                trial_t - t_hi
            } else if trial_t < t_lo {
                trial_t - t_lo
            } else {
                0.0
            };
            self.cut_angle = psi0 + excess / (k_t + c_t / dt);
            // Axial: k(u − z) + c(u̇ − ż) = ζεa n (z − s) + {σaℓ advancing, 0 following up},
            // linear in z; z ≥ s, the surface ahead at the new angle.
            let (ahead, _) = self.surface.ahead(self.cut_angle);
            let z_start = z0.max(ahead);
            let trial = k * (m.position - z_start) + c * m.velocity;
            let w_c = k_c * (z_start - ahead);
            let stiffness = k + c / dt + k_c;
            let free = k * m.position + c * m.velocity + c / dt * z_start + k_c * ahead;
            self.cut_depth = if trial > w_c + p.wear_flat_force() {
                (free - p.wear_flat_force()) / stiffness
            } else if trial < w_c {
                (free / stiffness).max(ahead)
            } else {
                z_start
            };
            self.time = t0 + dt;
            // Mean bottom deepening: d_n over the blades' sweep, n d_n Δψ / 2π.
            let d_n = (self.cut_depth - ahead).max(0.0);
            self.drilled += p.blades() * d_n * (self.cut_angle - psi0).max(0.0) / (2.0 * PI);
            self.surface
                .record((psi0, z0, t0), (self.cut_angle, self.cut_depth, self.time));
        }
        self.motion.position = start.position + start.velocity * h;
        self.motion.angle = start.angle + start.speed * h;
        self.update_outputs();
    }

    /// The contact's state is finite (the FMU adapter's check after a step).
    pub fn state_is_finite(&self) -> Result<(), String> {
        for (name, v) in [
            ("cut_depth", self.cut_depth),
            ("cut_angle", self.cut_angle),
            ("drilled", self.drilled),
        ] {
            if !v.is_finite() {
                return Err(format!("bit-rock (RGD) state {name} became {v}"));
            }
        }
        if self.cut_angle.abs() >= MAX_ANGLE {
            return Err(format!(
                "bit-rock (RGD): the bit has turned to {} rad, beyond ±{MAX_ANGLE:e} rad, which the surface history cannot index",
                self.cut_angle
            ));
        }
        Ok(())
    }

    /// The surface ahead of the blades now [m] (bit-position coordinates).
    pub fn surface_ahead(&self) -> f64 {
        self.contact(&self.motion).ahead
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(unit: &mut BitRockRgd, seconds: f64, h: f64) {
        for _ in 0..(seconds / h).round() as usize {
            unit.step(h);
        }
    }

    /// A unit driven at constant ROP `velocity` and speed `speed` from a flat bottom.
    fn drilling(params: RgdParams, velocity: f64, speed: f64, seconds: f64) -> BitRockRgd {
        let mut unit = BitRockRgd::new(params).unwrap();
        unit.motion = BitMotion {
            velocity,
            speed,
            ..Default::default()
        };
        unit.initialize().unwrap();
        run(&mut unit, seconds, 1e-4);
        unit
    }

    #[test]
    fn steady_wob_and_tob_are_the_closed_form() {
        // W = ζεad + σaℓ, T = ½εa²d + ½μγa·σaℓ, d = 2πv/ω. The transient: the contact spring
        // first takes σaℓ/k = 6.7 µm of travel (67 ms at 0.1 mm/s), then the depth of cut
        // settles over a few blade periods (2π/4 ÷ ω, 0.8 s at 2 rad/s).
        for (velocity, speed) in [(5e-3, 18.9), (2e-3, 6.0), (1e-2, 14.0), (1e-4, 2.0)] {
            let p = RgdParams::default();
            let (d, wob, tob) = steady_state(&p, velocity, speed);
            let unit = drilling(p, velocity, speed, 3.0);
            let f = unit.forces;
            for (name, got, want) in [
                ("WOB", f.wob, wob),
                ("TOB", f.tob, tob),
                ("d", f.depth_of_cut, d),
                ("ROP", f.rop, velocity),
            ] {
                println!("v = {velocity}, ω = {speed}: {name} {got:.6e}, closed form {want:.6e}, {:+.2e}", got / want - 1.0);
                assert!(
                    ((got - want) / want).abs() < 5e-3,
                    "v = {velocity}, ω = {speed}: {name} {got} vs closed form {want}"
                );
            }
            assert!(f.on_bottom);
            // The delay is the time to turn one blade period.
            let t_n = 2.0 * PI / 4.0 / speed;
            assert!(
                (f.cut_delay - t_n).abs() < 1e-3 * t_n,
                "t_n {}",
                f.cut_delay
            );
            // The hole deepens as fast as the bit advances.
            let before = unit.hole_depth;
            let mut later = unit.clone();
            run(&mut later, 0.1, 1e-4);
            let rate = (later.hole_depth - before) / 0.1;
            assert!((rate - velocity).abs() < 5e-3 * velocity, "hole {rate} m/s");
        }
    }

    #[test]
    fn the_closed_form_is_reached_at_every_contact_stiffness() {
        // The regularisation changes the transient, not the steady state (module docs).
        for k in [1e8, 1.16e9, 1e11] {
            let p = RgdParams {
                contact_stiffness: k,
                ..Default::default()
            };
            let (_, wob, tob) = steady_state(&p, 5e-3, 10.0);
            let f = drilling(p, 5e-3, 10.0, 1.5).forces;
            assert!(
                ((f.wob - wob) / wob).abs() < 5e-3,
                "k = {k}: {} vs {wob}",
                f.wob
            );
            assert!(
                ((f.tob - tob) / tob).abs() < 5e-3,
                "k = {k}: {} vs {tob}",
                f.tob
            );
        }
    }

    #[test]
    fn steady_rop_inverts_the_closed_form() {
        let p = RgdParams::default();
        let v = steady_rop(&p, 100e3, 6.0);
        let (_, wob, _) = steady_state(&p, v, 6.0);
        assert!((wob - 100e3).abs() < 1e-6);
        assert_eq!(steady_rop(&p, 0.5 * p.wear_flat_force(), 6.0), 0.0);
    }

    #[test]
    fn a_lifted_bit_feels_nothing_and_lands_again() {
        let p = RgdParams::default();
        let mut unit = drilling(p.clone(), 5e-3, 10.0, 1.0);
        assert!(unit.forces.wob > 15e3, "{}", unit.forces.wob);
        // Pull the bit up 2 mm (the master sets the position) and hold it while it turns:
        // bit bounce, d_n ≤ 0.
        unit.motion.position -= 2e-3;
        unit.motion.velocity = 0.0;
        run(&mut unit, 0.2, 1e-4);
        let f = unit.forces;
        assert_eq!((f.wob, f.tob, f.rop), (0.0, 0.0, 0.0), "{f:?}");
        assert!(!f.on_bottom);
        assert_eq!(f.depth_of_cut, 0.0);
        // Turning in the air keeps the surface: lowered by 2 mm again, the bit sits on it.
        let hole = unit.hole_depth;
        unit.motion.velocity = 5e-3;
        run(&mut unit, 0.5, 1e-4);
        assert!(unit.forces.on_bottom && unit.forces.wob > 0.0);
        assert!(unit.hole_depth > hole);
        // An initial gap keeps the bit off bottom until it closes.
        let mut gap = BitRockRgd::new(RgdParams {
            initial_gap: 0.01,
            ..p
        })
        .unwrap();
        gap.motion = BitMotion {
            velocity: 0.02,
            speed: 10.0,
            ..Default::default()
        };
        gap.initialize().unwrap();
        run(&mut gap, 0.45, 1e-4);
        assert_eq!(gap.forces.wob, 0.0, "9 mm of the 10 mm gap travelled");
        run(&mut gap, 0.1, 1e-4);
        assert!(gap.forces.wob > 0.0);
    }

    #[test]
    fn the_depth_of_cut_is_the_position_one_blade_period_ago() {
        // Two blades at 1 rad/s: a blade period (π rad) takes t_n = π s. The bit advances at
        // v = 1e-3 m/s for 2 s, then stands at u = 2e-3 m while it turns. At t = 4 s the
        // blades cut the surface left at t' = 4 − π = 0.858 s, in the first blade period, when
        // the surface ahead was the flat bottom: the slider then sat at z' = v t' − δ', with
        // the contact deflection δ' = W'/k, W' = K_c z' + σaℓ (K_c = ζεan), so
        // δ' = (K_c v t' + σaℓ)/(k + K_c). Standing, the spring's compression still pushes the
        // slider on: k (u − z) = K_c (z − z') + σaℓ, z = (k u + K_c z' − σaℓ)/(k + K_c), and
        // d_n = z − z'. (Dampers: ~1 N here, negligible.)
        let p = RgdParams {
            blades: 2,
            ..Default::default()
        };
        let mut unit = BitRockRgd::new(p.clone()).unwrap();
        unit.motion.speed = 1.0;
        unit.initialize().unwrap();
        unit.motion.velocity = 1e-3;
        run(&mut unit, 2.0, 1e-4);
        unit.motion.velocity = 0.0;
        run(&mut unit, 2.0, 1e-4);
        let f = unit.forces;
        assert!((f.cut_delay - PI).abs() < 1e-3, "t_n = {}", f.cut_delay);
        let (k, k_c, w_f) = (
            p.contact_stiffness,
            p.cutting_stiffness(),
            p.wear_flat_force(),
        );
        let t_then = 4.0 - PI;
        let z_then = 1e-3 * t_then - (k_c * 1e-3 * t_then + w_f) / (k + k_c);
        let z = (k * 2e-3 + k_c * z_then - w_f) / (k + k_c);
        assert!(
            (unit.cut_depth - z).abs() < 1e-8,
            "z = {} vs {z}",
            unit.cut_depth
        );
        let d_n = f.depth_of_cut / 2.0;
        assert!(
            (d_n - (z - z_then)).abs() < 1e-3 * (z - z_then),
            "d_n {d_n} vs {}",
            z - z_then
        );
        // The wear flats carry their full σaℓ: the bit still presses on.
        assert!((f.wob - (k_c * d_n + w_f)).abs() < 1e-3 * f.wob, "{f:?}");
    }

    #[test]
    fn a_stuck_bit_holds_any_torque_up_to_the_cutting_limit() {
        let p = RgdParams::default();
        let mut unit = drilling(p, 5e-3, 10.0, 1.0);
        let limit = unit.forces.torque_cutting + unit.forces.torque_friction;
        // Stop the bit: the torque it resists is now set by the elastic twist, below the limit.
        unit.motion.speed = 0.0;
        unit.motion.velocity = 0.0;
        run(&mut unit, 0.1, 1e-4);
        let held = unit.forces.tob;
        assert!(
            held > 0.0 && held <= limit * (1.0 + 1e-12),
            "{held} vs {limit}"
        );
        let delay = unit.forces.cut_delay;
        run(&mut unit, 1.0, 1e-4);
        assert!(
            (unit.forces.tob - held).abs() < 1e-9 * held,
            "stick: the torque stays"
        );
        assert!(
            (unit.forces.cut_delay - delay - 1.0).abs() < 1e-9,
            "the delay grows"
        );
        // Turned backwards the cutters do not cut: only the wear flats resist.
        unit.motion.speed = -2.0;
        run(&mut unit, 0.05, 1e-4);
        let f = unit.forces;
        assert!(f.tob < 0.0 && (f.tob + f.torque_friction).abs() < 1e-6 * f.torque_friction);
        assert_eq!(f.rop, 0.0);
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let e = BitRockRgd::new(RgdParams {
            bit_radius: -0.1,
            ..Default::default()
        })
        .unwrap_err();
        assert!(e.contains("bit_radius") && e.contains("-0.1"), "{e}");
        let e = BitRockRgd::new(RgdParams {
            contact_damping: f64::NAN,
            ..Default::default()
        })
        .unwrap_err();
        assert!(e.contains("contact_damping"), "{e}");
        let e = BitRockRgd::new(RgdParams {
            blades: 0,
            ..Default::default()
        })
        .unwrap_err();
        assert!(e.contains("blades = 0"), "{e}");
    }

    #[test]
    fn the_history_is_sized_from_the_blades() {
        for blades in [1, 4, 12] {
            let unit = BitRockRgd::new(RgdParams {
                blades,
                ..Default::default()
            })
            .unwrap();
            let period = 2.0 * PI / f64::from(blades);
            assert!((unit.surface.period() - period).abs() < 1e-15);
            assert_eq!(
                unit.surface.capacity(),
                (period / crate::surface::MAX_NODE_SPACING).ceil() as usize + 2
            );
        }
    }
}
