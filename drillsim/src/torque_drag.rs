//! `drillsim td`: steady soft-string torque and drag over the bit's depth and friction factors
//! — pick-up, slack-off, rotating off bottom, drilling at the set WOB — by the drill-string
//! unit's own balance (`fmu_drillstring::Segments::steady_loads`), not a second model.
//!
//! The string at bit depth d is the lowest d metres of the scenario's string with its BHA
//! below it as soft-string sections (stands come off at the top, as a trip takes them), meshed
//! at `segment_length`. Friction is the combined element (one factor against the contact's
//! resultant sliding velocity, static = kinetic: the friction factor of torque-and-drag
//! practice), the cased-hole factor above the shoe and the open-hole one below. Tripping is
//! at the trip speed with the pumps off; rotating and drilling turn the string at the quill's
//! speed set-point with the flow given (0 by default: the unit's pipe-flow drag pulls the
//! string down, so with the pumps on the rotating hook load would not lie between pick-up and
//! slack-off). A drilling case whose WOB the string's weight cannot give (the hook load would
//! be negative) is left empty. Drilling puts the WOB set-point
//! and the bit–rock law's steady torque at that WOB on the bit (at the bit's speed: the quill's
//! plus the motor's: a constant-speed motor's, or a positive-displacement motor's speed at
//! that torque).

use std::path::Path;

use fmu_drillstring::config::{Config, Section, DP_DAMPING};
use fmu_drillstring::section::{Segment, Segments};
use fmu_drillstring::{Coefficients, FrictionConfig, FrictionMode, Motion};

use crate::scenario::Scenario;
use crate::shown::Shown;

/// Where the factors change: the casing shoe's measured depth and the factor above it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Casing {
    pub shoe: f64,
    pub friction: f64,
}

/// What the steady cases are made of, from the scenario and the command line.
#[derive(Debug, Clone)]
pub struct Setup {
    /// the scenario's string (top down) and BHA as soft-string sections, bit last
    sections: Vec<Section>,
    /// the string's configuration the sections go into (survey, fluid, gravity, friction)
    base: Config,
    pub segment_length: f64,
    pub trip_speed: f64,
    /// quill speed [rad/s], mean flow with the pumps on [m³/s]
    pub rotary_speed: f64,
    pub flow_rate: f64,
    /// WOB [N] and the bit's torque at it [N·m] while drilling (0, 0: no drilling case)
    pub drilling: (f64, f64),
    pub casing: Option<Casing>,
}

/// Hook loads [N] and surface torques [N·m] at one bit depth and open-hole factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    pub bit_depth: f64,
    pub friction: f64,
    pub pick_up: f64,
    pub slack_off: f64,
    pub rotating: f64,
    pub drilling: f64,
    pub off_bottom_torque: f64,
    pub drilling_torque: f64,
}

/// A BHA component as a soft-string section: its tube, its mass (a bit's given mass spread
/// over its length), the BHA's steel.
fn bha_section(c: &fmu_bha::config::Component, m: &fmu_bha::config::Material) -> Section {
    let area = std::f64::consts::FRAC_PI_4 * (c.outer_diameter.powi(2) - c.inner_diameter.powi(2));
    let density = c.mass.map_or(m.density, |mass| mass / (area * c.length));
    Section {
        name: c.name.clone(),
        length: c.length,
        outer_diameter: c.outer_diameter,
        inner_diameter: c.inner_diameter,
        material: fmu_drillstring::Material {
            youngs_modulus: m.youngs_modulus,
            shear_modulus: m.shear_modulus,
            density,
        },
        damping: DP_DAMPING,
        segments: 1,
    }
}

impl Setup {
    /// The scenario's string, BHA, rotary speed, flow and drilling loads.
    pub fn new(
        s: &Scenario,
        segment_length: f64,
        trip_speed: f64,
        flow_rate: f64,
    ) -> Result<Setup, String> {
        if !(segment_length.is_finite() && segment_length > 0.0) {
            return Err(format!(
                "--segment-length {segment_length}: must be a length > 0"
            ));
        }
        if !(trip_speed.is_finite() && trip_speed > 0.0) {
            return Err(format!("--trip-speed {trip_speed}: must be a speed > 0"));
        }
        let mut base = crate::configs::drillstring_config(s);
        base.agitator.enabled = false; // its force averages out of a steady case
        base.bha_length = 0.0;
        let mut sections = base.sections.clone();
        sections.extend(
            s.bha
                .components
                .iter()
                .rev()
                .map(|c| bha_section(c, &s.bha.material)),
        );
        if !(flow_rate.is_finite() && flow_rate >= 0.0) {
            return Err(format!("--flow {flow_rate}: must be a flow rate ≥ 0"));
        }
        let op = &s.operation;
        let rotary_speed = op.speed_setpoint;
        let wob = op.wob_setpoint;
        let drilling = if wob > 0.0 {
            let law = crate::units::bit_rock_law(s)?;
            let torque_at = |bit_speed: f64| (law.steady_torque)(s, wob, bit_speed);
            let motor = &s.bha.mud_motor;
            use fmu_bha::mud_motor::MotorMode;
            let torque = match motor.mode {
                MotorMode::None => torque_at(rotary_speed)?,
                MotorMode::ConstantSpeed => torque_at(rotary_speed + motor.speed)?,
                // the motor slows under the bit's torque, which falls with the speed: a fixed
                // point, contracting while the law's torque changes slowly with speed
                MotorMode::Pdm => {
                    let no_load = motor.speed_per_flow * flow_rate;
                    let mut t = torque_at(rotary_speed + no_load)?;
                    for _ in 0..50 {
                        let relative = (no_load - t / motor.torque_per_speed).max(0.0);
                        t = torque_at(rotary_speed + relative)?;
                    }
                    t
                }
            };
            (wob, torque)
        } else {
            (0.0, 0.0)
        };
        Ok(Setup {
            sections,
            base,
            segment_length,
            trip_speed,
            rotary_speed,
            flow_rate,
            drilling,
            casing: None,
        })
    }

    /// Measured depth of the bit with the whole string in the hole [m].
    pub fn total_depth(&self) -> f64 {
        self.sections.iter().map(|s| s.length).sum()
    }

    /// The string's segments with the bit at `bit_depth`: the sections' lowest `bit_depth`
    /// metres, meshed at the segment length.
    pub fn segments_at(&self, bit_depth: f64) -> Result<Segments, String> {
        let total = self.total_depth();
        if !(bit_depth > 0.0 && bit_depth <= total * (1.0 + 1e-12)) {
            return Err(format!(
                "bit depth {bit_depth} m: outside the string, which reaches {total} m"
            ));
        }
        let mut cut = total - bit_depth;
        let mut c = self.base.clone();
        c.sections.clear();
        for s in &self.sections {
            if cut >= s.length {
                cut -= s.length;
                continue;
            }
            let mut s = s.clone();
            s.length -= cut;
            cut = 0.0;
            // a sliver left of a section joins the section below, whose steel it is near enough
            if s.length < 1e-6 {
                continue;
            }
            s.segments = ((s.length / self.segment_length).ceil() as usize).max(1);
            c.sections.push(s);
        }
        c.validate()
            .map_err(|e| format!("the string at {bit_depth} m: {e}"))?;
        Ok(Segments::new(&c))
    }

    /// The friction factor of a segment: the cased hole's above the shoe, `open` below.
    fn friction_of(
        &self,
        open: f64,
        casing: Option<Casing>,
    ) -> impl Fn(&Segment) -> FrictionConfig + '_ {
        move |s: &Segment| {
            let f = match casing {
                Some(c) if 0.5 * (s.md_top + s.md_bottom) < c.shoe => c.friction,
                _ => open,
            };
            FrictionConfig {
                mode: FrictionMode::Combined,
                combined: Coefficients::new(f, f),
                ..self.base.friction
            }
        }
    }

    /// The four cases at one bit depth and open-hole factor, on `segments`
    /// ([`Setup::segments_at`]), with the setup's casing.
    pub fn row(&self, segments: &Segments, bit_depth: f64, open: f64) -> Row {
        self.row_in(segments, bit_depth, open, self.casing)
    }

    /// [`Setup::row`] with `casing` instead of the setup's.
    pub fn row_in(
        &self,
        segments: &Segments,
        bit_depth: f64,
        open: f64,
        casing: Option<Casing>,
    ) -> Row {
        let friction = self.friction_of(open, casing);
        let case = |velocity: f64, speed: f64, flow_rate: f64, bottom: (f64, f64)| {
            let motion = Motion {
                velocity,
                speed,
                flow_rate,
            };
            let loads = segments.steady_loads(&friction, motion, bottom);
            (loads.hook_load(), loads.surface_torque())
        };
        let (pick_up, _) = case(-self.trip_speed, 0.0, 0.0, (0.0, 0.0));
        let (slack_off, _) = case(self.trip_speed, 0.0, 0.0, (0.0, 0.0));
        let (rotating, off_bottom_torque) =
            case(0.0, self.rotary_speed, self.flow_rate, (0.0, 0.0));
        let (drilling, drilling_torque) = match self.drilling {
            (wob, _) if wob > 0.0 => case(0.0, self.rotary_speed, self.flow_rate, self.drilling),
            _ => (f64::NAN, f64::NAN),
        };
        // the string's weight does not reach the WOB: no such case
        let (drilling, drilling_torque) = if drilling >= 0.0 {
            (drilling, drilling_torque)
        } else {
            (f64::NAN, f64::NAN)
        };
        Row {
            bit_depth,
            friction: open,
            pick_up,
            slack_off,
            rotating,
            drilling,
            off_bottom_torque,
            drilling_torque,
        }
    }

    /// Every row: each bit depth (shallow first), each open-hole factor.
    pub fn rows(&self, depths: &[f64], factors: &[f64]) -> Result<Vec<Row>, String> {
        let mut rows = Vec::with_capacity(depths.len() * factors.len());
        for &d in depths {
            let segments = self.segments_at(d)?;
            rows.extend(factors.iter().map(|&f| self.row(&segments, d, f)));
        }
        Ok(rows)
    }
}

/// Bit depths from `from` to `to` every `every` metres, `to` included.
pub fn depths(from: f64, to: f64, every: f64) -> Result<Vec<f64>, String> {
    if !(every.is_finite() && every > 0.0) {
        return Err(format!("--every {every}: must be a length > 0"));
    }
    if !(from.is_finite() && from > 0.0 && from <= to) {
        return Err(format!(
            "--from {from} m: must be above the bit's deepest point, {to} m, and below surface"
        ));
    }
    let n = ((to - from) / every).floor() as usize;
    let mut d: Vec<f64> = (0..=n).map(|k| from + k as f64 * every).collect();
    if to - d[n] > 1e-6 * every {
        d.push(to);
    }
    Ok(d)
}

/// The CSV's columns: name and SI unit.
pub const COLUMNS: [(&str, &str); 8] = [
    ("bit depth", "m"),
    ("open-hole friction factor", ""),
    ("pick-up hook load", "N"),
    ("slack-off hook load", "N"),
    ("rotating off-bottom hook load", "N"),
    ("drilling hook load", "N"),
    ("off-bottom surface torque", "N.m"),
    ("drilling surface torque", "N.m"),
];

impl Row {
    fn values(&self) -> [f64; 8] {
        [
            self.bit_depth,
            self.friction,
            self.pick_up,
            self.slack_off,
            self.rotating,
            self.drilling,
            self.off_bottom_torque,
            self.drilling_torque,
        ]
    }
}

/// Writes the rows as CSV in the unit system shown (`name [unit]` headers).
pub fn write_csv(path: &Path, rows: &[Row], shown: Shown) -> Result<(), String> {
    let mut w = csv::Writer::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let axes: Vec<(String, f64)> = COLUMNS
        .iter()
        .map(|(_, si)| {
            if si.is_empty() {
                (String::new(), 1.0)
            } else {
                shown.axis(si)
            }
        })
        .collect();
    let header = COLUMNS.iter().zip(&axes).map(|((name, _), (unit, _))| {
        if unit.is_empty() {
            name.to_string()
        } else {
            format!("{name} [{unit}]")
        }
    });
    let fail = |e: csv::Error| format!("{}: {e}", path.display());
    w.write_record(header).map_err(fail)?;
    for r in rows {
        let fields = r.values().into_iter().zip(&axes).map(|(v, (_, k))| {
            if v.is_nan() {
                String::new()
            } else {
                format!("{}", v * k)
            }
        });
        w.write_record(fields).map_err(fail)?;
    }
    w.flush().map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> Setup {
        let s = Scenario::parse(include_str!("../../scenarios/septimus-horizontal.toml")).unwrap();
        Setup::new(&s, 10.0, 0.3, 0.0).unwrap()
    }

    #[test]
    fn the_string_at_a_shallower_bit_depth_is_the_scenario_less_its_top() {
        let t = setup();
        // 4288.8 m of string and the 56.2 m BHA (Table 5.3)
        assert!(
            (t.total_depth() - 4345.2).abs() < 1e-9,
            "{}",
            t.total_depth()
        );
        let full = t.segments_at(t.total_depth()).unwrap();
        let part = t.segments_at(2000.0).unwrap();
        let length = |s: &Segments| s.segments.last().unwrap().md_bottom;
        assert!((length(&full) - 4345.2).abs() < 1e-9);
        assert!((length(&part) - 2000.0).abs() < 1e-9);
        // the bottom is the same tubes: the bit's 0.2 m at the end, the collars above it
        let radius = |s: &Segments, from_bit: f64| {
            let md = length(s) - from_bit;
            s.segments
                .iter()
                .find(|g| g.md_top <= md && md <= g.md_bottom)
                .unwrap()
                .outer_radius
        };
        for from_bit in [0.1, 5.0, 30.0, 100.0, 1500.0] {
            assert_eq!(
                radius(&full, from_bit),
                radius(&part, from_bit),
                "{from_bit} m"
            );
        }
        assert!(part
            .segments
            .iter()
            .all(|g| g.md_bottom - g.md_top <= 10.0 + 1e-9));
        let e = t.segments_at(5000.0).unwrap_err();
        assert!(
            e.contains("outside the string, which reaches 4345.2 m"),
            "{e}"
        );
    }

    #[test]
    fn depths_run_to_the_bottom_inclusive() {
        assert_eq!(
            depths(30.0, 100.0, 30.0).unwrap(),
            vec![30.0, 60.0, 90.0, 100.0]
        );
        assert_eq!(depths(30.0, 90.0, 30.0).unwrap(), vec![30.0, 60.0, 90.0]);
        assert!(depths(0.0, 90.0, 30.0).is_err());
        assert!(depths(30.0, 90.0, 0.0).is_err());
    }

    #[test]
    fn friction_raises_pick_up_and_lowers_slack_off_about_the_rotating_weight() {
        let t = setup();
        let s = t.segments_at(t.total_depth()).unwrap();
        let low = t.row(&s, t.total_depth(), 0.1);
        let high = t.row(&s, t.total_depth(), 0.3);
        assert!(
            low.slack_off < low.rotating && low.rotating < low.pick_up,
            "{low:?}"
        );
        assert!(high.pick_up > low.pick_up && high.slack_off < low.slack_off);
        assert_eq!(
            high.rotating, low.rotating,
            "no axial friction while rotating"
        );
        assert!(high.off_bottom_torque > 2.5 * low.off_bottom_torque);
        // drilling takes the WOB off the hook: the rotating weight less the WOB, axial friction 0
        assert!(
            (low.rotating - low.drilling - 100e3).abs() < 1e-6 * low.rotating,
            "{low:?}"
        );
    }

    #[test]
    fn the_fit_recovers_the_factors_its_own_model_made() {
        use crate::friction_fit::{fit, Channel, Reading};
        let mut t = setup();
        let casing = Casing {
            shoe: 2000.0,
            friction: 0.17,
        };
        let readings: Vec<Reading> = [2300.0, 3000.0, 3700.0, 4300.0]
            .iter()
            .map(|&d| {
                let s = t.segments_at(d).unwrap();
                let r = t.row_in(&s, d, 0.31, Some(casing));
                Reading {
                    bit_depth: d,
                    values: Channel::ALL.iter().map(|c| (*c, c.of(&r))).collect(),
                }
            })
            .collect();
        t.casing = None;
        let f = fit(&t, &readings, Some(2000.0)).unwrap();
        assert!((f.open_hole - 0.31).abs() < 1e-6, "{f:?}");
        assert!((f.cased_hole.unwrap().0 - 0.17).abs() < 1e-6, "{f:?}");
        assert!(f.residuals.iter().all(|(_, rms, _)| *rms < 1e-3), "{f:?}");
        let above = [Reading {
            bit_depth: 1900.0,
            values: vec![(Channel::PickUp, 300e3)],
        }];
        let e = fit(&t, &above, Some(2000.0)).unwrap_err();
        assert!(e.contains("no reading with the bit below the shoe"), "{e}");
    }
}
