//! What the configuration makes of the BHA before it moves: the bodies from the components bit
//! upward, where they touch the wall, the joints and the top connection's springs, gravity, and
//! and the start positions the build fixes. The step reads it and never changes
//! it (the settling at the start, the last of the build, ramps the bend in and moves the start).

use serde::{Deserialize, Serialize};

use crate::body::{BodyProps, BodyState};
use crate::config::{Config, TopBoundary};
use crate::contact::{self, ContactPoint};
use crate::fatigue::Section;
use crate::joint::JointParams;
use crate::math::Vec3;
use crate::mud_motor::MotorMode;

/// Resolved top-connection springs and dampers (inertial frame: the port is on the hole axis).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub(crate) struct TopSprings {
    pub lateral: f64,
    pub axial: f64,
    pub bending: f64,
    pub torsion: f64,
    pub lateral_damping: f64,
    pub axial_damping: f64,
    pub bending_damping: f64,
    pub torsion_damping: f64,
}

/// The BHA as built from its configuration. Saved with the state: a parameter set during
/// initialization (a bend adds a contact point) makes it differ from what the configuration in
/// the FMU's resources builds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Assembly {
    pub(crate) config: Config,
    pub(crate) props: Vec<BodyProps>,
    /// Where each body may touch the wall: body i owns `contacts[contact_first[i]..
    /// contact_first[i + 1]]` (one centre point for a tube, the blade ends of a stabiliser).
    pub(crate) contacts: Vec<ContactPoint>,
    pub(crate) contact_first: Vec<usize>,
    /// Joint j between body j (lower) and j + 1 (upper).
    pub(crate) joints: Vec<JointParams>,
    /// Where each joint's stresses are taken.
    pub(crate) joint_sections: Vec<Section>,
    /// Constant-speed motor spring and damper [N·m/rad, N·m·s/rad].
    pub(crate) motor_spring: (f64, f64),
    /// The housing bodies alongside the power section (the rotor's nutation acts on them).
    pub(crate) power_section: std::ops::Range<usize>,
    pub(crate) top: Option<TopSprings>,
    /// Buoyed gravity, inertial [m/s²].
    pub(crate) gravity: Vec3,
    /// Port point and bit centre at the start, axial [m]: the port's and the bit's motion
    /// are measured from them.
    pub(crate) top_z0: f64,
    pub(crate) bit_z0: f64,
}

impl Assembly {
    /// The configuration's bodies, contact points, joints and springs; the bit's start is left
    /// to [`Assembly::straight`].
    pub(crate) fn new(config: &Config) -> Self {
        let m = &config.material;
        let mut props = Vec::with_capacity(config.body_count());
        for c in &config.components {
            let dz = c.length / c.bodies as f64;
            let mass = c.mass.map(|total| total / c.bodies as f64);
            for _ in 0..c.bodies {
                props.push(BodyProps::cylinder(
                    dz,
                    c.outer_diameter,
                    c.inner_diameter,
                    m.density,
                    m.poisson_ratio,
                    mass,
                ));
            }
        }
        if config.added_mass {
            for p in &mut props {
                *p = p
                    .clone()
                    .with_fluid(config.fluid_density, config.wellbore_radius);
            }
        }
        let n = props.len();
        let damping = (config.joint_damping, config.joint_rotational_damping);
        let mut joints: Vec<JointParams> = (0..n.saturating_sub(1))
            .map(|j| {
                JointParams::between(
                    &props[j],
                    Some(&props[j + 1]),
                    m.youngs_modulus,
                    m.shear_modulus,
                    damping,
                )
            })
            .collect();
        let motor_spring = match joints.first_mut() {
            Some(j) if config.mud_motor.mode != MotorMode::None => {
                let k = j.rotational_stiffness[2];
                *j = j.as_bearing();
                (k, config.joint_rotational_damping)
            }
            _ => (0.0, 0.0),
        };
        if let Some(j) = crate::mud_motor::bend_joint(config) {
            let q0 = crate::mud_motor::bend_rotation(&config.mud_motor);
            joints[j].rest = Some((q0, q0.to_matrix()));
        }
        let top = match config.top.boundary {
            TopBoundary::Free => None,
            TopBoundary::Port => {
                let half = JointParams::between(
                    &props[n - 1],
                    None,
                    m.youngs_modulus,
                    m.shear_modulus,
                    damping,
                );
                let t = &config.top;
                Some(TopSprings {
                    lateral: t
                        .lateral_stiffness
                        .unwrap_or(half.translational_stiffness[0]),
                    axial: t.axial_stiffness.unwrap_or(half.translational_stiffness[2]),
                    bending: t.bending_stiffness.unwrap_or(half.rotational_stiffness[0]),
                    torsion: t
                        .torsional_stiffness
                        .unwrap_or(half.rotational_stiffness[2]),
                    lateral_damping: t.lateral_damping,
                    axial_damping: t.axial_damping,
                    bending_damping: t.bending_damping,
                    torsion_damping: t.torsional_damping,
                })
            }
        };
        let g = config.gravity * config.buoyancy_factor;
        let gravity = [
            0.0,
            -g * libm::sin(config.inclination),
            g * libm::cos(config.inclination),
        ];
        let (contacts, contact_first) = contact::points(config, &props);
        Assembly {
            config: config.clone(),
            contacts,
            contact_first,
            joint_sections: (0..n.saturating_sub(1))
                .map(|j| Section::of_joint(&props[j], &props[j + 1]))
                .collect(),
            joints,
            motor_spring,
            power_section: power_section_bodies(config),
            top,
            gravity,
            top_z0: 0.0,
            bit_z0: 0.0,
            props,
        }
    }

    /// The bodies straight on the hole axis, the top point at z = 0 and the bodies below it;
    /// the bit's start is taken from there.
    pub(crate) fn straight(&mut self) -> Vec<BodyState> {
        let n = self.props.len();
        let mut state = vec![BodyState::default(); n];
        let mut z = 0.0;
        for i in (0..n).rev() {
            z += self.props[i].half_length;
            state[i].position = [0.0, 0.0, z];
            z += self.props[i].half_length;
        }
        self.bit_z0 = state[0].position[2];
        state
    }
}

/// The motor-housing bodies (components[1], numbered from the bit) whose centres lie within
/// the power section, which ends at the housing's top. Empty without a nutating rotor.
fn power_section_bodies(config: &Config) -> std::ops::Range<usize> {
    let motor = &config.mud_motor;
    if motor.rotor_mass <= 0.0 || motor.mode == MotorMode::None || config.components.len() < 2 {
        return 0..0;
    }
    let first = config.components[0].bodies;
    let housing = &config.components[1];
    let dz = housing.length / housing.bodies as f64;
    // Body k (0 next to the bit) has its centre (housing.bodies − k − ½) dz below the top.
    let inside = (0..housing.bodies)
        .filter(|&k| (housing.bodies - k) as f64 - 0.5 <= motor.power_section_length / dz)
        .count();
    first + housing.bodies - inside..first + housing.bodies
}
