//! The joints' springs taken implicitly: the drift moves the bodies with A⁻¹ M v instead of v,
//! A = M + (h²/4) K, K the linear stiffness of the joints, the top connection and the
//! constant-speed motor about the straight BHA.
//!
//! Why this form. Leapfrog with the drift x += h A⁻¹ p is the leapfrog of the Hamiltonian
//! ½ pᵀ A⁻¹ p + U(x): the same potential (statics, contact, every load as before, evaluated
//! exactly) with the mass raised by (h²/4) K in the stiff directions only, so it stays
//! symplectic and second order. On the linear joints alone it is Newmark's average
//! acceleration (β = ¼, γ = ½: the trapezoidal rule, unconditionally stable, no numerical
//! damping), and the remaining loads keep the leapfrog's central difference: an implicit–
//! explicit split in the manner of Hughes & Liu (1978). Its stability bound no longer holds K:
//! for K_c the explicit springs (wall, stick, rock), h²(K + K_c) < 4 A = 4 M + h² K exactly
//! when h² K_c < 4 M, the explicit springs' own bound. The price is in the stiff modes only: a
//! mode of ω is slowed to ω/√(1 + h²ω²/4), so the shear–rocking of the 1 m housing bodies
//! (1.2e4 rad/s) is computed at about half its frequency at h = 3e-4 s, while the first bending
//! modes (≤ 1e3 rad/s) move by less than 1e-2.
//!
//! Coordinates per body: translation and a small rotation, both inertial. About the straight
//! BHA every joint is isotropic across its axis (shear, shear, axial; bending, bending,
//! torsion), so K does not turn with the spin and is factored once per step size (block
//! Thomas algorithm on the 6×6 blocks of the chain, O(bodies)); the lateral and axial
//! springs of the port and the motor's spring pull towards anchors that move, which the
//! right-hand side carries ([`Anchors`]).

use nalgebra::{Matrix3x6, Matrix6, Vector6};

use crate::assembly::Assembly;
use crate::mud_motor::MotorMode;

/// How fast the springs' anchors move: the port (axial and spin) and the constant-speed
/// motor's reference (bit relative to housing).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Anchors {
    pub port_velocity: f64,
    pub port_speed: f64,
    pub motor_speed: f64,
}

/// A = M + (h²/4) K factored for one h.
#[derive(Debug, Clone, Default)]
pub(crate) struct StiffJoints {
    h: f64,
    mass: Vec<Vector6<f64>>,
    /// The anchored springs' stiffness: port axial, port torsion, motor torsion (×h²/4).
    anchors: (f64, f64, f64),
    /// Per body i: S_i⁻¹ (the pivot block's inverse), B_i S_{i−1}⁻¹ (forward elimination,
    /// B_i = A[i, i−1]) and S_i⁻¹ A[i, i+1] (back substitution).
    inv_pivot: Vec<Matrix6<f64>>,
    forward: Vec<Matrix6<f64>>,
    backward: Vec<Matrix6<f64>>,
}

/// ∂g/∂(δp, δθ) of a point at `arm` along the body axis: δp + δθ × (0, 0, arm).
fn lever(arm: f64) -> Matrix3x6<f64> {
    let mut g = Matrix3x6::zeros();
    g[(0, 0)] = 1.0;
    g[(1, 1)] = 1.0;
    g[(2, 2)] = 1.0;
    g[(0, 4)] = arm;
    g[(1, 3)] = -arm;
    g
}

/// The chain's stiffness: per body the diagonal block, per joint the block A[j + 1, j].
pub(crate) fn stiffness(a: &Assembly) -> (Vec<Matrix6<f64>>, Vec<Matrix6<f64>>) {
    let n = a.props.len();
    let mut diagonal = vec![Matrix6::zeros(); n];
    let mut lower = vec![Matrix6::zeros(); n.saturating_sub(1)];
    let constant_speed = a.config.mud_motor.mode == MotorMode::ConstantSpeed;
    for (j, joint) in a.joints.iter().enumerate() {
        // Gap (A on the lower body at −h_l, B on the upper at +h_u): g = G_l q_l − G_u q_u.
        let g_l = lever(-a.props[j].half_length);
        let g_u = lever(a.props[j + 1].half_length);
        let kt = Matrix6::from_diagonal(&Vector6::new(
            0.0,
            0.0,
            0.0,
            joint.rotational_stiffness[0],
            joint.rotational_stiffness[1],
            joint.rotational_stiffness[2]
                + if j == 0 && constant_speed {
                    a.motor_spring.0
                } else {
                    0.0
                },
        ));
        let ks = nalgebra::Matrix3::from_diagonal(&joint.translational_stiffness.into());
        diagonal[j] += g_l.transpose() * ks * g_l + kt;
        diagonal[j + 1] += g_u.transpose() * ks * g_u + kt;
        lower[j] = -(g_u.transpose() * ks * g_l) - kt;
    }
    if let (Some(t), Some(p)) = (&a.top, a.props.last()) {
        let g = lever(-p.half_length);
        let ks = nalgebra::Matrix3::from_diagonal(&[t.lateral, t.lateral, t.axial].into());
        let kr = Matrix6::from_diagonal(&Vector6::new(
            0.0, 0.0, 0.0, t.bending, t.bending, t.torsion,
        ));
        diagonal[n - 1] += g.transpose() * ks * g + kr;
    }
    (diagonal, lower)
}

impl StiffJoints {
    /// Factor A for the internal step `h` (when the step changes: a few internal steps' work).
    pub(crate) fn factor(&mut self, a: &Assembly, h: f64) {
        let n = a.props.len();
        let q = 0.25 * h * h;
        self.h = h;
        self.mass.clear();
        self.mass.extend(a.props.iter().map(|p| {
            Vector6::new(
                p.lateral_mass,
                p.lateral_mass,
                p.mass,
                p.inertia[0],
                p.inertia[1],
                p.inertia[2],
            )
        }));
        self.anchors = a
            .top
            .map_or((0.0, 0.0, 0.0), |t| (q * t.axial, q * t.torsion, 0.0));
        if a.config.mud_motor.mode == MotorMode::ConstantSpeed {
            self.anchors.2 = q * a.motor_spring.0;
        }
        let (k_diag, k_lower) = stiffness(a);
        self.inv_pivot.clear();
        self.forward.clear();
        self.backward.clear();
        for i in 0..n {
            let mass = Matrix6::from_diagonal(&self.mass[i]);
            let mut pivot = mass + q * k_diag[i];
            let forward = if i > 0 {
                let b = q * k_lower[i - 1];
                let e = b * self.inv_pivot[i - 1];
                pivot -= e * b.transpose();
                e
            } else {
                Matrix6::zeros()
            };
            // A is symmetric positive definite (the masses > 0, K ≥ 0), so is every pivot; were
            // one not (round-off), that body drifts explicitly and the probe sees it.
            let inv = match pivot.cholesky() {
                Some(c) => c.inverse(),
                None => Matrix6::from_diagonal(&self.mass[i].map(|m| 1.0 / m)),
            };
            self.inv_pivot.push(inv);
            self.forward.push(forward);
        }
        for i in 0..n {
            self.backward.push(if i + 1 < n {
                self.inv_pivot[i] * (q * k_lower[i].transpose())
            } else {
                Matrix6::zeros()
            });
        }
    }

    pub(crate) fn step(&self) -> f64 {
        self.h
    }

    /// In: each body's velocity (translation, angular; inertial). Out: the drift velocity
    /// A⁻¹ (M v + (h²/4) K v_anchor). Two sweeps of 6×6 multiply–adds, no allocation.
    pub(crate) fn solve(&self, v: &mut [Vector6<f64>], anchors: Anchors) {
        let n = v.len();
        if n == 0 {
            return;
        }
        for (vi, m) in v.iter_mut().zip(&self.mass) {
            vi.component_mul_assign(m);
        }
        let (ka, kt, km) = self.anchors;
        v[n - 1][2] += ka * anchors.port_velocity;
        v[n - 1][5] += kt * anchors.port_speed;
        if n >= 2 {
            v[0][5] += km * anchors.motor_speed;
            v[1][5] -= km * anchors.motor_speed;
        }
        for i in 1..n {
            let prev = v[i - 1];
            v[i] -= self.forward[i] * prev;
        }
        v[n - 1] = self.inv_pivot[n - 1] * v[n - 1];
        for i in (0..n - 1).rev() {
            let next = v[i + 1];
            v[i] = self.inv_pivot[i] * v[i] - self.backward[i] * next;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::{directional, Perturb};
    use crate::{Bha, Config};

    /// K u of the chain's blocks.
    fn product(k: &(Vec<Matrix6<f64>>, Vec<Matrix6<f64>>), u: &[f64]) -> Vec<f64> {
        let n = k.0.len();
        let at = |i: usize| Vector6::from_column_slice(&u[6 * i..6 * i + 6]);
        let mut out = vec![0.0; 6 * n];
        for i in 0..n {
            let mut y = k.0[i] * at(i);
            if i > 0 {
                y += k.1[i - 1] * at(i - 1);
            }
            if i + 1 < n {
                y += k.1[i].transpose() * at(i + 1);
            }
            out[6 * i..6 * i + 6].copy_from_slice(y.as_slice());
        }
        out
    }

    /// The BHA straight and unloaded (no gravity, wall or bit load), where the joints', the
    /// port's and the constant-speed motor's loads are linear to first order: their stiffness
    /// by central differences of the unit's own loads is K.
    #[test]
    fn chain_stiffness_is_the_loads_derivative() {
        let config = Config {
            gravity: 0.0,
            wall_contact: false,
            settle_at_start: false,
            ..Config::default()
        };
        assert_eq!(config.mud_motor.mode, MotorMode::ConstantSpeed);
        let mut bha = Bha::new(&config).expect("the default BHA builds");
        let base = bha.state.bodies.clone();
        let k = stiffness(&bha.assembly);
        let dim = 6 * base.len();
        let mut worst: f64 = 0.0;
        for seed in 0..4 {
            let u: Vec<f64> = (0..dim)
                .map(|i| (((i + 7 * seed) as f64 * 0.754_877_666).fract() - 0.5) * 1e-4)
                .collect();
            let mut du = vec![0.0; dim];
            directional(&mut bha, &base, &u, Perturb::Displacement, &mut du);
            let ku = product(&k, &u);
            let scale = ku.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let err = du
                .iter()
                .zip(&ku)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            worst = worst.max(err / scale);
        }
        // Central differences of loads of ~1e2 N over 1e-7 m at 10 m from the origin: 1e-6 is
        // their round-off; a wrong lever or a missing spring is O(1).
        assert!(
            worst < 1e-5,
            "K u differs from the loads' derivative by {worst:e}"
        );
    }

    /// The solve is A⁻¹: A x for its answer x gives back the right-hand side.
    #[test]
    fn solve_inverts_mass_plus_stiffness() {
        let bha = Bha::new(&Config::default()).expect("the default BHA builds");
        let h = 3e-4;
        let mut chain = StiffJoints::default();
        chain.factor(&bha.assembly, h);
        let n = bha.assembly.props.len();
        let v: Vec<Vector6<f64>> = (0..n)
            .map(|i| Vector6::from_fn(|k, _| (((6 * i + k) as f64 * 0.618).fract() - 0.5)))
            .collect();
        let mut x = v.clone();
        chain.solve(&mut x, Anchors::default());
        let k = stiffness(&bha.assembly);
        let flat: Vec<f64> = x.iter().flat_map(|x| x.iter().copied()).collect();
        let kx = product(&k, &flat);
        for i in 0..n {
            for c in 0..6 {
                let m = chain.mass[i][c];
                let ax = m * x[i][c] + 0.25 * h * h * kx[6 * i + c];
                let rhs = m * v[i][c];
                assert!(
                    (ax - rhs).abs() <= 1e-9 * rhs.abs().max(m),
                    "body {i} dof {c}: {ax} against {rhs}"
                );
            }
        }
    }
}
