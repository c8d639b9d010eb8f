//! The self-contained stick-slip friction element of thesis §4.2 (Margolis-type C-element),
//! in one or two dimensions: the one element of the drill string's wall contacts and the
//! BHA's. Plain physics: it knows nothing of FMI.
//!
//! Inside the stick band |v_rel| < v_threshold a stiff spring-damper (asperities) deforms with
//! the relative velocity and its force is the friction; when that force reaches μ_s F_n its
//! deflection is held, so the element gives a constant μ_s F_n ("the flat portion at the tip of
//! the slope", Fig 4.5) while the surfaces break loose. Outside the band it gives μ_k F_n
//! opposing the relative velocity. On re-entering the band the spring starts from the kinetic
//! force it was giving, so the friction force is continuous.
//!
//! Two dimensions (tangential and axial velocity of a wall contact point) give friction that
//! opposes the resultant sliding velocity, so rotation reduces axial drag (modern torque and
//! drag practice); one dimension per direction is the thesis's separate treatment.

use serde::{Deserialize, Serialize};

/// Coefficients and stick spring of one friction element.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FrictionParams {
    /// μ_s [-]
    pub static_coefficient: f64,
    /// μ_k [-]
    pub kinetic_coefficient: f64,
    /// Stick spring K [N/m] (thesis 1e7).
    pub stick_stiffness: f64,
    /// Stick damper C [N·s/m] (thesis 1e5).
    pub stick_damping: f64,
    /// Stick band half-width v_threshold [m/s] (thesis 5e-4).
    #[serde(deserialize_with = "quantity::de::speed")]
    pub stick_velocity: f64,
}

/// Internal state of one element: the stick spring's deflection.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct FrictionState {
    /// Stick spring deflection [m] (only the first `dims` entries are used).
    pub deflection: [f64; 2],
    /// True while sliding (outside the stick band or breaking loose).
    pub sliding: bool,
}

/// The sliding speed of `v`'s first `dims` components.
#[inline(always)]
fn slip_speed(v: [f64; 2], dims: usize) -> f64 {
    if dims == 2 {
        libm::hypot(v[0], v[1])
    } else {
        v[0].abs()
    }
}

/// Friction force on the body for relative (slip) velocity `v` of the body against the surface
/// and normal force `normal_force` ≥ 0. `h` is the time the element advances (its spring
/// integrates `v` over it); 0 evaluates without changing the state. `dims` is 1 or 2.
#[inline(always)]
pub fn friction_force(
    p: &FrictionParams,
    s: &mut FrictionState,
    normal_force: f64,
    v: [f64; 2],
    dims: usize,
    h: f64,
) -> [f64; 2] {
    if normal_force <= 0.0 {
        if h > 0.0 {
            *s = FrictionState::default();
        }
        return [0.0; 2];
    }
    let speed = slip_speed(v, dims);
    let kinetic = p.kinetic_coefficient * normal_force;
    if speed >= p.stick_velocity {
        let dir = [v[0] / speed, if dims == 2 { v[1] / speed } else { 0.0 }];
        if h > 0.0 {
            // Ready to re-stick continuously: K·deflection = the kinetic force now acting.
            s.deflection = [
                kinetic * dir[0] / p.stick_stiffness,
                kinetic * dir[1] / p.stick_stiffness,
            ];
            s.sliding = true;
        }
        return [-kinetic * dir[0], -kinetic * dir[1]];
    }
    // Stick band: spring-damper.
    let mut defl = s.deflection;
    for k in 0..dims {
        defl[k] += h * v[k];
    }
    let mut trial = [0.0; 2];
    for k in 0..dims {
        trial[k] = p.stick_stiffness * defl[k] + p.stick_damping * v[k];
    }
    let magnitude = if dims == 2 {
        libm::hypot(trial[0], trial[1])
    } else {
        trial[0].abs()
    };
    let limit = p.static_coefficient * normal_force;
    let sliding = magnitude > limit;
    if sliding {
        // Saturated: hold the spring at the static limit along the trial direction.
        let f = limit / magnitude;
        for k in 0..dims {
            trial[k] *= f;
            defl[k] = (trial[k] - p.stick_damping * v[k]) / p.stick_stiffness;
        }
    }
    if h > 0.0 {
        s.deflection = defl;
        s.sliding = sliding;
    }
    [-trial[0], -trial[1]]
}

/// The force on the body of an element sliding at `v` under `normal_force` (μ_k F_n against
/// the sliding velocity, its state not needed); 0 without contact or inside the stick band,
/// where the element holds whatever its spring carries. What a steady balance (torque and
/// drag) takes for each contact.
pub fn sliding_force(p: &FrictionParams, normal_force: f64, v: [f64; 2], dims: usize) -> [f64; 2] {
    let speed = slip_speed(v, dims);
    if normal_force <= 0.0 || speed < p.stick_velocity {
        return [0.0; 2];
    }
    let kinetic = p.kinetic_coefficient * normal_force;
    let dir = [v[0] / speed, if dims == 2 { v[1] / speed } else { 0.0 }];
    [-kinetic * dir[0], -kinetic * dir[1]]
}

#[cfg(test)]
mod tests {
    //! Thesis §4.2 / Fig 4.5–4.7: a 10 kg block on a surface under F = A sin(50 t),
    //! μ_s = 0.3, μ_k = 0.2, K = 1e7 N/m, C = 1e5 N·s/m, v_threshold = 5e-4 m/s.
    use super::*;

    const MASS: f64 = 10.0;
    const G: f64 = 9.81;

    struct Run {
        max_displacement: f64,
        stuck_fraction: f64,
        stick_to_slip: usize,
    }

    fn run_block(amplitude: f64) -> Run {
        let p = FrictionParams {
            static_coefficient: 0.3,
            kinetic_coefficient: 0.2,
            stick_stiffness: 1e7,
            stick_damping: 1e5,
            stick_velocity: 5e-4,
        };
        let mut s = FrictionState::default();
        let (mut x, mut v) = (0.0f64, 0.0f64);
        let h = 1e-5;
        let steps = (4.0 / h) as usize;
        let mut friction = friction_force(&p, &mut s, MASS * G, [v, 0.0], 1, 0.0)[0];
        let (mut max_x, mut stuck, mut counted, mut transitions) = (0.0f64, 0usize, 0usize, 0usize);
        let mut was_stuck = true;
        for n in 0..steps {
            let t = n as f64 * h;
            // Leapfrog, as in the BHA: half kick, drift, new force, half kick.
            v += 0.5 * h * (amplitude * (50.0 * t).sin() + friction) / MASS;
            x += h * v;
            friction = friction_force(&p, &mut s, MASS * G, [v, 0.0], 1, h)[0];
            v += 0.5 * h * (amplitude * (50.0 * (t + h)).sin() + friction) / MASS;
            max_x = max_x.max(x.abs());
            let is_stuck = v.abs() < p.stick_velocity && !s.sliding;
            if t > 1.0 {
                counted += 1;
                stuck += is_stuck as usize;
                transitions += (was_stuck && !is_stuck) as usize;
            }
            was_stuck = is_stuck;
        }
        Run {
            max_displacement: max_x,
            stuck_fraction: stuck as f64 / counted as f64,
            stick_to_slip: transitions,
        }
    }

    #[test]
    fn block_never_moves_below_static_limit() {
        // μ_s m g = 29.43 N.
        for a in [10.0, 25.0, 29.0] {
            let r = run_block(a);
            // Only the asperity spring deflects: A/K ≤ 2.9 µm.
            assert!(
                r.max_displacement < 1.1 * a / 1e7,
                "A = {a}: moved {} m",
                r.max_displacement
            );
            assert_eq!(r.stick_to_slip, 0, "A = {a}");
            assert_eq!(r.stuck_fraction, 1.0);
        }
    }

    #[test]
    fn block_stick_slips_with_shorter_sticking_as_force_grows() {
        let r35 = run_block(35.0);
        let r40 = run_block(40.0);
        eprintln!(
            "stuck fraction: A = 35 N {:.3}, A = 40 N {:.3}; breakaways in 3 s: {} / {}",
            r35.stuck_fraction, r40.stuck_fraction, r35.stick_to_slip, r40.stick_to_slip
        );
        // Repeating stick-slip: it breaks loose every half period (2 per 2π/50 s → ≈ 47 in 3 s).
        for r in [&r35, &r40] {
            assert!(r.stick_to_slip >= 40, "{} breakaways", r.stick_to_slip);
            assert!(r.stuck_fraction > 0.05 && r.stuck_fraction < 0.95);
        }
        assert!(r40.stuck_fraction < r35.stuck_fraction - 0.02);
    }
}
