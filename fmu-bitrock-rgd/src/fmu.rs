//! The RGD bit–rock FMU adapter: the variable table and the glue to [`BitRockRgd`]. Nothing
//! else. The ports are bitrock's (PORTS.md), so either unit can sit under the same string.

use fmi2::{Model, StepError, UnitInfo, Variable};

use crate::rgd::{BitRockRgd, RgdParams, PARAMETERS};

/// The inputs the WOB depends on at once: fewer than the contract allows (the law's WOB does
/// not see the bit's rotation).
const POSITION: [&str; 2] = ["bit_position", "bit_velocity"];

impl Model for BitRockRgd {
    type Config = RgdParams;

    const INFO: UnitInfo = UnitInfo {
        model_name: "bitrock_rgd",
        model_identifier: "bitrock_rgd",
        description: "Bit-rock interaction, Richard-Germay-Detournay drag-bit law with the regenerative depth of cut (J. Sound Vib. 2007): WOB and torque on bit from the bit's motion, rate of penetration, hole depth",
        default_start: 0.0,
        default_stop: 10.0,
        default_step: 1e-4,
    };

    fn new(config: &RgdParams) -> Result<Self, String> {
        BitRockRgd::new(config.clone())
    }

    #[rustfmt::skip]
    fn variables(_config: &RgdParams) -> Vec<Variable<Self>> {
        type M = BitRockRgd;
        use fmi2::port::{bit_motion_inputs, BITROCK_BIT as BIT, BIT_MOTION as MOTION, FORCE, TORQUE};
        let mut v = bit_motion_inputs(|m: &mut M| &mut m.motion, None);
        v.extend([
            BIT.row(&FORCE, "Weight on bit (WOB) W = W_c + W_f: axial force of the rock on the bit, positive in compression", |m: &mut M| &mut m.forces.wob).depends_on(&POSITION),
            BIT.row(&TORQUE, "Torque on bit (TOB), positive when it resists clockwise rotation: T_c + T_f while the bit turns forward", |m: &mut M| &mut m.forces.tob),
            Variable::output("rop", "m/s", "Rate of penetration d speed / (2 pi), >= 0", |m: &mut M| &mut m.forces.rop).depends_on(&["bit_speed"]),
            Variable::output("depth_of_cut", "m", "Depth of cut per revolution d = n d_n, d_n = u(t) - u(t - t_n) (regenerative)", |m: &mut M| &mut m.forces.depth_of_cut).depends_on(&[]),
            Variable::output("hole_depth", "m", "Measured depth of the hole bottom (its mean over the circumference)", |m: &mut M| &mut m.hole_depth).depends_on(&[]),
            Variable::output("mse", "Pa", "Mechanical specific energy WOB/A + speed TOB/(A ROP); 0 while not drilling", |m: &mut M| &mut m.forces.mse).depends_on(&MOTION),
            Variable::boolean_output("on_bottom", "The bit presses on the rock", |m: &mut M| &mut m.forces.on_bottom).depends_on(&POSITION),
            Variable::output("force_cutting", "N", "Cutting part of the WOB, W_c = zeta epsilon a d", |m: &mut M| &mut m.forces.force_cutting).depends_on(&[]),
            Variable::output("force_wear_flat", "N", "Wear-flat part of the WOB, W - W_c in [0, sigma a l]", |m: &mut M| &mut m.forces.force_wear_flat).depends_on(&POSITION),
            Variable::output("torque_cutting", "N.m", "Cutting torque T_c = epsilon a^2 d / 2, what the cutters resist turning forward", |m: &mut M| &mut m.forces.torque_cutting).depends_on(&[]),
            Variable::output("torque_friction", "N.m", "Wear-flat friction torque T_f = mu gamma a W_f / 2", |m: &mut M| &mut m.forces.torque_friction).depends_on(&POSITION),
            Variable::output("cut_delay", "s", "t_n: how long ago the surface ahead of the blades was cut (grows while the bit stops)", |m: &mut M| &mut m.forces.cut_delay).depends_on(&[]),
        ]);
        v.extend(fmi2::parameter::variables(&PARAMETERS, |m: &mut M| &mut m.params));
        v
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        self.initialize()
    }

    fn calculate_outputs(&mut self) {
        BitRockRgd::calculate_outputs(self);
    }

    fn internal_step(&self) -> f64 {
        crate::rgd::MAX_INTERNAL_STEP
    }

    fn do_step(&mut self, _time: f64, step: f64) -> Result<(), StepError> {
        self.step(step);
        self.state_is_finite().map_err(StepError::Error)
    }

    /// The surface history indexable (its length follows the blades, a parameter, so it is
    /// checked against itself, not against this configuration's).
    fn check_restored(&self, _configured: &Self) -> Result<(), String> {
        self.surface.check_lengths()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn in_initialization_mode_an_angle_set_gives_no_torque() {
        let mut unit = BitRockRgd::new(RgdParams::default()).unwrap();
        unit.motion.angle = 3.0;
        unit.motion.position = 1e-4;
        Model::calculate_outputs(&mut unit);
        assert!(unit.forces.wob > 0.0, "pressed on the flat bottom");
        assert_eq!(unit.forces.tob, 0.0);
        unit.exit_initialization().unwrap();
        assert_eq!(unit.cut_angle, 3.0);
        assert_eq!(unit.surface.furthest_angle(), 3.0);
    }

    #[test]
    fn an_angle_beyond_the_history_index_is_an_error_not_a_panic() {
        let mut unit = BitRockRgd::new(RgdParams::default()).unwrap();
        unit.motion.angle = 1e13;
        assert!(unit
            .exit_initialization()
            .unwrap_err()
            .contains("bit_angle = 10000000000000"));
        let mut unit = BitRockRgd::new(RgdParams::default()).unwrap();
        unit.exit_initialization().unwrap();
        unit.motion.speed = 1e300;
        let e = unit.do_step(0.0, 1e-4).unwrap_err();
        assert!(matches!(e, StepError::Error(m) if m.contains("RGD")));
    }
}
