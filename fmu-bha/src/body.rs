//! A rigid cylindrical body with 6 DOF (thesis §5.2.1, eq 5.6–5.9): Newton in the inertial
//! frame, Euler in the body frame, attitude as a unit quaternion.
//!
//! Frames: inertial z is the hole axis, **positive downhole**; y points to the high side, x
//! completes a right-handed set. Body z is the body's axis, also downhole, so a positive spin
//! about body z is clockwise seen from above (the drilling direction of `docs/PORTS.md`).

use serde::{Deserialize, Serialize};

use crate::math::{self, Quat, Vec3};

/// Mass, inertia and section of one body. Everything the joints and the wall need.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BodyProps {
    /// [kg]
    pub mass: f64,
    /// Mass against lateral (inertial x, y) acceleration: the steel plus the fluid that moves
    /// with it (see [`BodyProps::with_fluid`]) [kg]; = `mass` in air.
    pub lateral_mass: f64,
    /// Principal moments about body x, y, z [kg·m²].
    pub inertia: Vec3,
    /// Half the body length: distance from the centre to each end point [m].
    pub half_length: f64,
    /// [m]
    pub outer_radius: f64,
    /// [m]
    pub inner_radius: f64,
    /// Cross-section area [m²].
    pub area: f64,
    /// Area moment about a diameter [m⁴].
    pub second_moment: f64,
    /// Polar area moment [m⁴].
    pub polar_moment: f64,
    /// Hutchinson shear coefficient κ [-].
    pub shear_coefficient: f64,
}

impl BodyProps {
    /// A steel tube (inner diameter 0 for a solid cylinder). `mass_override` replaces ρ·A·Δz
    /// where the part is not a plain tube (the bit: 65 kg in Table B.1 against 31 kg of solid
    /// steel); the inertia scales with the mass.
    pub fn cylinder(
        length: f64,
        od: f64,
        id: f64,
        density: f64,
        poisson: f64,
        mass_override: Option<f64>,
    ) -> Self {
        let (ro, ri) = (0.5 * od, 0.5 * id);
        let area = std::f64::consts::PI * (ro * ro - ri * ri);
        let mass = mass_override.unwrap_or(density * area * length);
        let r2 = ro * ro + ri * ri;
        // Appx C "3D segment constants": I_z = ½m(ro²+ri²), I_x = I_y = m(3(ro²+ri²)+Δz²)/12.
        let ix = mass * (3.0 * r2 + length * length) / 12.0;
        BodyProps {
            mass,
            lateral_mass: mass,
            inertia: [ix, ix, 0.5 * mass * r2],
            half_length: 0.5 * length,
            outer_radius: ro,
            inner_radius: ri,
            area,
            second_moment: std::f64::consts::PI * (ro.powi(4) - ri.powi(4)) / 4.0,
            polar_moment: std::f64::consts::PI * (ro.powi(4) - ri.powi(4)) / 2.0,
            shear_coefficient: hutchinson_shear_coefficient(ri, ro, poisson),
        }
    }
}

impl BodyProps {
    /// The mass matrix's diagonal in the coordinates translation (x, y laterally, z axially)
    /// then rotation (x, y, z): the lateral mass, the mass, the principal moments.
    pub fn mass_diagonal(&self) -> [f64; 6] {
        let (m, i) = (self.lateral_mass, self.inertia);
        [m, m, self.mass, i[0], i[1], i[2]]
    }

    /// The body in a fluid of density `rho` inside a hole of radius `hole`: laterally it drags
    /// the mud inside it along (ρ π r_i² Δz) and the annulus's added mass,
    /// C_m ρ π r_o² Δz with C_m = (r_w² + r_o²)/(r_w² − r_o²), the potential-flow coefficient of
    /// a cylinder in a concentric rigid cylinder (Chen, Wambsganss & Jendrzejczyk 1976;
    /// Blevins, *Formulas for Natural Frequency and Mode Shape*, table 14-2). Both also rock
    /// with the body (their Δz²/12 share of I_x, I_y); neither weighs (buoyancy is separate)
    /// nor moves axially or in spin.
    pub fn with_fluid(mut self, rho: f64, hole: f64) -> Self {
        let (ro, ri) = (self.outer_radius, self.inner_radius);
        let length = 2.0 * self.half_length;
        let cm = (hole * hole + ro * ro) / (hole * hole - ro * ro);
        let added = rho * std::f64::consts::PI * (cm * ro * ro + ri * ri) * length;
        self.lateral_mass = self.mass + added;
        let rocking = added * length * length / 12.0;
        self.inertia[0] += rocking;
        self.inertia[1] += rocking;
        self
    }
}

/// Hutchinson (2001) shear coefficient of a tube with inner radius `a`, outer radius `b`
/// (thesis eq 5.5 **with** the square on (a² + b²) that eq 5.5 drops and Appx C has;
/// docs/MODEL.md §4.2).
pub fn hutchinson_shear_coefficient(a: f64, b: f64, nu: f64) -> f64 {
    let (a2, b2) = (a * a, b * b);
    let (a4, b4, ab) = (a2 * a2, b2 * b2, a2 * b2);
    6.0 * (a2 + b2).powi(2) * (1.0 + nu).powi(2)
        / (7.0 * a4
            + 34.0 * ab
            + 7.0 * b4
            + nu * (12.0 * a4 + 48.0 * ab + 12.0 * b4)
            + nu * nu * (4.0 * a4 + 16.0 * ab + 4.0 * b4))
}

/// The motion of one body.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct BodyState {
    /// Centre of mass, inertial [m].
    pub position: Vec3,
    /// Centre-of-mass velocity, inertial [m/s].
    pub velocity: Vec3,
    /// Attitude body → inertial.
    pub attitude: Quat,
    /// Angular velocity in body components [rad/s].
    pub angular_velocity: Vec3,
    /// ∫ ω_z dt: the body's unbounded spin angle [rad], what the ports and the motor need (the
    /// quaternion only knows the angle modulo 4π).
    pub spin_angle: f64,
}

impl BodyState {
    /// Half a kick of the leapfrog: velocities from the loads (force inertial, torque in body
    /// frame). Euler's equation eq 5.7: I ω̇ = M − ω × I ω.
    #[inline(always)]
    pub fn kick(&mut self, props: &BodyProps, force: Vec3, torque: Vec3, h: f64, gyroscopic: bool) {
        // Laterally the fluid moving with the body adds to its mass (inertial x, y: the BHA's
        // axis stays within a fraction of a degree of the hole's).
        let (inv_lat, inv_m) = (h / props.lateral_mass, h / props.mass);
        self.velocity[0] += inv_lat * force[0];
        self.velocity[1] += inv_lat * force[1];
        self.velocity[2] += inv_m * force[2];
        let w = self.angular_velocity;
        // Euler's ω × Iω. Its spin part, ω × I_z ω_z e_z, is the gyroscopic coupling of the
        // two tilts (it splits forward and backward whirl); without it (`gyroscopic` false)
        // what is left is the body frame's own turning, so a tilt then moves as if the body
        // did not spin.
        let iw = if gyroscopic {
            math::hadamard(props.inertia, w)
        } else {
            [props.inertia[0] * w[0], props.inertia[1] * w[1], 0.0]
        };
        let net = math::sub(torque, math::cross(w, iw));
        for ((w, n), i) in self.angular_velocity.iter_mut().zip(net).zip(props.inertia) {
            *w += h * n / i;
        }
    }

    /// The drift of the leapfrog: positions from velocities, attitude by the exact exponential
    /// of the body-frame rotation over the step (stays unit; renormalised against round-off).
    #[inline(always)]
    pub fn drift(&mut self, h: f64) {
        self.drift_with(h, self.velocity, self.angular_velocity);
    }

    /// The drift with other velocities than the body's own (inertial translation, body-frame
    /// rotation): the ones the implicit joints leave (`crate::stiff_joints`).
    #[inline(always)]
    pub fn drift_with(&mut self, h: f64, velocity: Vec3, angular_velocity: Vec3) {
        math::add_assign(&mut self.position, math::scale(h, velocity));
        let dq = Quat::from_rotation_vector(math::scale(h, angular_velocity));
        self.attitude = self.attitude.compose(dq).normalized();
        self.spin_angle += h * angular_velocity[2];
    }

    /// Translational plus rotational kinetic energy [J].
    pub fn kinetic_energy(&self, props: &BodyProps) -> f64 {
        let (w, v) = (self.angular_velocity, self.velocity);
        0.5 * props.lateral_mass * (v[0] * v[0] + v[1] * v[1])
            + 0.5 * props.mass * v[2] * v[2]
            + 0.5 * math::dot(w, math::hadamard(props.inertia, w))
    }

    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(self.velocity.iter())
            .chain(self.angular_velocity.iter())
            .all(|x| x.is_finite())
            && self.attitude.w.is_finite()
            && self.attitude.v.iter().all(|x| x.is_finite())
            && self.spin_angle.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_follows_appendix_c() {
        let b = BodyProps::cylinder(1.8, 0.125, 0.06, 7860.0, 0.3, None);
        let m = 7860.0 * std::f64::consts::PI * (0.0625f64.powi(2) - 0.03f64.powi(2)) * 1.8;
        assert!((b.mass - m).abs() < 1e-9);
        assert!((b.inertia[2] - 0.5 * m * (0.0625f64.powi(2) + 0.03f64.powi(2))).abs() < 1e-12);
        assert!(
            (b.inertia[0] - m * (3.0 * (0.0625f64.powi(2) + 0.03f64.powi(2)) + 1.8 * 1.8) / 12.0)
                .abs()
                < 1e-9
        );
    }

    #[test]
    fn shear_coefficient_limits() {
        // Solid circle: 6(1+ν)²/(7+12ν+4ν²) (Hutchinson); ν = 0.3 → 0.8930.
        let solid = hutchinson_shear_coefficient(0.0, 0.05, 0.3);
        assert!((solid - 6.0 * 1.69 / (7.0 + 3.6 + 0.36)).abs() < 1e-12);
        // Thin tube → 24(1+ν)²/(48+72ν+24ν²), 0.5652 for ν = 0.3.
        let thin = hutchinson_shear_coefficient(0.0499, 0.05, 0.3);
        assert!((thin - 24.0 * 1.69 / (48.0 + 21.6 + 2.16)).abs() < 2e-3);
    }

    #[test]
    fn free_spin_keeps_unit_attitude_and_counts_turns() {
        let props = BodyProps::cylinder(0.2, 0.159, 0.0, 7860.0, 0.3, Some(65.0));
        let mut s = BodyState {
            angular_velocity: [0.0, 0.0, 20.0],
            ..Default::default()
        };
        for _ in 0..100_000 {
            s.kick(&props, [0.0; 3], [0.0; 3], 1e-4, true);
            s.drift(1e-4);
        }
        let q = s.attitude;
        assert!((q.w * q.w + math::dot(q.v, q.v) - 1.0).abs() < 1e-12);
        assert!((s.spin_angle - 200.0).abs() < 1e-9);
    }
}
