//! The table bit–rock FMU adapter: the variable table and the glue to [`BitRockTable`].
//! Nothing else. The ports are bitrock's (docs/PORTS.md §2, §6), optional ones included, with
//! the names, units, causalities and dependencies `bitrock.fmu` declares, so this unit can take
//! the place of either of the other two bit–rock units.

use fmi2::{Implausible, Model, Plausible, StepError, UnitInfo, Variable};

use crate::table::{BitRockTable, TableParams, PARAMETERS};

/// What a real bit can see; outside, a step returns fmi2Warning naming the output (the
/// bounds of `bitrock.fmu`: ten times the largest bit rating in WOB, ten times a big bit's
/// stall torque, several times the fastest drilling).
#[rustfmt::skip]
const PLAUSIBLE: [Plausible<BitRockTable>; 3] = [
    Plausible { variable: "bit_force", unit: "N", min: -2e6, max: 2e6, value: |m| m.forces.wob },
    Plausible { variable: "bit_torque", unit: "N.m", min: -2e5, max: 2e5, value: |m| m.forces.tob },
    Plausible { variable: "rop", unit: "m/s", min: 0.0, max: 0.1, value: |m| m.forces.rop },
];

impl Model for BitRockTable {
    type Config = TableParams;

    const INFO: UnitInfo = UnitInfo {
        model_name: "bitrock_table",
        model_identifier: "bitrock_table",
        description: "Bit-rock interaction from a measured bit-performance table (ROP and TOB over WOB x rotary speed, bilinear): WOB from the rock contact, torque on bit, rate of penetration, hole depth",
        default_start: 0.0,
        default_stop: 10.0,
        default_step: 1e-4,
    };

    fn new(config: &TableParams) -> Result<Self, String> {
        BitRockTable::new(config.clone())
    }

    #[rustfmt::skip]
    fn variables(_config: &TableParams) -> Vec<Variable<Self>> {
        type M = BitRockTable;
        // bitrock.fmu's dependencies, kept although no output here depends on the angle (the
        // table law has no bottom-hole profile): a unit that replaces another declares what
        // the master already plans for.
        use fmi2::port::{bit_motion_inputs, expansion_outputs, BITROCK_BIT as BIT, BIT_MOTION as MOTION, FORCE, TORQUE};
        let mut v = bit_motion_inputs(|m: &mut M| &mut m.motion, Some(|m: &mut M| &mut m.motion_time));
        v.extend([
            BIT.row(&FORCE, "Weight on bit (WOB): axial force of the rock on the bit, positive in compression; rock_stiffness penetration + rock_damping penetration rate", |m: &mut M| &mut m.forces.wob),
            BIT.row(&TORQUE, "Torque on bit (TOB), positive when it resists clockwise rotation: the table's TOB at (WOB, |speed|) with the sign of the speed, to 0 below regularisation_speed", |m: &mut M| &mut m.forces.tob),
            Variable::output("rop", "m/s", "Rate of penetration: the table's ROP at (WOB, speed) while turning forward, >= 0", |m: &mut M| &mut m.forces.rop).depends_on(&MOTION),
            Variable::output("depth_of_cut", "m", "Depth of cut per revolution, 2 pi ROP / bit speed", |m: &mut M| &mut m.forces.depth_of_cut).depends_on(&MOTION),
            Variable::output("hole_depth", "m", "Measured depth of the hole bottom", |m: &mut M| &mut m.hole_depth),
            Variable::output("penetration", "m", "Penetration of the bit into the rock spring; negative while off bottom", |m: &mut M| &mut m.forces.penetration).depends_on(&MOTION),
            Variable::output("mse", "Pa", "Mechanical specific energy WOB/A + speed TOB/(A ROP); 0 while not drilling", |m: &mut M| &mut m.forces.mse).depends_on(&MOTION),
            Variable::boolean_output("on_bottom", "The bit presses on the rock", |m: &mut M| &mut m.forces.on_bottom).depends_on(&MOTION),
            Variable::boolean_output("outside_table", "On bottom with the WOB or |speed| outside the bit-performance table's grid, where it is held at its edge", |m: &mut M| &mut m.forces.outside_table).depends_on(&MOTION),
        ]);
        v.extend(expansion_outputs(|m: &mut M| &mut m.linearisation));
        v.extend(fmi2::parameter::variables(&PARAMETERS, |m: &mut M| &mut m.params));
        v
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        self.params.validate()?;
        self.hole_depth = self.params.initial_hole_depth;
        Ok(())
    }

    fn set_start_time(&mut self, start: f64) {
        self.time = start;
    }

    fn calculate_outputs(&mut self) {
        self.update_outputs();
    }

    fn internal_step(&self) -> f64 {
        crate::table::internal_step(&self.params)
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError> {
        // The master's clock, not a sum of steps: the reference time must match the other side's.
        self.time = time;
        self.step(step);
        self.state_is_finite().map_err(StepError::Error)
    }

    fn implausible(&self) -> Option<Implausible> {
        Plausible::first_outside(&PLAUSIBLE, self)
    }

    /// The table the state carries is one the step can read (its lengths index the
    /// interpolation, its axes must increase): a damaged state is refused, not stepped into a
    /// panic. The state holds its own table, so it is checked against itself.
    fn check_restored(&self, _configured: &Self) -> Result<(), String> {
        self.params.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::model::Causality;

    /// The port variables and their declarations, compared with `bitrock.fmu`'s own table: the
    /// same names, units, causalities and dependencies for every port variable of
    /// docs/PORTS.md §2 and §6 (and the extra outputs both units have).
    /// The unit of a Real variable, None for another type.
    fn unit<M>(v: &Variable<M>) -> Option<&'static str> {
        match v.value {
            fmi2::Value::Real { unit, .. } => Some(unit),
            _ => None,
        }
    }

    /// The port variables and their declarations, compared with `bitrock.fmu`'s own table: the
    /// same names, types, units, causalities, variabilities and dependencies for every port
    /// variable of docs/PORTS.md §2 and §6 and for the other outputs both units have.
    #[test]
    fn the_ports_are_bitrock_s() {
        let ours = BitRockTable::variables(&TableParams::default());
        let theirs = fmu_bitrock::BitRock::variables(&fmu_bitrock::BitRockParams::default());
        let mut compared = Vec::new();
        for t in theirs
            .iter()
            .filter(|t| t.causality != Causality::Parameter)
        {
            let Some(o) = ours.iter().find(|o| o.name == t.name) else {
                continue;
            };
            assert_eq!(unit(o), unit(t), "{}", t.name);
            assert_eq!(o.causality, t.causality, "{}", t.name);
            assert_eq!(o.variability, t.variability, "{}", t.name);
            assert_eq!(o.depends_on, t.depends_on, "{}", t.name);
            compared.push(t.name.as_str());
        }
        let missing: Vec<&str> = theirs
            .iter()
            .filter(|t| t.causality != Causality::Parameter)
            .map(|t| t.name.as_str())
            .filter(|n| !compared.contains(n))
            .collect();
        // The thesis law splits its torque; a table does not.
        assert_eq!(missing, ["torque_friction", "torque_cutting"]);
        assert!(compared.len() >= 22, "{compared:?}");
        // The parameters the laws share have the same units.
        for name in [
            "bit_radius",
            "rock_stiffness",
            "rock_damping",
            "initial_gap",
            "initial_hole_depth",
        ] {
            let o = ours.iter().find(|v| v.name == name).unwrap();
            let t = theirs.iter().find(|v| v.name == name).unwrap();
            assert_eq!((unit(o), o.causality), (unit(t), t.causality), "{name}");
        }
    }

    #[test]
    fn a_non_finite_state_is_an_error_naming_it() {
        let mut unit = BitRockTable::new(TableParams::default()).unwrap();
        unit.exit_initialization().unwrap();
        unit.motion.position = 1e-4;
        unit.motion.speed = f64::NAN;
        let e = unit.do_step(0.0, 1e-4).unwrap_err();
        assert!(
            matches!(&e, StepError::Error(m) if m.contains("torque on bit became NaN")),
            "{e:?}"
        );
    }
}
