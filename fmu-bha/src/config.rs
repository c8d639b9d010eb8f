//! What a BHA is made of. `Default` is the thesis's horizontal-well BHA (Table 5.3, Appx C
//! "3D segment constants", "Contact spring-damper constants", §4.2/§4.6.2 friction).

use fmi2::Shortest;
use serde::{Deserialize, Serialize};

use crate::fatigue::SnCurve;
use crate::mud_motor::MudMotorConfig;
pub use crate::sensor::SensorSpec;
use crate::wall::WallParams;
use crate::BhaError;
use stick_slip::FrictionParams;

/// One component of the BHA, listed bit upward.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Component {
    /// e.g. "bit", "motor housing", "collars".
    pub name: String,
    /// [m]
    #[serde(deserialize_with = "quantity::de::length")]
    pub length: f64,
    /// Number of rigid bodies it is split into.
    pub bodies: usize,
    /// [m]
    #[serde(deserialize_with = "quantity::de::length")]
    pub outer_diameter: f64,
    /// [m], 0 for solid.
    #[serde(deserialize_with = "quantity::de::length")]
    pub inner_diameter: f64,
    /// Total mass when not ρ·A·L (the bit) [kg].
    #[serde(default, deserialize_with = "quantity::de::optional::mass")]
    pub mass: Option<f64>,
    /// A plain tube, or a stabiliser whose blades touch the wall.
    #[serde(default)]
    pub kind: ComponentKind,
}

/// What touches the wall. A tube touches at its body centres (eq 5.15); a stabiliser at its
/// blades (see [`crate::contact`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub enum ComponentKind {
    #[default]
    #[serde(alias = "tube")]
    Tube,
    #[serde(alias = "stabiliser")]
    Stabiliser(Blades),
    /// A non-rotating sleeve (a drill-pipe protector, a steering pad): it touches the wall
    /// without turning with the pipe, so it carries side force with little torque.
    #[serde(alias = "sleeve")]
    Sleeve(Sleeve),
}

/// A sleeve centred on its component, riding on the mandrel (`outer_diameter`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sleeve {
    /// Outer diameter and length [m].
    #[serde(deserialize_with = "quantity::de::length")]
    pub diameter: f64,
    #[serde(deserialize_with = "quantity::de::length")]
    pub length: f64,
    /// Friction coefficient of the bearing between sleeve and mandrel [-].
    pub bearing_friction: f64,
}

/// A stabiliser's blades: centred on the component, `outer_diameter` being the mandrel's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Blades {
    /// Diameter over the blades [m] (in gauge: the hole's; under gauge: less).
    #[serde(deserialize_with = "quantity::de::length")]
    pub diameter: f64,
    /// Length of the blades along the component [m], ≤ its length.
    #[serde(deserialize_with = "quantity::de::length")]
    pub length: f64,
    /// Contact stiffness and damping of each blade end; `None`: the wall's.
    pub stiffness: Option<f64>,
    pub damping: Option<f64>,
    /// Blade–rock friction, tangential and axial alike; `None`: the wall's coefficients.
    pub static_friction: Option<f64>,
    pub kinetic_friction: Option<f64>,
}

impl Blades {
    /// Blades of the given diameter and length with the wall's contact and friction.
    pub fn new(diameter: f64, length: f64) -> Self {
        Blades {
            diameter,
            length,
            stiffness: None,
            damping: None,
            static_friction: None,
            kinetic_friction: None,
        }
    }
}

impl Component {
    pub fn new(
        name: &str,
        length: f64,
        bodies: usize,
        outer_diameter: f64,
        inner_diameter: f64,
    ) -> Self {
        Component {
            name: name.into(),
            length,
            bodies,
            outer_diameter,
            inner_diameter,
            mass: None,
            kind: ComponentKind::Tube,
        }
    }
}

/// Steel (Appx C "Material properties"); also the scenario's `[string.material]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// E [Pa]
    #[serde(deserialize_with = "quantity::de::pressure")]
    pub youngs_modulus: f64,
    /// G [Pa]
    #[serde(deserialize_with = "quantity::de::pressure")]
    pub shear_modulus: f64,
    /// ρ [kg/m³]
    #[serde(deserialize_with = "quantity::de::density")]
    pub density: f64,
    /// ν [-] (only in the shear coefficient)
    pub poisson_ratio: f64,
}

/// Wall friction: separate tangential/axial elements (thesis) or one combined element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrictionMode {
    Off,
    /// Thesis: tangential (whirl) and axial friction as two independent elements.
    Separate,
    /// One 2-D element on the resultant slip velocity of the contact point (uses the
    /// tangential coefficients): rotation reduces axial drag.
    Combined,
}

/// How the top of the BHA is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TopBoundary {
    /// Joined to the drill-string port: axial and torsional springs to `top_*`, lateral
    /// position and bending held by parasitic spring-dampers.
    Port,
    /// Nothing attached (test rigs: the rolling shaft).
    Free,
}

/// The top connection. Stiffnesses left `None` are those of the top body's upper half (a
/// half-length boundary joint, i.e. double the body's own stiffness), the choice that puts the
/// clamp where beam theory has it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TopConnection {
    pub boundary: TopBoundary,
    /// [N/m]
    pub axial_stiffness: Option<f64>,
    /// [N·s/m]
    pub axial_damping: f64,
    /// [N·m/rad]
    pub torsional_stiffness: Option<f64>,
    /// [N·m·s/rad]
    pub torsional_damping: f64,
    /// Parasitic lateral spring [N/m] and damper [N·s/m].
    pub lateral_stiffness: Option<f64>,
    pub lateral_damping: f64,
    /// Parasitic bending spring [N·m/rad] and damper [N·m·s/rad].
    pub bending_stiffness: Option<f64>,
    pub bending_damping: f64,
}

impl Default for TopConnection {
    fn default() -> Self {
        TopConnection {
            boundary: TopBoundary::Port,
            axial_stiffness: None,
            axial_damping: 1e4,
            torsional_stiffness: None,
            torsional_damping: 500.0,
            lateral_stiffness: None,
            lateral_damping: 1e4,
            bending_stiffness: None,
            bending_damping: 500.0,
        }
    }
}

/// A named output point, a distance behind the bit face.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    pub name: String,
    /// [m]
    #[serde(deserialize_with = "quantity::de::length")]
    pub distance_behind_bit: f64,
}

/// Everything the BHA unit is built from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Bit upward. The first is the bit; with a motor the second is the motor housing.
    pub components: Vec<Component>,
    pub material: Material,
    /// [m]
    #[serde(deserialize_with = "quantity::de::length")]
    pub wellbore_radius: f64,
    /// Hole inclination at the bit [rad]: 0 vertical, π/2 horizontal.
    #[serde(deserialize_with = "quantity::de::angle")]
    pub inclination: f64,
    /// [m/s²]
    #[serde(deserialize_with = "quantity::de::acceleration")]
    pub gravity: f64,
    /// Weight in mud / weight in air [-] (Appx C uses 0.85 for the string).
    pub buoyancy_factor: f64,
    /// Mud density [kg/m³]: the fluid's added mass (the default, 1179, is the 0.85 buoyancy
    /// factor's mud in 7860 kg/m³ steel).
    #[serde(default = "default_fluid_density")]
    #[serde(deserialize_with = "quantity::de::density")]
    pub fluid_density: f64,
    /// The mud inside and around each body moves with it laterally (confined-annulus added
    /// mass, [`crate::body::BodyProps::with_fluid`]). Off in the thesis.
    #[serde(default)]
    pub added_mass: bool,
    /// The spin's gyroscopic moment ω × Iω in Euler's equation (thesis eq 5.7): it splits each
    /// bending mode into forward and backward whirl. On in the thesis; off for comparison.
    #[serde(default = "yes")]
    pub gyroscopic: bool,
    /// Joint dampers, translational [N·s/m] and rotational [N·m·s/rad] (Appx C 1e4, 500).
    pub joint_damping: f64,
    pub joint_rotational_damping: f64,
    /// Fluid damping per body, lateral and axial [N·s/m], spin [N·m·s/rad] (Appx C 4, 5, 0.1).
    pub fluid_lateral_damping: f64,
    pub fluid_axial_damping: f64,
    pub fluid_spin_damping: f64,
    pub wall_contact: bool,
    /// A tube touches the wall at its body ends instead of its centre (eq 5.15). A straight
    /// body in a round hole reaches farthest from the axis at an end, so once the chain bends
    /// (snaking, coiling) the centres hold the joints up to r_c (sec(Δθ/2) − 1) into the wall,
    /// Δθ the turn round the hole from one body to the next: 3 mm of the 49 mm clearance with
    /// 2 m bodies in the coil, and a free end's last contact half a body short of its tip. At
    /// the ends the buckling loads converge with the body count (tests/buckling.rs). Off in
    /// the thesis and by default: the ends' stick dampers also act on each body's tumbling,
    /// which about halves the internal step.
    #[serde(default)]
    pub tube_contact_at_ends: bool,
    pub wall: WallParams,
    pub friction_mode: FrictionMode,
    /// Tangential (whirl) friction (§4.6.2 rotational: μ_s 0.25, μ_k 0.20).
    pub tangential_friction: FrictionParams,
    /// Axial friction (§4.6.2: μ_s 0.40, μ_k 0.35).
    pub axial_friction: FrictionParams,
    pub mud_motor: MudMotorConfig,
    /// Imbalance of the bit's cutting structure: a lateral force fixed in the bit, as a
    /// fraction of WOB [-] (0, the thesis: a perfectly balanced bit). The bit–rock ports carry
    /// only the axial and torsional loads, so the side force is the bit body's own property.
    #[serde(default)]
    pub bit_imbalance: f64,
    pub top: TopConnection,
    /// Spin of every body at start [rad/s].
    #[serde(deserialize_with = "quantity::de::angular_speed")]
    pub initial_spin: f64,
    /// Start at rest under gravity and the start inputs (resting on the low side of a
    /// deviated hole) instead of straight on the hole axis.
    pub settle_at_start: bool,
    pub probes: Vec<ProbeSpec>,
    /// Virtual downhole sensors (memory gauges) by distance from the bit.
    #[serde(default)]
    pub sensors: Vec<SensorSpec>,
    /// The S–N curve the joints' fatigue damage is counted on.
    #[serde(default)]
    pub fatigue: SnCurve,
    /// Cap on the internal step [s]; `None`: 0.85 × the stability bound computed at build.
    pub max_internal_step: Option<f64>,
    /// The rock contact's stiffness [N/m] and damping [N·s/m] of a bit–rock unit that
    /// publishes no expansion of its loads (docs/PORTS.md §6.3, a vendor's unit with the six
    /// port variables): the BHA then follows the held WOB by them inside its step. 0 and 0:
    /// the loads are held.
    #[serde(default)]
    pub bit_contact_stiffness: f64,
    #[serde(default)]
    pub bit_contact_damping: f64,
}

fn default_fluid_density() -> f64 {
    1179.0
}

fn yes() -> bool {
    true
}

fn thesis_friction(mu_s: f64, mu_k: f64) -> FrictionParams {
    // Appx C "friction constants": K = 1e7, C = 1e5, v_threshold = 5e-4.
    FrictionParams {
        static_coefficient: mu_s,
        kinetic_coefficient: mu_k,
        stick_stiffness: 1e7,
        stick_damping: 1e5,
        stick_velocity: 5e-4,
    }
}

impl Default for Config {
    fn default() -> Self {
        let bit = Component {
            mass: Some(65.0),
            ..Component::new("bit", 0.2, 1, 0.159, 0.0)
        };
        Config {
            components: vec![
                bit,
                Component::new("motor housing", 8.0, 8, 0.121, 0.0),
                Component::new("collars", 36.0, 20, 0.125, 0.06),
                Component::new("sub", 1.0, 1, 0.136, 0.057),
                Component::new("drill pipe", 10.0, 4, 0.101, 0.082),
                Component::new("sub", 1.0, 1, 0.136, 0.057),
            ],
            material: Material {
                youngs_modulus: 2.11e11,
                shear_modulus: 8e10,
                density: 7860.0,
                poisson_ratio: 0.3,
            },
            wellbore_radius: 0.10,
            inclination: std::f64::consts::FRAC_PI_2,
            gravity: 9.81,
            buoyancy_factor: 0.85,
            fluid_density: default_fluid_density(),
            added_mass: false,
            gyroscopic: true,
            joint_damping: 1e4,
            joint_rotational_damping: 500.0,
            fluid_lateral_damping: 4.0,
            fluid_axial_damping: 5.0,
            fluid_spin_damping: 0.1,
            wall_contact: true,
            tube_contact_at_ends: false,
            wall: WallParams {
                stiffness: 1e9,
                damping: 3e5,
            },
            friction_mode: FrictionMode::Separate,
            tangential_friction: thesis_friction(0.25, 0.20),
            axial_friction: thesis_friction(0.40, 0.35),
            mud_motor: MudMotorConfig::default(),
            top: TopConnection::default(),
            bit_imbalance: 0.0,
            initial_spin: 0.0,
            settle_at_start: true,
            probes: [
                ("bit", 0.0),
                ("motor_4m", 4.0),
                ("collar_17m", 17.0),
                ("collar_28m", 28.0),
            ]
            .iter()
            .map(|(n, d)| ProbeSpec {
                name: n.to_string(),
                distance_behind_bit: *d,
            })
            .collect(),
            sensors: Vec::new(),
            fatigue: SnCurve::default(),
            max_internal_step: None,
            bit_contact_stiffness: 0.0,
            bit_contact_damping: 0.0,
        }
    }
}

/// The narrowest hole the BHA accepts [m]. It must be positive, and FMI 2.0 has no exclusive
/// minimum, so the FMU declares this instead of `min="0"` (which 0 then failed at
/// fmi2ExitInitializationMode): a 1 cm radius, narrower than any drilled hole (slim-hole coring
/// bits start near 38 mm); every component must fit in it anyway.
pub const MIN_WELLBORE_RADIUS: f64 = 0.01;

/// The softest wellbore wall the BHA accepts [N/m], declared as the FMU's minimum for the same
/// reason: at 1e4 N/m a 1 m motor-housing body (~90 kg, ~750 N buoyed) would sink 7.5 cm into
/// the rock, more than any BHA's clearance to the wall; Appx C's wall is 1e9 N/m.
pub const MIN_WALL_STIFFNESS: f64 = 1e4;

fn bad(field: impl Into<String>, value: impl std::fmt::Display, reason: &str) -> BhaError {
    BhaError::Config {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// Collects every problem of a configuration, so one check reports all of them.
struct Problems(Vec<BhaError>);

impl Problems {
    fn that(
        &mut self,
        ok: bool,
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: &str,
    ) {
        if !ok {
            self.0.push(bad(field, value, reason));
        }
    }

    fn positive(&mut self, field: &str, v: f64) {
        self.that(
            v.is_finite() && v > 0.0,
            field,
            Shortest(v),
            "must be finite and > 0",
        );
    }

    fn non_negative(&mut self, field: &str, v: f64) {
        self.that(
            v.is_finite() && v >= 0.0,
            field,
            Shortest(v),
            "must be finite and ≥ 0",
        );
    }

    /// A name that becomes part of FMI variable descriptions (`probe[k].x` at <name>).
    fn identifier(&mut self, field: &str, name: &str) {
        let ident = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        self.that(
            ident,
            field,
            name,
            "must be an identifier (letters, digits, _)",
        );
    }

    /// The coefficients' ranges are the parameter table's; here what they are against each
    /// other and the stick element.
    fn friction(&mut self, field: &str, f: &FrictionParams) {
        self.that(
            f.static_coefficient >= f.kinetic_coefficient,
            format!("{field}.static_coefficient"),
            Shortest(f.static_coefficient),
            "must be finite and ≥ kinetic_coefficient",
        );
        self.positive(&format!("{field}.stick_stiffness"), f.stick_stiffness);
        self.non_negative(&format!("{field}.stick_damping"), f.stick_damping);
        self.positive(&format!("{field}.stick_velocity"), f.stick_velocity);
    }

    /// A stabiliser's blades or a sleeve on a component of outer diameter `tube_od` and
    /// length `tube_length`: wider than the tube, inside the hole, no longer than the component.
    fn ring(
        &mut self,
        at: &str,
        (diameter, length): (f64, f64),
        (tube_od, tube_length): (f64, f64),
        wellbore_radius: f64,
    ) {
        self.that(
            diameter.is_finite() && diameter > tube_od && 0.5 * diameter < wellbore_radius,
            format!("{at}.diameter"),
            Shortest(diameter),
            "must be > outer_diameter and < 2 × wellbore_radius",
        );
        self.that(
            length.is_finite() && length > 0.0 && length <= tube_length,
            format!("{at}.length"),
            Shortest(length),
            "must be > 0 and ≤ the component's length",
        );
    }
}

impl Config {
    /// Check every field; the error names the first problem's field and value.
    pub fn validate(&self) -> Result<(), BhaError> {
        self.problems().into_iter().next().map_or(Ok(()), Err)
    }

    /// Every problem of the configuration, each naming its field and value. The ranges are the
    /// parameter table's (`parameters::PARAMETERS`); the structure and what one value alone
    /// cannot say are checked here.
    pub fn problems(&self) -> Vec<BhaError> {
        let mut p = Problems(
            fmi2::parameter::problems(&crate::parameters::PARAMETERS, self)
                .into_iter()
                .map(BhaError::Parameter)
                .collect(),
        );
        p.that(
            !self.components.is_empty(),
            "components",
            "[]",
            "needs at least the bit",
        );
        for (i, c) in self.components.iter().enumerate() {
            let at = format!("components[{i}] ({})", c.name);
            let f = |n: &str| format!("{at}.{n}");
            p.positive(&f("length"), c.length);
            p.that(c.bodies > 0, f("bodies"), c.bodies, "must be ≥ 1");
            p.positive(&f("outer_diameter"), c.outer_diameter);
            p.that(
                c.inner_diameter.is_finite()
                    && c.inner_diameter >= 0.0
                    && c.inner_diameter < c.outer_diameter,
                f("inner_diameter"),
                Shortest(c.inner_diameter),
                "must be ≥ 0 and < outer_diameter",
            );
            if let Some(m) = c.mass {
                p.positive(&f("mass"), m);
            }
            p.that(
                0.5 * c.outer_diameter < self.wellbore_radius,
                f("outer_diameter"),
                Shortest(c.outer_diameter),
                "must be < 2 × wellbore_radius",
            );
            let tube = (c.outer_diameter, c.length);
            match &c.kind {
                ComponentKind::Tube => {}
                ComponentKind::Sleeve(sl) => {
                    p.ring(
                        &f("sleeve"),
                        (sl.diameter, sl.length),
                        tube,
                        self.wellbore_radius,
                    );
                    p.non_negative(&f("sleeve.bearing_friction"), sl.bearing_friction);
                }
                ComponentKind::Stabiliser(b) => {
                    p.ring(
                        &f("blades"),
                        (b.diameter, b.length),
                        tube,
                        self.wellbore_radius,
                    );
                    if let Some(k) = b.stiffness {
                        p.that(
                            k.is_finite() && k >= MIN_WALL_STIFFNESS,
                            f("blades.stiffness"),
                            Shortest(k),
                            &format!("must be finite and ≥ {}", Shortest(MIN_WALL_STIFFNESS)),
                        );
                    }
                    for (n, v) in [
                        ("blades.damping", b.damping),
                        ("blades.kinetic_friction", b.kinetic_friction),
                    ] {
                        if let Some(v) = v {
                            p.non_negative(&f(n), v);
                        }
                    }
                    let kinetic = b
                        .kinetic_friction
                        .unwrap_or(self.tangential_friction.kinetic_coefficient);
                    if let Some(s) = b.static_friction {
                        p.that(
                            s.is_finite() && s >= kinetic,
                            f("blades.static_friction"),
                            Shortest(s),
                            "must be finite and ≥ the blades' kinetic friction",
                        );
                    }
                }
            }
        }
        p.positive("material.youngs_modulus", self.material.youngs_modulus);
        p.positive("material.shear_modulus", self.material.shear_modulus);
        p.positive("material.density", self.material.density);
        let nu = self.material.poisson_ratio;
        p.that(
            nu.is_finite() && nu > -1.0 && nu < 0.5,
            "material.poisson_ratio",
            Shortest(nu),
            "must be in (−1, 0.5)",
        );
        p.non_negative("gravity", self.gravity);
        for (name, v) in [
            ("joint_damping", self.joint_damping),
            ("joint_rotational_damping", self.joint_rotational_damping),
            ("fluid_lateral_damping", self.fluid_lateral_damping),
            ("fluid_axial_damping", self.fluid_axial_damping),
            ("fluid_spin_damping", self.fluid_spin_damping),
            ("top.lateral_damping", self.top.lateral_damping),
            ("top.bending_damping", self.top.bending_damping),
        ] {
            p.non_negative(name, v);
        }
        for (name, v) in [
            ("top.axial_stiffness", self.top.axial_stiffness),
            ("top.torsional_stiffness", self.top.torsional_stiffness),
            ("top.lateral_stiffness", self.top.lateral_stiffness),
            ("top.bending_stiffness", self.top.bending_stiffness),
            ("max_internal_step", self.max_internal_step),
        ] {
            if let Some(v) = v {
                p.positive(name, v);
            }
        }
        p.friction("tangential_friction", &self.tangential_friction);
        p.friction("axial_friction", &self.axial_friction);
        let motor = &self.mud_motor;
        let housing = self.components.get(1);
        p.that(
            motor.mode == crate::mud_motor::MotorMode::None || housing.is_some(),
            "mud_motor.mode",
            format!("{:?}", motor.mode),
            "needs a motor housing above the bit (components[1])",
        );
        if motor.mode == crate::mud_motor::MotorMode::Pdm {
            // A positive-displacement motor that gives no speed or no torque turns no bit.
            p.positive("mud_motor.speed_per_flow", motor.speed_per_flow);
            p.positive("mud_motor.torque_per_speed", motor.torque_per_speed);
        }
        p.non_negative("mud_motor.power_section_length", motor.power_section_length);
        p.that(
            motor.rotor_lobes > 0,
            "mud_motor.rotor_lobes",
            motor.rotor_lobes,
            "must be ≥ 1",
        );
        if motor.rotor_mass > 0.0 {
            p.that(
                motor.mode != crate::mud_motor::MotorMode::None,
                "mud_motor.rotor_mass",
                Shortest(motor.rotor_mass),
                "a nutating rotor needs a motor (mud_motor.mode is None)",
            );
            if let Some(housing) = housing {
                // The force goes to the housing bodies whose centres lie in the power section.
                let half_body = 0.5 * housing.length / housing.bodies.max(1) as f64;
                p.that(
                    motor.power_section_length >= half_body
                        && motor.power_section_length <= housing.length,
                    "mud_motor.power_section_length",
                    Shortest(motor.power_section_length),
                    &format!(
                        "must be in [{half_body}, {}] m: from half a housing body to the motor housing's length",
                        housing.length
                    ),
                );
            }
        }
        if motor.bend_angle > 0.0 {
            match (self.components.first(), housing) {
                (Some(bit), Some(housing)) => {
                    let (lo, hi) = (bit.length, bit.length + housing.length);
                    p.that(
                        motor.bend_position > lo && motor.bend_position <= hi,
                        "mud_motor.bend_position",
                        Shortest(motor.bend_position),
                        &format!("must be in ({lo}, {hi}] m above the bit face: inside the motor housing"),
                    );
                }
                _ => p.that(
                    false,
                    "mud_motor.bend_angle",
                    Shortest(motor.bend_angle),
                    "a bent housing needs a motor housing above the bit (components[1])",
                ),
            }
            p.that(
                motor.toolface.is_finite(),
                "mud_motor.toolface",
                Shortest(motor.toolface),
                "must be finite",
            );
        }
        p.that(
            self.initial_spin.is_finite(),
            "initial_spin",
            Shortest(self.initial_spin),
            "must be finite",
        );
        for (i, probe) in self.probes.iter().enumerate() {
            p.non_negative(
                &format!("probes[{i}].distance_behind_bit"),
                probe.distance_behind_bit,
            );
            p.identifier(&format!("probes[{i}].name"), &probe.name);
        }
        let length: f64 = self.components.iter().map(|c| c.length).sum();
        for (i, s) in self.sensors.iter().enumerate() {
            let d = s.distance_from_bit;
            p.that(
                d.is_finite() && (0.0..=length).contains(&d),
                format!("sensors[{i}] ({}).distance_from_bit", s.name),
                Shortest(d),
                &format!("must be in [0, {}] m (the BHA)", Shortest(length)),
            );
            p.identifier(&format!("sensors[{i}].name"), &s.name);
        }
        p.0
    }

    /// Number of rigid bodies.
    pub fn body_count(&self) -> usize {
        self.components.iter().map(|c| c.bodies).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_table_5_3() {
        let c = Config::default();
        assert_eq!(c.body_count(), 35);
        assert!(c.validate().is_ok());
        let total: f64 = c.components.iter().map(|c| c.length).sum();
        assert!((total - 56.2).abs() < 1e-12);
    }

    #[test]
    fn errors_name_field_and_value() {
        let mut c = Config::default();
        c.components[2].inner_diameter = 0.2;
        let e = c.validate().expect_err("ID > OD").to_string();
        assert!(
            e.contains("components[2] (collars).inner_diameter") && e.contains("0.2"),
            "{e}"
        );
        let mut c = Config::default();
        c.wall.stiffness = f64::NAN;
        let e = c.validate().expect_err("NaN").to_string();
        assert!(e.contains("parameter wall_stiffness = NaN N/m"), "{e}");
        // One range for the FMU and the physics (the FMU said [0, 1], validation only ≥ 0).
        let c = Config {
            buoyancy_factor: 1.5,
            ..Default::default()
        };
        let e = c.validate().expect_err("> 1").to_string();
        assert!(
            e.contains("buoyancy_factor = 1.5 is outside its physical range [0, 1]"),
            "{e}"
        );
    }

    #[test]
    fn round_trips_through_json() {
        let c = Config::default();
        let json = serde_json::to_string(&c).expect("serialise");
        let back: Config = serde_json::from_str(&json).expect("parse");
        assert_eq!(back, c);
    }
}
