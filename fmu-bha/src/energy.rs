//! Mechanical energy of the BHA, the conserved quantity of the undamped model (the check on
//! the integrator and on the joint forces deriving from their potential).

use crate::bha::Bha;
use crate::joint::{self, Side};
use crate::math::{self, Mat3, Quat};

impl Bha {
    /// Mechanical energy [J]: kinetic + joint springs + top connection + wall + gravity (with
    /// the port at its input position). Friction stick springs are not included.
    pub fn mechanical_energy(&self) -> f64 {
        let (a, bodies) = (&self.assembly, &self.state.bodies);
        let mut e = 0.0;
        let n = bodies.len();
        for (i, s) in bodies.iter().enumerate() {
            e += s.kinetic_energy(&a.props[i]) - a.props[i].mass * math::dot(a.gravity, s.position);
            if a.config.wall_contact {
                let axis = math::column_z(&s.attitude.to_matrix());
                for cp in &a.contacts[a.contact_first[i]..a.contact_first[i + 1]] {
                    let p = math::add(s.position, math::scale(cp.offset, axis));
                    let pen = (p[0].powi(2) + p[1].powi(2)).sqrt() - cp.clearance;
                    if pen > 0.0 {
                        e += 0.5 * cp.wall.stiffness * pen * pen;
                    }
                }
            }
        }
        let rot: Vec<Mat3> = bodies.iter().map(|s| s.attitude.to_matrix()).collect();
        for j in 0..n.saturating_sub(1) {
            let lower = Side {
                props: &a.props[j],
                state: &bodies[j],
                rot: &rot[j],
            };
            let upper = Side {
                props: &a.props[j + 1],
                state: &bodies[j + 1],
                rot: &rot[j + 1],
            };
            e += joint::evaluate(&a.joints[j], &lower, &upper).potential_energy;
        }
        if let Some(k) = a.top {
            let s = &bodies[n - 1];
            let lever = math::scale(-a.props[n - 1].half_length, math::column_z(&rot[n - 1]));
            let port = [0.0, 0.0, a.top_z0 + self.inputs.top_position];
            let d = math::sub(math::add(s.position, lever), port);
            let twist = self.inputs.top_angle - s.spin_angle;
            let q: Quat = s.attitude;
            e += 0.5
                * (k.lateral * (d[0] * d[0] + d[1] * d[1])
                    + k.axial * d[2] * d[2]
                    + k.torsion * twist * twist)
                + 2.0 * k.bending * (q.v[0] * q.v[0] + q.v[1] * q.v[1]);
        }
        e
    }
}
