//! The scenario file: one TOML document describing a drilling case end to end (rig, fluid,
//! well path, string, BHA, bit and rock, simulation settings). SI units throughout, except
//! survey angles in degrees as surveys are written. Unknown keys and missing sections are
//! refused by the parser; physically impossible values by [`Scenario::validate`], with the
//! field and the value in the message.

use std::path::Path;

use serde::{Deserialize, Serialize};

// The units' own types where the scenario says what the unit says.
pub use fmu_bha::config::Material;
pub use fmu_bha::mud_motor::MotorMode as MudMotorMode;
pub use fmu_drillstring::friction::FrictionMode;
pub use fmu_topdrive::hoist::HoistMode;
pub use fmu_topdrive::supply::DriveMode;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub meta: Meta,
    pub simulation: Simulation,
    pub rig: Rig,
    pub fluid: Fluid,
    pub well: Well,
    pub string: DrillString,
    pub bha: Bha,
    pub bit_rock: BitRockSection,
    /// The folder of the scenario file: files the scenario names are read from there.
    #[serde(skip)]
    pub dir: Option<std::path::PathBuf>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    pub name: String,
    pub description: String,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Simulated time [s].
    pub stop_time: f64,
    /// Communication step of the co-simulation [s].
    pub step: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rig {
    pub top_drive: TopDrive,
    pub hoist: Hoist,
    pub pumps: Pumps,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TopDrive {
    pub drive: DriveMode,
    /// Torsional-vibration control through the V/f drive's speed loop: `stiff` (the default),
    /// `soft_torque` or `z_torque` (docs/MODEL.md §2.7); the gains are tuned from the string.
    #[serde(default)]
    pub control: fmu_topdrive::control::ControlMode,
    /// Desired string (quill) speed [rad/s]; also sets the gear ratio n = 188.4 / speed (Appx C).
    pub speed_setpoint: f64,
    /// Motor: stator/rotor leakage and magnetizing inductance [H], resistances [Ω], inertia
    /// [kg·m²], rotor damping [N·m·s], pole pairs, supply frequency [rad/s] and line voltage [V].
    pub stator_leakage_inductance: f64,
    pub rotor_leakage_inductance: f64,
    pub magnetizing_inductance: f64,
    pub stator_resistance: f64,
    pub rotor_resistance: f64,
    pub rotor_inertia: f64,
    pub rotor_damping: f64,
    pub pole_pairs: u32,
    pub supply_frequency: f64,
    pub line_voltage: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hoist {
    pub mode: HoistMode,
    /// [m/s], downhole positive.
    pub block_velocity: f64,
    /// [N].
    pub wob_setpoint: f64,
    /// [m/s].
    pub rop_setpoint: f64,
    /// Travelling block and swivel [kg] (Table B.1).
    pub block_mass: f64,
    /// Cable and derrick [N/m] (Table B.1).
    pub cable_stiffness: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pumps {
    pub on: bool,
    /// Q(t) = mean + amplitude · sin(frequency · t) [m³/s, m³/s, rad/s] (Appx C).
    pub flow_rate_mean: f64,
    pub flow_rate_amplitude: f64,
    pub flow_rate_frequency: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Mud density [kg/m³].
    pub density: f64,
    /// Effective viscosity μ_e for the torsional viscous damping [Pa·s].
    pub viscosity: f64,
    /// Darcy–Weisbach friction factors for the pipe and annular flow [1] (α_p, α_a).
    pub pipe_friction_factor: f64,
    pub annulus_friction_factor: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurveyStation {
    /// Measured depth [m].
    pub md: f64,
    /// Inclination from vertical [deg].
    pub inclination: f64,
    /// Azimuth from north [deg].
    pub azimuth: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Well {
    /// Hole (wellbore) radius [m].
    pub hole_radius: f64,
    pub survey: Vec<SurveyStation>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StringSection {
    pub name: String,
    /// [m].
    pub length: f64,
    /// Outer and inner diameter [m].
    pub od: f64,
    pub id: f64,
    pub segments: u32,
    /// Material damping per unit length, axial [N·s/m²] and torsional [N·m·s/m] (Appx C; the
    /// thesis multiplies by the segment length).
    pub axial_damping: f64,
    pub torsional_damping: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// Omitted: `combined`, where rotation relieves the axial drag, as it does in a real well
    /// (the thesis's `separate` keeps the axial static friction of a string at rest, so a
    /// deviated string can hang on the wall while it turns; its scenarios say so).
    #[serde(default = "combined")]
    pub mode: FrictionMode,
    pub axial_static: f64,
    pub axial_kinetic: f64,
    pub rotating_static: f64,
    pub rotating_kinetic: f64,
    /// Friction in the vertical part of the well (the thesis neglects it).
    pub in_vertical: bool,
    /// Stick spring and damper of the friction element [N/m, N·s/m], and the speed below which
    /// a sliding contact sticks again [m/s] (§4.2).
    pub stick_stiffness: f64,
    pub stick_damping: f64,
    pub stick_velocity: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Agitator {
    pub enabled: bool,
    /// Force amplitude [N] and frequency [rad/s].
    pub amplitude: f64,
    pub frequency: f64,
    /// Distance of the tool behind the bit [m].
    pub distance_behind_bit: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrillString {
    pub material: Material,
    pub friction: Friction,
    pub agitator: Agitator,
    /// Sections top down.
    pub section: Vec<StringSection>,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BhaComponent {
    pub name: String,
    pub length: f64,
    pub od: f64,
    /// 0 for a solid body.
    pub id: f64,
    pub bodies: u32,
    /// Mass of the whole component [kg]; omitted: from the steel section.
    pub mass: Option<f64>,
    /// `"tube"` (the default: touches the wall at its body centres) or `"stabiliser"`
    /// (touches at its blades, `od` being the mandrel's).
    #[serde(default)]
    pub kind: ComponentKind,
    /// Stabiliser: diameter over the blades and their length, centred on the component [m].
    pub blade_od: Option<f64>,
    pub blade_length: Option<f64>,
    /// Stabiliser: contact stiffness [N/m] and damping [N·s/m] of each blade end, and the
    /// blade–rock friction; omitted: the wall's.
    pub blade_stiffness: Option<f64>,
    pub blade_damping: Option<f64>,
    pub blade_friction_static: Option<f64>,
    pub blade_friction_kinetic: Option<f64>,
    /// Sleeve: its OD and length, centred on the component, and the friction coefficient of
    /// its bearing on the mandrel (`od`).
    pub sleeve_od: Option<f64>,
    pub sleeve_length: Option<f64>,
    pub sleeve_bearing_friction: Option<f64>,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ComponentKind {
    #[default]
    Tube,
    Stabiliser,
    /// A non-rotating sleeve: touches the wall without turning with the pipe.
    Sleeve,
}

/// `[[bha.sensor]]`: a virtual downhole dynamics sub (memory gauge).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BhaSensor {
    /// Letters, digits and _.
    pub name: String,
    /// Along the BHA from the bit face [m].
    pub distance_from_bit: f64,
}

/// `[bha.fatigue]`: the S–N curve of the joints' fatigue damage, N = N_e (S_e / S_a)^m.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BhaFatigue {
    /// S_e: stress amplitude below which a cycle does no damage [Pa].
    pub endurance_limit: f64,
    /// N_e [-]
    pub cycles_at_endurance: f64,
    /// m [-]
    pub exponent: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MudMotor {
    pub mode: MudMotorMode,
    /// Relative speed [rad/s] (constant) or at the mean flow rate and no load (PDM).
    pub speed: f64,
    /// PDM: speed drop per torque [rad/(s·N·m)].
    pub speed_drop_per_torque: f64,
    /// The power section's rotor, whose nutation shakes the housing; absent: an ideal motor
    /// (the thesis).
    #[serde(default)]
    pub rotor: Option<MotorRotor>,
    /// Bent housing: the bend [deg] (absent or 0: straight, the thesis), its distance above
    /// the bit face [m] (it goes to the nearest joint inside the housing), and the toolface
    /// [deg] clockwise looking downhole from the high side (0: the bit points to the high
    /// side). The bend turns with the housing; sliding, it stays at the toolface.
    #[serde(default)]
    pub bend_angle: f64,
    #[serde(default)]
    pub bend_position: f64,
    #[serde(default)]
    pub toolface: f64,
}

/// A Moineau power section: `lobes` rotor lobes in `lobes + 1` stator lobes, the rotor axis
/// `eccentricity` off the stator's, orbiting `lobes` times per motor revolution, backward.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorRotor {
    /// [kg]
    pub mass: f64,
    /// [m]
    pub eccentricity: f64,
    pub lobes: u32,
    /// Length of the motor housing, from its top, that holds the power section [m].
    pub power_section_length: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bha {
    pub material: Material,
    /// Wall contact stiffness [N/m] and damping [N·s/m] (eq 5.15–5.18, Appx C).
    pub wall_stiffness: f64,
    pub wall_damping: f64,
    /// Contact friction static/kinetic [1].
    pub wall_friction_static: f64,
    pub wall_friction_kinetic: f64,
    /// Side force of the bit's cutting structure, turning with the bit, as a fraction of WOB
    /// [-]; absent or 0: a perfectly balanced bit (the thesis).
    #[serde(default)]
    pub bit_imbalance: f64,
    /// The mud inside and around the BHA moves with it laterally (confined-annulus added
    /// mass from fluid.density, the ODs and the hole); absent: on.
    #[serde(default = "yes")]
    pub added_mass: bool,
    /// The spin's gyroscopic moment (forward/backward whirl split); absent: on.
    #[serde(default = "yes")]
    pub gyroscopic: bool,
    /// Tubes touch the wall at their body ends instead of their centres (buckling converges
    /// with the body count; about half the internal step); absent: off, the thesis.
    #[serde(default)]
    pub contact_at_ends: bool,
    pub mud_motor: MudMotor,
    /// Components bit upward; the first is the bit.
    pub component: Vec<BhaComponent>,
    #[serde(default)]
    pub sensor: Vec<BhaSensor>,
    /// Omitted: illustrative values (100 MPa at 1e7 cycles, slope 5).
    #[serde(default)]
    pub fatigue: Option<BhaFatigue>,
}

/// `[bit_rock]`: `law` names the bit–rock unit that drives the bit (omitted: the first law
/// the registry lists, the thesis's); every other key is one of that unit's parameters by its
/// FMU name (docs/PARAMETERS.md). The unit's registry entry reads and checks them
/// (`units.rs`), so nothing here knows any law's constants.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct BitRockSection {
    pub law: Option<String>,
    #[serde(flatten)]
    pub keys: toml::Table,
}

impl BitRockSection {
    /// Older scenario spellings of parameter names, still read: `off_bottom` is every law's
    /// `initial_gap`.
    pub const ALIASES: [(&'static str, &'static str); 1] = [("off_bottom", "initial_gap")];

    /// The parameter a key of the section sets.
    pub fn parameter(key: &str) -> &str {
        Self::ALIASES
            .iter()
            .find(|(old, _)| *old == key)
            .map_or(key, |(_, name)| name)
    }

    /// The gap between bit and hole bottom at the start [m] (`initial_gap`, a parameter of
    /// every law; 0 unless given; a value that is not a number is the law's to refuse).
    pub fn initial_gap(&self) -> f64 {
        self.keys
            .iter()
            .find(|(k, _)| Self::parameter(k) == "initial_gap")
            .and_then(|(_, v)| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
            .unwrap_or(0.0)
    }
}

/// Collects "field = value: why" problems, so one run reports all of them.
struct Checker(Vec<String>);

impl Checker {
    fn positive(&mut self, field: impl AsRef<str>, value: f64) {
        if !(value > 0.0 && value.is_finite()) {
            self.0.push(format!(
                "{} = {value}: must be a positive number",
                field.as_ref()
            ));
        }
    }
    fn non_negative(&mut self, field: impl AsRef<str>, value: f64) {
        if !(value >= 0.0 && value.is_finite()) {
            self.0.push(format!(
                "{} = {value}: must be zero or positive",
                field.as_ref()
            ));
        }
    }
    fn finite(&mut self, field: impl AsRef<str>, value: f64) {
        if !value.is_finite() {
            self.0.push(format!(
                "{} = {value}: must be a finite number",
                field.as_ref()
            ));
        }
    }
    fn that(&mut self, ok: bool, message: impl FnOnce() -> String) {
        if !ok {
            self.0.push(message());
        }
    }
    /// A stabiliser's blades or a sleeve (`what`_od, `what`_length, where given): wider than
    /// the tube it sits on, inside the hole, no longer than the component.
    fn ring(
        &mut self,
        at: &str,
        what: &str,
        (od, length): (Option<f64>, Option<f64>),
        (tube_od, tube_length): (f64, f64),
        hole_radius: f64,
    ) {
        if let Some(d) = od {
            self.that(d > tube_od && d < 2.0 * hole_radius, || {
                format!(
                    "{at}.{what}_od = {d} must be > od = {tube_od} and < the hole's diameter {}",
                    2.0 * hole_radius
                )
            });
        }
        if let Some(l) = length {
            self.that(l > 0.0 && l <= tube_length, || {
                format!("{at}.{what}_length = {l} must be > 0 and ≤ length = {tube_length}")
            });
        }
    }
    /// A string section or BHA component: a tube that must be real and fit the hole.
    fn tube(&mut self, at: &str, (length, od, id): (f64, f64, f64), hole_radius: f64) {
        self.positive(format!("{at}.length"), length);
        self.positive(format!("{at}.od"), od);
        self.non_negative(format!("{at}.id"), id);
        self.that(od > id, || {
            format!("{at}.od = {od} must be greater than id = {id}")
        });
        self.that(od < 2.0 * hole_radius, || {
            format!(
                "{at}.od = {od} does not fit the hole (diameter {})",
                2.0 * hole_radius
            )
        });
    }
    fn material(&mut self, at: &str, m: &Material) {
        self.positive(format!("{at}.young_modulus"), m.youngs_modulus);
        self.positive(format!("{at}.shear_modulus"), m.shear_modulus);
        self.positive(format!("{at}.density"), m.density);
        self.that((0.0..0.5).contains(&m.poisson_ratio), || {
            format!(
                "{at}.poisson_ratio = {}: must be in [0, 0.5)",
                m.poisson_ratio
            )
        });
    }
}

impl Scenario {
    /// Read a scenario file and check what the scenario itself knows (tests; a run also
    /// asks the units: `units::checked`).
    #[cfg(test)]
    pub fn load(path: &Path) -> Result<Scenario, String> {
        let s = Self::read_file(path, &[])?;
        report(s.problems()).map_err(|e| format!("scenario {}: {e}", path.display()))?;
        Ok(s)
    }

    /// Read a scenario file without checking its values (its structure is checked).
    pub fn read_file(path: &Path, overrides: &[String]) -> Result<Scenario, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read scenario {}: {e}", path.display()))?;
        let mut s = Self::read(&text, overrides)
            .map_err(|e| format!("scenario {}: {e}", path.display()))?;
        s.dir = path.parent().map(Path::to_path_buf);
        Ok(s)
    }

    pub fn parse(text: &str) -> Result<Scenario, String> {
        Self::parse_with(text, &[])
    }

    pub fn parse_with(text: &str, overrides: &[String]) -> Result<Scenario, String> {
        let s = Self::read(text, overrides)?;
        report(s.problems())?;
        Ok(s)
    }

    /// Parse with `key.path=value` overrides (`--with`, e.g. `rig.top_drive.drive=vfd`) put
    /// into the TOML before it is read, so an override is checked like the file's own value.
    /// The value is read as TOML (a number, a boolean) and otherwise taken as a string.
    pub fn read(text: &str, overrides: &[String]) -> Result<Scenario, String> {
        let mut doc: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
        for o in overrides {
            let (path, value) = o
                .split_once('=')
                .ok_or_else(|| format!("--with {o}: expected key.path=value"))?;
            let value = value.trim();
            let parsed = toml::from_str::<toml::Table>(&format!("v = {value}"))
                .ok()
                .and_then(|mut t| t.remove("v"))
                .unwrap_or_else(|| toml::Value::String(value.to_string()));
            let keys: Vec<&str> = path.trim().split('.').collect();
            let (last, tables) = keys
                .split_last()
                .ok_or_else(|| format!("--with {o}: no key"))?;
            let mut table = &mut doc;
            for (i, k) in tables.iter().enumerate() {
                table = table
                    .get_mut(*k)
                    .and_then(toml::Value::as_table_mut)
                    .ok_or_else(|| {
                        format!(
                            "--with {o}: the scenario has no table [{}]",
                            keys[..=i].join(".")
                        )
                    })?;
            }
            table.insert(last.to_string(), parsed);
        }
        let scenario: Scenario = toml::Value::Table(doc)
            .try_into()
            .map_err(|e: toml::de::Error| e.to_string())?;
        Ok(scenario)
    }

    /// Measured depth of the bit at the start: string plus BHA [m].
    pub fn bit_depth(&self) -> f64 {
        self.string.section.iter().map(|s| s.length).sum::<f64>()
            + self.bha.component.iter().map(|c| c.length).sum::<f64>()
    }

    /// What is wrong with the scenario that no unit is asked about (the units' own checks of
    /// their parts are the registry's: `units::problems`).
    pub fn problems(&self) -> Vec<String> {
        let mut c = Checker(Vec::new());
        c.positive("simulation.stop_time", self.simulation.stop_time);
        c.positive("simulation.step", self.simulation.step);
        c.that(self.simulation.step <= self.simulation.stop_time, || {
            format!(
                "simulation.step = {} is longer than simulation.stop_time = {}",
                self.simulation.step, self.simulation.stop_time
            )
        });
        if self.simulation.step > 0.0 && self.simulation.step <= self.simulation.stop_time {
            let length = master::algorithm::check_run_length(
                self.simulation.step,
                self.simulation.stop_time,
            );
            c.that(length.is_ok(), || {
                format!("simulation: {}", length.clone().err().unwrap_or_default())
            });
        }

        let td = &self.rig.top_drive;
        c.positive("rig.top_drive.speed_setpoint", td.speed_setpoint);
        c.that(
            td.control == fmu_topdrive::control::ControlMode::Stiff || td.drive == DriveMode::VariableFrequency,
            || {
                format!(
                    "rig.top_drive.control = \"{}\" acts through the V/f drive's speed loop: needs drive = \"vfd\"",
                    spelled(&td.control)
                )
            },
        );
        c.that(td.pole_pairs >= 1, || {
            format!(
                "rig.top_drive.pole_pairs = {}: must be at least 1",
                td.pole_pairs
            )
        });

        let h = &self.rig.hoist;
        c.finite("rig.hoist.block_velocity", h.block_velocity);
        c.non_negative("rig.hoist.wob_setpoint", h.wob_setpoint);
        c.non_negative("rig.hoist.rop_setpoint", h.rop_setpoint);

        let p = &self.rig.pumps;
        c.that(p.flow_rate_amplitude <= p.flow_rate_mean, || {
            format!("rig.pumps.flow_rate_amplitude = {} exceeds flow_rate_mean = {}: the pumps would run backwards", p.flow_rate_amplitude, p.flow_rate_mean)
        });

        let w = &self.well;
        c.that(w.survey.len() >= 2, || {
            format!(
                "well.survey has {} stations: at least 2 are needed",
                w.survey.len()
            )
        });
        for (i, s) in w.survey.iter().enumerate() {
            c.non_negative(format!("well.survey[{i}].md"), s.md);
            c.that((0.0..=180.0).contains(&s.inclination), || {
                format!(
                    "well.survey[{i}].inclination = {}: must be in [0, 180] degrees",
                    s.inclination
                )
            });
            c.that((0.0..360.0).contains(&s.azimuth), || {
                format!(
                    "well.survey[{i}].azimuth = {}: must be in [0, 360) degrees",
                    s.azimuth
                )
            });
            if i > 0 {
                let prev = w.survey[i - 1].md;
                c.that(s.md > prev, || format!("well.survey[{i}].md = {}: measured depth must increase (previous station {prev})", s.md));
            }
        }

        let s = &self.string;
        c.material("string.material", &s.material);
        let f = &s.friction;
        c.that(f.axial_kinetic <= f.axial_static, || {
            format!(
                "string.friction.axial_kinetic = {} exceeds axial_static = {}",
                f.axial_kinetic, f.axial_static
            )
        });
        c.that(f.rotating_kinetic <= f.rotating_static, || {
            format!(
                "string.friction.rotating_kinetic = {} exceeds rotating_static = {}",
                f.rotating_kinetic, f.rotating_static
            )
        });
        c.that(!s.section.is_empty(), || {
            "string.section: at least one section is needed".into()
        });
        for (i, sec) in s.section.iter().enumerate() {
            let at = format!("string.section[{i}] ({})", sec.name);
            c.tube(&at, (sec.length, sec.od, sec.id), w.hole_radius);
            c.that(sec.segments >= 1, || {
                format!("{at}.segments = {}: at least 1", sec.segments)
            });
            c.non_negative(format!("{at}.axial_damping"), sec.axial_damping);
            c.non_negative(format!("{at}.torsional_damping"), sec.torsional_damping);
        }

        let b = &self.bha;
        c.material("bha.material", &b.material);
        c.that(b.wall_friction_kinetic <= b.wall_friction_static, || {
            format!(
                "bha.wall_friction_kinetic = {} exceeds wall_friction_static = {}",
                b.wall_friction_kinetic, b.wall_friction_static
            )
        });
        c.non_negative(
            "bha.mud_motor.speed_drop_per_torque",
            b.mud_motor.speed_drop_per_torque,
        );
        let bend = b.mud_motor.bend_angle;
        c.that(bend.is_finite() && (0.0..=5.7).contains(&bend), || {
            format!("bha.mud_motor.bend_angle = {bend} must be in [0, 5.7] deg")
        });
        if bend > 0.0 {
            let (lo, hi) = match (b.component.first(), b.component.get(1)) {
                (Some(bit), Some(h)) => (bit.length, bit.length + h.length),
                _ => (0.0, 0.0),
            };
            let at = b.mud_motor.bend_position;
            c.that(at > lo && at <= hi, || {
                format!("bha.mud_motor.bend_position = {at} must be in ({lo}, {hi}] m above the bit face: inside the motor housing (the second component)")
            });
            c.finite("bha.mud_motor.toolface", b.mud_motor.toolface);
        }
        if let Some(r) = &b.mud_motor.rotor {
            c.non_negative("bha.mud_motor.rotor.eccentricity", r.eccentricity);
            c.that(r.lobes >= 1, || {
                "bha.mud_motor.rotor.lobes = 0: must be ≥ 1".into()
            });
            // The rotor pushes the housing bodies whose centres lie in the power section.
            let (housing, half_body) = b.component.get(1).map_or((0.0, 0.0), |h| {
                (h.length, 0.5 * h.length / f64::from(h.bodies.max(1)))
            });
            c.that(
                r.power_section_length >= half_body
                    && r.power_section_length > 0.0
                    && r.power_section_length <= housing,
                || {
                    format!(
                        "bha.mud_motor.rotor.power_section_length = {} must be in [{half_body}, {housing}] m: from half a body to the whole of the motor housing (the second component)",
                        r.power_section_length
                    )
                },
            );
            c.that(b.mud_motor.mode != MudMotorMode::None, || {
                "bha.mud_motor.rotor: a power section needs a motor (mode is \"none\")".into()
            });
        }
        c.that(!b.component.is_empty(), || {
            "bha.component: at least the bit is needed".into()
        });
        for (i, comp) in b.component.iter().enumerate() {
            let at = format!("bha.component[{i}] ({})", comp.name);
            c.tube(&at, (comp.length, comp.od, comp.id), w.hole_radius);
            c.that(comp.bodies >= 1, || {
                format!("{at}.bodies = {}: at least 1", comp.bodies)
            });
            if let Some(m) = comp.mass {
                c.positive(format!("{at}.mass"), m);
            }
            let blade_keys = [
                ("blade_od", comp.blade_od),
                ("blade_length", comp.blade_length),
                ("blade_stiffness", comp.blade_stiffness),
                ("blade_damping", comp.blade_damping),
                ("blade_friction_static", comp.blade_friction_static),
                ("blade_friction_kinetic", comp.blade_friction_kinetic),
            ];
            let sleeve_keys = [
                ("sleeve_od", comp.sleeve_od),
                ("sleeve_length", comp.sleeve_length),
                ("sleeve_bearing_friction", comp.sleeve_bearing_friction),
            ];
            if comp.kind != ComponentKind::Stabiliser {
                for (key, v) in blade_keys {
                    c.that(v.is_none(), || {
                        format!("{at}.{key}: only a kind = \"stabiliser\" has blades")
                    });
                }
            }
            if comp.kind != ComponentKind::Sleeve {
                for (key, v) in sleeve_keys {
                    c.that(v.is_none(), || {
                        format!("{at}.{key}: only a kind = \"sleeve\" has a sleeve")
                    });
                }
            }
            match comp.kind {
                ComponentKind::Tube => {}
                ComponentKind::Sleeve => {
                    let (od, length, mu) = (
                        comp.sleeve_od,
                        comp.sleeve_length,
                        comp.sleeve_bearing_friction,
                    );
                    c.that(od.is_some() && length.is_some() && mu.is_some(), || {
                        format!("{at}: a sleeve needs sleeve_od, sleeve_length and sleeve_bearing_friction")
                    });
                    c.ring(
                        &at,
                        "sleeve",
                        (od, length),
                        (comp.od, comp.length),
                        w.hole_radius,
                    );
                    if let Some(mu) = mu {
                        c.non_negative(format!("{at}.sleeve_bearing_friction"), mu);
                    }
                }
                ComponentKind::Stabiliser => {
                    let (od, length) = (comp.blade_od, comp.blade_length);
                    c.that(od.is_some() && length.is_some(), || {
                        format!("{at}: a stabiliser needs blade_od and blade_length")
                    });
                    c.ring(
                        &at,
                        "blade",
                        (od, length),
                        (comp.od, comp.length),
                        w.hole_radius,
                    );
                    for (key, v) in &blade_keys[2..] {
                        if let Some(v) = v {
                            c.non_negative(format!("{at}.{key}"), *v);
                        }
                    }
                }
            }
        }
        let bha_length: f64 = b.component.iter().map(|x| x.length).sum();
        for (i, sensor) in b.sensor.iter().enumerate() {
            let at = format!("bha.sensor[{i}] ({})", sensor.name);
            let ident = sensor
                .name
                .chars()
                .next()
                .is_some_and(|ch| ch.is_ascii_alphabetic())
                && sensor
                    .name
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || ch == '_');
            c.that(ident, || {
                format!("{at}.name: must be an identifier (letters, digits, _)")
            });
            let d = sensor.distance_from_bit;
            c.that(d.is_finite() && (0.0..=bha_length).contains(&d), || {
                format!("{at}.distance_from_bit = {d} must be in [0, {bha_length}] m (the BHA)")
            });
        }
        if let Some(f) = &b.fatigue {
            c.positive("bha.fatigue.endurance_limit", f.endurance_limit);
            c.positive("bha.fatigue.cycles_at_endurance", f.cycles_at_endurance);
            c.positive("bha.fatigue.exponent", f.exponent);
        }

        let off_bottom = self.bit_rock.initial_gap();

        if let Some(last) = w.survey.last() {
            let depth = self.bit_depth() + off_bottom;
            c.that(depth <= last.md + 1e-6, || {
                format!(
                    "well.survey ends at md = {} but the string and BHA reach {depth:.2} m",
                    last.md
                )
            });
        }
        c.0
    }
}

/// A scenario's enum in snake_case, as a file may spell it (the units' enums serialise as
/// their variant names, `ConstantSpeed`, and read the file's `constant_speed` as an alias).
pub fn spelled(value: &impl Serialize) -> String {
    let name = serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| "?".into());
    let mut out = String::new();
    for (i, ch) in name.chars().enumerate() {
        if ch.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(ch.to_ascii_lowercase());
    }
    out
}

fn combined() -> FrictionMode {
    FrictionMode::Combined
}

/// One message for every problem found, or none.
pub fn report(problems: Vec<String>) -> Result<(), String> {
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} problem(s):\n  {}",
            problems.len(),
            problems.join("\n  ")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEFAULT: &str = include_str!("../../scenarios/septimus-horizontal.toml");

    #[test]
    fn the_default_scenario_is_valid() {
        let s = Scenario::parse(DEFAULT).unwrap();
        assert_eq!(
            s.string.section.iter().map(|s| s.segments).sum::<u32>(),
            45,
            "Table 5.2"
        );
        assert_eq!(
            s.bha.component.iter().map(|c| c.bodies).sum::<u32>(),
            35,
            "Table 5.3"
        );
        assert!((s.bha.component.iter().map(|c| c.length).sum::<f64>() - 56.2).abs() < 1e-9);
    }

    #[test]
    fn od_not_above_id_is_refused_by_name() {
        let e = broken("od = 0.132\nid = 0.060", "od = 0.05\nid = 0.060");
        assert!(
            e.contains(
                "string.section[2] (HWDP vertical).od = 0.05 must be greater than id = 0.06"
            ),
            "{e}"
        );
    }

    #[test]
    fn negative_length_is_refused_by_name() {
        let e = broken("length = 1300.0", "length = -1300.0");
        assert!(
            e.contains("string.section[1] (DP vertical).length = -1300"),
            "{e}"
        );
    }

    #[test]
    fn unknown_key_is_refused_by_name() {
        let e = broken("[rig.pumps]\n", "[rig.pumps]\nflow_rat = 1.0\n");
        assert!(e.contains("unknown field `flow_rat`"), "{e}");
    }

    #[test]
    fn missing_section_is_refused_by_name() {
        let start = DEFAULT.find("[fluid]").unwrap();
        let end = DEFAULT[start..].find("\n[").unwrap() + start + 1;
        let text = format!("{}{}", &DEFAULT[..start], &DEFAULT[end..]);
        let e = Scenario::parse(&text).unwrap_err();
        assert!(e.contains("missing field `fluid`"), "{e}");
    }

    #[test]
    fn a_power_section_longer_than_the_housing_or_without_a_motor_is_refused() {
        let e = broken("power_section_length = 4.0", "power_section_length = 9.0");
        assert!(
            e.contains("bha.mud_motor.rotor.power_section_length = 9 must be in [0.5, 8] m"),
            "{e}"
        );
        let e = broken("mode = \"constant_speed\"", "mode = \"none\"");
        assert!(
            e.contains("bha.mud_motor.rotor: a power section needs a motor"),
            "{e}"
        );
    }

    fn broken(from: &str, to: &str) -> String {
        assert!(DEFAULT.contains(from), "{from}");
        Scenario::parse(&DEFAULT.replacen(from, to, 1)).unwrap_err()
    }

    #[test]
    fn survey_md_must_increase() {
        let e = broken("md = 1720.0", "md = 0.0");
        assert!(
            e.contains("well.survey[1].md = 0: measured depth must increase"),
            "{e}"
        );
    }

    #[test]
    fn with_overrides_are_read_and_checked_like_the_files_own_values() {
        use fmu_topdrive::control::ControlMode;
        const VERTICAL: &str = include_str!("../../scenarios/vertical-stick-slip.toml");
        let s = Scenario::parse_with(
            VERTICAL,
            &[
                "rig.top_drive.drive=vfd".into(),
                "rig.top_drive.control=z_torque".into(),
                "simulation.stop_time=7".into(),
            ],
        )
        .expect("valid");
        assert_eq!(s.rig.top_drive.drive, DriveMode::VariableFrequency);
        assert_eq!(s.rig.top_drive.control, ControlMode::ZTorque);
        assert_eq!(s.simulation.stop_time, 7.0);
        // The file's own drive is direct-on-line: a mitigating mode is refused, naming both.
        let e = Scenario::parse_with(VERTICAL, &["rig.top_drive.control=soft_torque".into()])
            .unwrap_err();
        assert!(
            e.contains("rig.top_drive.control = \"soft_torque\"") && e.contains("drive = \"vfd\""),
            "{e}"
        );
        let e =
            Scenario::parse_with(VERTICAL, &["rig.top_drive.control=gentle".into()]).unwrap_err();
        assert!(e.contains("gentle"), "{e}");
        let e = Scenario::parse_with(VERTICAL, &["rig.topdrive.drive=vfd".into()]).unwrap_err();
        assert!(e.contains("no table [rig.topdrive]"), "{e}");
        let e = Scenario::parse_with(VERTICAL, &["rig.top_drive.drive".into()]).unwrap_err();
        assert!(e.contains("expected key.path=value"), "{e}");
    }

    #[test]
    fn zero_segments_are_refused() {
        let e = broken("segments = 6", "segments = 0");
        assert!(e.contains("(DP vertical).segments = 0"), "{e}");
    }
}
