//! A virtual downhole dynamics sub: what a memory gauge in the BHA records, so a run can be
//! set beside field data. A tri-axial accelerometer on the tool axis at a distance behind the
//! bit, read in the frame that turns with the collar (x radial, y tangential, z axial), as a
//! real accelerometer reads: the specific force a − g (gravity unbuoyed: buoyancy is a force
//! on the steel, the accelerometer's proof mass feels g). Plus the collar's spin, the bending
//! moment of the nearest joint and the whirl of the body it sits on.

use serde::{Deserialize, Serialize};

use crate::body::BodyProps;
use crate::math::{self, Mat3, Vec3};

/// A sensor asked for in the configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// An identifier (it becomes part of the FMU's variable descriptions).
    pub name: String,
    /// From the bit face along the BHA [m].
    #[serde(deserialize_with = "quantity::de::length")]
    pub distance_from_bit: f64,
}

/// Where a sensor sits: its body, the offset from that body's centre along the body axis
/// (downhole +) and the joint whose moment it reads.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    pub body: usize,
    pub offset: f64,
    pub joint: Option<usize>,
}

/// Place a sensor `distance` behind the bit face on the straight BHA (bodies of half lengths
/// `props[i].half_length`, bit first). Beyond the top it sits at the top end.
pub fn place(props: &[BodyProps], distance: f64) -> Placement {
    let mut bottom = 0.0; // distance of body i's lower end from the face
    let n = props.len();
    for (i, p) in props.iter().enumerate() {
        let top = bottom + 2.0 * p.half_length;
        if distance <= top || i == n - 1 {
            let centre = bottom + p.half_length;
            let d = distance.min(top);
            // Joint i is at the body's top end, joint i − 1 at its bottom.
            let joint = if d >= centre {
                (i + 1 < n).then_some(i)
            } else {
                i.checked_sub(1)
            };
            return Placement {
                body: i,
                offset: centre - d,
                joint,
            };
        }
        bottom = top;
    }
    Placement::default()
}

/// The accelerometer's three readings [m/s²]: body x (radial), y (tangential), z (axial).
///
/// `accel` and `alpha` are the centre's acceleration (inertial) and the angular acceleration
/// (body frame), `omega` the angular velocity (body frame), `gravity` the true gravity vector
/// (inertial) and `rot` body → inertial.
pub fn specific_force(
    rot: &Mat3,
    accel: Vec3,
    omega: Vec3,
    alpha: Vec3,
    offset: f64,
    gravity: Vec3,
) -> Vec3 {
    // a_p = a_c + α × r + ω × (ω × r) for r = (0, 0, s) in the body frame.
    let r = [0.0, 0.0, offset];
    let rel = math::add(
        math::cross(alpha, r),
        math::cross(omega, math::cross(omega, r)),
    );
    math::add(math::mat_t_vec(rot, math::sub(accel, gravity)), rel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placement_finds_body_and_joint() {
        let b = |l: f64| BodyProps::cylinder(l, 0.1, 0.05, 7860.0, 0.3, None);
        let props = [b(0.2), b(1.0), b(1.0)];
        // 0.7 m: the centre of body 1 (0.2–1.2 m), whose top end is joint 1.
        let p = place(&props, 0.7);
        assert_eq!((p.body, p.joint), (1, Some(1)));
        assert!(p.offset.abs() < 1e-12);
        let p = place(&props, 0.3);
        assert_eq!((p.body, p.joint), (1, Some(0)));
        assert!((p.offset - 0.4).abs() < 1e-12);
        let p = place(&props, 10.0);
        assert_eq!((p.body, p.joint), (2, None));
    }

    #[test]
    fn a_collar_at_rest_reads_minus_gravity() {
        // Horizontal hole: gravity is −y (low side); at rest the gauge reads +g upward.
        let g = [0.0, -9.81, 0.0];
        let rot = crate::math::Quat::IDENTITY.to_matrix();
        let f = specific_force(&rot, [0.0; 3], [0.0; 3], [0.0; 3], 0.3, g);
        assert_eq!(f, [0.0, 9.81, 0.0]);
        // Spinning about its axis on the axis: no centripetal term.
        let f = specific_force(&rot, [0.0; 3], [0.0, 0.0, 20.0], [0.0; 3], 0.3, [0.0; 3]);
        assert_eq!(f, [0.0; 3]);
    }
}
