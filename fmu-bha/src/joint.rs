//! The joint between neighbouring bodies (thesis §5.2.1, Fig 5.1/5.3, eq 5.1–5.4): zero-free-
//! length shear and axial springs between point A (top end of the lower body) and point B
//! (bottom end of the upper body), bending and torsional springs on the relative rotation, all
//! diagonal in the upper body's frame (body i+1 in the thesis), with parallel dampers (Appx C).
//! The springs are evaluated here, exactly; the dampers, on the relative velocities of A and B
//! (eq 5.8–5.9) and the relative angular velocity, are linear in the chain's coordinates and
//! taken implicitly in the kicks ([`crate::implicit`]), so they are not here.
//!
//! The springs derive from one potential so the leapfrog conserves energy:
//! U = ½ dᵀ K_t d  +  2 vᵀ K_r v,
//! with d = Rᵤᵀ (p_A − p_B) the gap in the upper frame and v the vector part of the relative
//! quaternion q_rel = qᵤ* ⊗ q_l (|v| = sin(θ/2), so 2 vᵀK_r v ≈ ½ θᵀ K_r θ for the small
//! relative rotations of a joint). The exact torques of this potential are used, including the
//! small one the anisotropic K_t puts on the upper body through its frame. A rotational
//! stiffness of 0 about z makes a bearing (the mud-motor joint): the potential is then exactly
//! independent of the relative spin, however many turns the bit makes.

use serde::{Deserialize, Serialize};

use crate::body::{BodyProps, BodyState};
use crate::math::{self, Mat3, Quat, Vec3};

/// Stiffness and damping of one joint.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct JointParams {
    /// Shear, shear, axial stiffness in the upper body frame [N/m].
    pub translational_stiffness: Vec3,
    /// Bending, bending, torsional stiffness [N·m/rad]; torsion 0 for a bearing.
    pub rotational_stiffness: Vec3,
    /// Damper on the relative velocity of A and B [N·s/m] (the kicks', [`crate::implicit`]).
    pub translational_damping: f64,
    /// Damper on the relative angular velocity [N·m·s/rad] (bending only for a bearing).
    pub rotational_damping: f64,
    /// No torsional spring or damper (the torque is the mud motor's).
    pub bearing: bool,
    /// A bent joint (the bent housing): the lower body's rest attitude relative to the upper,
    /// q₀, and its matrix. The rotational springs act on q₀* ⊗ q_rel: as if the upper body's
    /// frame were turned by q₀, so their torque on the upper body is R₀ times the torque in
    /// that turned frame.
    #[serde(default)]
    pub rest: Option<(Quat, Mat3)>,
}

impl JointParams {
    /// Springs of the two half bodies in series (eq 5.1–5.4 with Δz the half lengths): for a
    /// uniform pipe this is exactly EA/Δz etc.; at a section change it is the physical
    /// compliance of the two halves; at a clamp (no upper body) it is the half-length boundary
    /// joint (double stiffness) that puts 25 bodies within ≈1 % of beam theory
    /// (docs/MODEL.md §4.2).
    pub fn between(
        lower: &BodyProps,
        upper: Option<&BodyProps>,
        e: f64,
        g: f64,
        damping: (f64, f64),
    ) -> Self {
        let half = |p: &BodyProps| {
            let l = p.half_length;
            // compliances of half the body: shear, axial, bending, torsion
            [
                l / (p.shear_coefficient * p.area * g),
                l / (e * p.area),
                l / (e * p.second_moment),
                l / (g * p.polar_moment),
            ]
        };
        let mut c = half(lower);
        if let Some(u) = upper {
            let cu = half(u);
            for k in 0..4 {
                c[k] += cu[k];
            }
        }
        JointParams {
            translational_stiffness: [1.0 / c[0], 1.0 / c[0], 1.0 / c[1]],
            rotational_stiffness: [1.0 / c[2], 1.0 / c[2], 1.0 / c[3]],
            translational_damping: damping.0,
            rotational_damping: damping.1,
            bearing: false,
            rest: None,
        }
    }

    /// The same joint as a bearing (mud motor): no torsional spring or damper.
    pub fn as_bearing(mut self) -> Self {
        self.rotational_stiffness[2] = 0.0;
        self.bearing = true;
        self
    }
}

/// One side of a joint as the evaluation sees it.
pub struct Side<'a> {
    pub props: &'a BodyProps,
    pub state: &'a BodyState,
    /// Rotation body → inertial of this state.
    pub rot: &'a Mat3,
}

/// Loads of one joint on its two bodies.
#[derive(Debug, Clone, Copy, Default)]
pub struct JointLoads {
    /// On the lower body: force (inertial) and torque (lower body frame).
    pub lower_force: Vec3,
    pub lower_torque: Vec3,
    /// On the upper body: force (inertial) and torque (upper body frame).
    pub upper_force: Vec3,
    pub upper_torque: Vec3,
    /// Axial force, positive in compression [N].
    pub axial_force: f64,
    /// Magnitude of the bending moment of the spring [N·m].
    pub bending_moment: f64,
    /// The springs' moment in the upper body frame: bending (x, y) and torsion (z) [N·m].
    pub moment: Vec3,
    /// Stored energy of the springs [J].
    pub potential_energy: f64,
}

/// Evaluate the joint between `lower` (body i, deeper) and `upper` (body i+1).
#[inline(always)]
pub fn evaluate(p: &JointParams, lower: &Side, upper: &Side) -> JointLoads {
    let (rl, ru) = (lower.rot, upper.rot);
    let (hl, hu) = (lower.props.half_length, upper.props.half_length);
    // A: top end of the lower body (body z points downhole, so −hl); B: bottom end of the upper.
    let r_a = math::scale(-hl, math::column_z(rl));
    let r_b = math::scale(hu, math::column_z(ru));
    let gap = math::sub(
        math::add(lower.state.position, r_a),
        math::add(upper.state.position, r_b),
    );
    let gap_u = math::mat_t_vec(ru, gap);
    let spring_u = math::hadamard(p.translational_stiffness, gap_u);
    // Force F on the upper body at B, −F on the lower at A.
    let force = math::mat_vec(ru, spring_u);
    let force_u = spring_u;
    let force_l = math::mat_t_vec(rl, force);
    // Moments of the point forces, in body frames: (0,0,a) × f = (−a f_y, a f_x, 0).
    let mut torque_l = [-hl * force_l[1], hl * force_l[0], 0.0]; // (0,0,−hl) × (−f)
    let mut torque_u = [-hu * force_u[1], hu * force_u[0], 0.0]; // (0,0,hu) × f
                                                                 // The frame dependence of the anisotropic spring: d × F on the upper body (see module doc).
    math::add_assign(&mut torque_u, math::cross(gap_u, spring_u));

    // Rotational springs on q_rel = qᵤ* ⊗ q_l.
    let mut q_rel = upper.state.attitude.conj().compose(lower.state.attitude);
    if let Some((q0, _)) = &p.rest {
        q_rel = q0.conj().compose(q_rel);
    }
    let (w, v) = (q_rel.w, q_rel.v);
    let kv = math::hadamard(p.rotational_stiffness, v);
    let kv_x_v = math::cross(kv, v);
    let wkv = math::scale(w, kv);
    math::sub_assign(&mut torque_l, math::scale(2.0, math::add(wkv, kv_x_v)));
    let rot_u = math::scale(2.0, math::sub(wkv, kv_x_v));
    match &p.rest {
        Some((_, r0)) => math::add_assign(&mut torque_u, math::mat_vec(r0, rot_u)),
        None => math::add_assign(&mut torque_u, rot_u),
    }

    let bending = 2.0 * w * (kv[0] * kv[0] + kv[1] * kv[1]).sqrt();
    JointLoads {
        lower_force: math::scale(-1.0, force),
        lower_torque: torque_l,
        upper_force: force,
        upper_torque: torque_u,
        // gap_u[2] > 0: A below B, the joint is stretched (tension).
        axial_force: -force_u[2],
        bending_moment: bending.abs(),
        moment: math::scale(2.0 * w, kv),
        potential_energy: 0.5 * math::dot(gap_u, spring_u) + 2.0 * math::dot(v, kv),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Quat;

    fn pair() -> (BodyProps, BodyProps, JointParams) {
        let a = BodyProps::cylinder(0.4, 0.1016, 0.08484, 7850.0, 0.3, None);
        let b = a.clone();
        let j = JointParams::between(&a, Some(&b), 2.1e11, 8.08e10, (1e4, 500.0));
        (a, b, j)
    }

    #[test]
    fn uniform_joint_is_eq_5_1_to_5_4() {
        let (a, _, j) = pair();
        let e = 2.1e11;
        assert!(
            (j.translational_stiffness[2] - e * a.area / 0.4).abs() / j.translational_stiffness[2]
                < 1e-12
        );
        assert!(
            (j.rotational_stiffness[0] - e * a.second_moment / 0.4).abs()
                / j.rotational_stiffness[0]
                < 1e-12
        );
    }

    #[test]
    fn loads_balance_and_derive_from_the_potential() {
        let (a, b, mut j) = pair();
        j.translational_damping = 0.0;
        j.rotational_damping = 0.0;
        let s_l = BodyState {
            position: [1e-4, -2e-4, 0.4 + 3e-5],
            attitude: Quat::from_rotation_vector([2e-3, -1e-3, 4e-3]),
            ..Default::default()
        };
        let s_u = BodyState {
            attitude: Quat::from_rotation_vector([-1e-3, 3e-3, -2e-3]),
            ..Default::default()
        };
        let eval = |sl: &BodyState, su: &BodyState| {
            let (rl, ru) = (sl.attitude.to_matrix(), su.attitude.to_matrix());
            evaluate(
                &j,
                &Side {
                    props: &a,
                    state: sl,
                    rot: &rl,
                },
                &Side {
                    props: &b,
                    state: su,
                    rot: &ru,
                },
            )
        };
        let loads = eval(&s_l, &s_u);
        // Newton's third law and zero net moment about the origin.
        let net = math::add(loads.lower_force, loads.upper_force);
        assert!(math::norm(net) < 1e-9 * math::norm(loads.upper_force));
        let (rl, ru) = (s_l.attitude.to_matrix(), s_u.attitude.to_matrix());
        let moment = math::add(
            math::add(
                math::cross(s_l.position, loads.lower_force),
                math::mat_vec(&rl, loads.lower_torque),
            ),
            math::add(
                math::cross(s_u.position, loads.upper_force),
                math::mat_vec(&ru, loads.upper_torque),
            ),
        );
        assert!(
            math::norm(moment) < 1e-8 * (1.0 + math::norm(loads.upper_torque)),
            "{moment:?}"
        );
        // Generalised force = −∂U/∂q by central differences (translation and body-frame rotation).
        let eps = 1e-9;
        for k in 0..3 {
            let mut plus = s_l;
            let mut minus = s_l;
            plus.position[k] += eps;
            minus.position[k] -= eps;
            let dudx = (eval(&plus, &s_u).potential_energy - eval(&minus, &s_u).potential_energy)
                / (2.0 * eps);
            assert!(
                (dudx + loads.lower_force[k]).abs() < 1e-5 * math::norm(loads.lower_force),
                "force {k}"
            );
            let mut dth = [0.0; 3];
            dth[k] = eps;
            let mut plus = s_u;
            let mut minus = s_u;
            plus.attitude = s_u.attitude.compose(Quat::from_rotation_vector(dth));
            minus.attitude = s_u
                .attitude
                .compose(Quat::from_rotation_vector(math::scale(-1.0, dth)));
            let dudt = (eval(&s_l, &plus).potential_energy - eval(&s_l, &minus).potential_energy)
                / (2.0 * eps);
            assert!(
                (dudt + loads.upper_torque[k]).abs() < 1e-5 * math::norm(loads.upper_torque),
                "torque {k}"
            );
        }
    }
}
