//! Wellbore wall contact (thesis §5.3, eq 5.15–5.18): a body centre further than the clearance
//! δ₀ = r_w − r_o from the hole axis is pushed back by F = k_w (δ − δ₀) + c_w δ̇, never pulling.

use serde::{Deserialize, Serialize};

use crate::math::Vec3;

/// Stiffness and damping of the wall (Appx C "Contact spring-damper constants").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallParams {
    /// k_w [N/m]
    pub stiffness: f64,
    /// c_w [N·s/m]
    pub damping: f64,
}

/// A body touching the wall.
#[derive(Debug, Clone, Copy)]
pub struct WallContact {
    /// Outward unit normal from the hole axis through the body centre (lateral, inertial).
    pub normal: Vec3,
    /// Radial offset δ of the centre (eq 5.15) [m].
    pub radial_offset: f64,
    /// δ − δ₀ > 0 [m].
    pub penetration: f64,
    /// Normal force the wall exerts, ≥ 0, along −normal [N].
    pub normal_force: f64,
}

/// Contact of a centre at lateral `position` moving with `velocity` (inertial), clearance
/// `clearance` = r_w − r_o. `None` when the body is clear of the wall.
#[inline(always)]
pub fn contact(
    wall: &WallParams,
    clearance: f64,
    position: Vec3,
    velocity: Vec3,
) -> Option<WallContact> {
    let (x, y) = (position[0], position[1]);
    let r2 = x * x + y * y;
    if r2 <= clearance * clearance {
        return None;
    }
    let delta = r2.sqrt();
    let normal = [x / delta, y / delta, 0.0];
    let penetration = delta - clearance;
    let delta_dot = normal[0] * velocity[0] + normal[1] * velocity[1];
    // Eq 5.17 with the force clipped at zero: a wall pushes, it never pulls (the damper would
    // pull on a body leaving the wall fast).
    let normal_force = (wall.stiffness * penetration + wall.damping * delta_dot).max(0.0);
    Some(WallContact {
        normal,
        radial_offset: delta,
        penetration,
        normal_force,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushes_beyond_clearance_and_never_pulls() {
        let wall = WallParams {
            stiffness: 1e9,
            damping: 3e5,
        };
        assert!(contact(&wall, 0.02, [0.0, -0.019, 0.0], [0.0; 3]).is_none());
        let c = contact(&wall, 0.02, [0.0, -0.0201, 0.0], [0.0; 3]).expect("in contact");
        assert!((c.normal_force - 1e9 * 1e-4).abs() < 1e-3);
        assert!((c.normal[1] + 1.0).abs() < 1e-15);
        // Leaving the wall at 1 m/s: the damper alone would pull with 3e5 − 1e5 > 0 N; clipped.
        let leaving =
            contact(&wall, 0.02, [0.0, -0.0201, 0.0], [0.0, 1.0, 0.0]).expect("in contact");
        assert_eq!(leaving.normal_force, 0.0);
    }
}
