//! Depth profiles, what is recorded of them and read back: where each drill-string segment and
//! BHA body and joint lies in measured depth (the scenario's layout: [`Layout`]), the table the
//! master snapshots of them (`--profiles INTERVAL`, `[simulation] profiles`) into
//! profiles.csv in long format, and that file read back for the pictures ([`read`]).
//!
//! profiles.csv: one line per segment, body or joint per snapshot, `time, part, index, md, length`
//! then the quantities the units output there, each in its own column and unit, empty where the
//! part has none: the string's `segment[i].tension`, `.torque`, `.normal_force`, `.speed`; the
//! BHA's `body[i].contact_force`, `.spin_speed`, `.radial_offset` and `joint[j].axial_force`
//! (compression positive, as the BHA gives it), `.torque`, `.bending_stress`.

use std::io::BufRead;
use std::path::Path;

use fmu_drillstring::WellPath;
use master::snapshots::{SnapshotLine, Snapshots};

use crate::buckling::Pipe;
use crate::scenario::Scenario;

/// The file's name in the output folder.
pub const FILE_NAME: &str = "profiles.csv";

/// Which part of the string a line is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// A drill-string segment (index from 1 at the top, as the FMU names them).
    Segment,
    /// A BHA body (index from 0 at the bit).
    Body,
    /// A BHA joint, the one above body j (index j).
    Joint,
}

impl Part {
    pub fn name(self) -> &'static str {
        match self {
            Part::Segment => "drillstring_segment",
            Part::Body => "bha_body",
            Part::Joint => "bha_joint",
        }
    }

    fn named(text: &str) -> Option<Part> {
        [Part::Segment, Part::Body, Part::Joint]
            .into_iter()
            .find(|p| p.name() == text)
    }
}

/// A quantity column of profiles.csv.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// The string's tension at a segment's centre, tension positive [N].
    Tension,
    /// The BHA's axial force in a joint, compression positive [N].
    Compression,
    /// Torque carried [N·m].
    Torque,
    /// Wall normal force on the segment or body, the whole of it [N].
    SideForce,
    /// Angular speed, clockwise from above positive [rad/s].
    Speed,
    /// Distance of a body's centre from the hole axis [m].
    LateralDisplacement,
    /// Bending stress at the outer fibre of a joint [Pa].
    BendingStress,
}

impl Quantity {
    pub const ALL: [Quantity; 7] = [
        Quantity::Tension,
        Quantity::Compression,
        Quantity::Torque,
        Quantity::SideForce,
        Quantity::Speed,
        Quantity::LateralDisplacement,
        Quantity::BendingStress,
    ];

    /// The column's name and SI unit.
    pub fn column(self) -> (&'static str, &'static str) {
        match self {
            Quantity::Tension => ("tension", "N"),
            Quantity::Compression => ("compression", "N"),
            Quantity::Torque => ("torque", "N.m"),
            Quantity::SideForce => ("side_force", "N"),
            Quantity::Speed => ("speed", "rad/s"),
            Quantity::LateralDisplacement => ("lateral_displacement", "m"),
            Quantity::BendingStress => ("bending_stress", "Pa"),
        }
    }

    /// The unit's output variable this column reads on `part` (its field name), if any.
    fn variable(self, part: Part) -> Option<&'static str> {
        match (part, self) {
            (Part::Segment, Quantity::Tension) => Some("tension"),
            (Part::Segment, Quantity::Torque) => Some("torque"),
            (Part::Segment, Quantity::SideForce) => Some("normal_force"),
            (Part::Segment, Quantity::Speed) => Some("speed"),
            (Part::Body, Quantity::SideForce) => Some("contact_force"),
            (Part::Body, Quantity::Speed) => Some("spin_speed"),
            (Part::Body, Quantity::LateralDisplacement) => Some("radial_offset"),
            (Part::Joint, Quantity::Compression) => Some("axial_force"),
            (Part::Joint, Quantity::Torque) => Some("torque"),
            (Part::Joint, Quantity::BendingStress) => Some("bending_stress"),
            _ => None,
        }
    }
}

/// Where one segment, body or joint lies.
#[derive(Debug, Clone, PartialEq)]
pub struct Place {
    pub part: Part,
    /// The FMU's index of it (segments from 1, bodies and joints from 0).
    pub index: usize,
    /// Measured depth of its top and bottom [m] (a joint: both where it is).
    pub md_top: f64,
    pub md_bottom: f64,
    /// The pipe's buckling properties there (string segments and BHA bodies).
    pub pipe: Option<Pipe>,
    /// The factor that turns its recorded torque into the string's convention (positive when
    /// the part above drives it clockwise). The BHA's spring joints output the opposite sign
    /// of the motor's bearing joint and of the string (measured on the default scenario:
    /// segment at the BHA's top +2.2 kN·m, spring joints −1.93 kN·m, the bearing +1.93 kN·m),
    /// so a spring joint's is −1.
    pub torque_sign: f64,
}

impl Place {
    /// Measured depth of its centre [m]: where its values are drawn.
    pub fn md(&self) -> f64 {
        0.5 * (self.md_top + self.md_bottom)
    }

    pub fn length(&self) -> f64 {
        self.md_bottom - self.md_top
    }
}

/// The scenario's string laid out in measured depth: its segments from the string unit's own
/// layout (`Segments`: md_top/md_bottom), the BHA's bodies and joints from its components,
/// the bit at the deepest MD; and the well path they lie in.
#[derive(Debug, Clone)]
pub struct Layout {
    pub places: Vec<Place>,
    /// MD of the bit face and of the string's bottom (the BHA's top) [m].
    pub bit_md: f64,
    pub string_bottom_md: f64,
    pub path: WellPath,
}

impl Layout {
    pub fn of(scenario: &Scenario) -> Layout {
        let config = crate::configs::drillstring_config(scenario);
        let segments = fmu_drillstring::section::Segments::new(&config);
        let mut places = Vec::new();
        for (i, s) in segments.segments.iter().enumerate() {
            let section = &config.sections[s.section];
            let dx = s.md_bottom - s.md_top;
            let cos = s.geometry.mean_tangent[2].clamp(-1.0, 1.0);
            places.push(Place {
                part: Part::Segment,
                index: i + 1,
                md_top: s.md_top,
                md_bottom: s.md_bottom,
                torque_sign: 1.0,
                pipe: Some(Pipe {
                    youngs_modulus: section.material.youngs_modulus,
                    outer_diameter: section.outer_diameter,
                    inner_diameter: section.inner_diameter,
                    buoyed_weight: s.weight / dx,
                    inclination: cos.acos(),
                    clearance: config.wellbore_radius - s.outer_radius,
                }),
            });
        }
        let bit_md = scenario.bit_depth();
        let path = WellPath::new(&config.survey);
        // Bodies from the bit upward, each component split evenly, as the BHA unit builds them;
        // buoyed as the BHA unit buoys them (mud over steel density).
        let steel = &scenario.bha.material;
        let buoyancy = 1.0 - scenario.fluid.density / steel.density;
        let mut behind = 0.0;
        let mut body = 0;
        for c in &scenario.bha.components {
            let dz = c.length / c.bodies as f64;
            let area =
                std::f64::consts::FRAC_PI_4 * (c.outer_diameter.powi(2) - c.inner_diameter.powi(2));
            for _ in 0..c.bodies {
                let (top, bottom) = (bit_md - behind - dz, bit_md - behind);
                let cos = path.at(0.5 * (top + bottom)).tangent[2].clamp(-1.0, 1.0);
                places.push(Place {
                    part: Part::Body,
                    index: body,
                    md_top: top,
                    md_bottom: bottom,
                    torque_sign: 1.0,
                    pipe: Some(Pipe {
                        youngs_modulus: steel.youngs_modulus,
                        outer_diameter: c.outer_diameter,
                        inner_diameter: c.inner_diameter,
                        buoyed_weight: steel.density * area * config.gravity * buoyancy,
                        inclination: cos.acos(),
                        clearance: scenario.well.hole_radius - 0.5 * c.outer_diameter,
                    }),
                });
                behind += dz;
                body += 1;
            }
        }
        let bodies = body;
        // With a mud motor, joint 0 (bit to housing) is its bearing (fmu-bha's assembly).
        let motor = scenario.bha.mud_motor.mode != fmu_bha::MotorMode::None;
        for j in 0..bodies.saturating_sub(1) {
            // joint j is the top of body j
            let md = places
                .iter()
                .find(|p| p.part == Part::Body && p.index == j)
                .map_or(bit_md, |p| p.md_top);
            places.push(Place {
                part: Part::Joint,
                index: j,
                md_top: md,
                md_bottom: md,
                pipe: None,
                torque_sign: if motor && j == 0 { 1.0 } else { -1.0 },
            });
        }
        Layout {
            places,
            bit_md,
            string_bottom_md: config.string_length(),
            path,
        }
    }

    /// The master's snapshot table: a line per place of the units that run (`roles`: the
    /// BHA's places only when a `bha` runs), into `csv` every `interval` seconds.
    pub fn snapshots(&self, csv: &Path, interval: f64, roles: &[String]) -> Snapshots {
        let runs = |role: &str| roles.iter().any(|r| r == role);
        let header = ["part", "index", "md [m]", "length [m]"]
            .into_iter()
            .map(String::from)
            .chain(Quantity::ALL.iter().map(|q| {
                let (name, unit) = q.column();
                format!("{name} [{unit}]")
            }))
            .collect();
        let lines = self
            .places
            .iter()
            .filter(|p| match p.part {
                Part::Segment => runs("drillstring"),
                Part::Body | Part::Joint => runs("bha"),
            })
            .map(|p| {
                let (role, array) = match p.part {
                    Part::Segment => ("drillstring", "segment"),
                    Part::Body => ("bha", "body"),
                    Part::Joint => ("bha", "joint"),
                };
                SnapshotLine {
                    labels: vec![
                        p.part.name().to_string(),
                        p.index.to_string(),
                        format!("{}", p.md()),
                        if p.part == Part::Joint {
                            String::new()
                        } else {
                            format!("{}", p.length())
                        },
                    ],
                    variables: Quantity::ALL
                        .iter()
                        .map(|q| {
                            q.variable(p.part)
                                .map(|v| format!("{role}.{array}[{}].{v}", p.index))
                        })
                        .collect(),
                }
            })
            .collect();
        Snapshots {
            csv: csv.to_path_buf(),
            interval,
            header,
            lines,
        }
    }
}

/// One line of profiles.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub time: f64,
    pub part: Part,
    pub index: usize,
    pub md: f64,
    /// The segment's or body's length (NaN for a joint) [m].
    pub length: f64,
    /// In [`Quantity::ALL`] order, NaN where the part has none.
    pub values: [f64; 7],
    /// Its place's [`Place::torque_sign`] (set from the layout: 1 until then).
    pub torque_sign: f64,
}

impl Line {
    pub fn get(&self, q: Quantity) -> f64 {
        self.values[Quantity::ALL.iter().position(|x| *x == q).unwrap_or(0)]
    }
}

/// The snapshots of profiles.csv from time `from` on (the last snapshot and the indicators'
/// window: the file of a long run need not fit in memory).
pub fn read(path: &Path, from: f64) -> Result<Vec<Line>, String> {
    let file =
        std::fs::File::open(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = Vec::new();
    for (n, text) in std::io::BufReader::new(file).lines().enumerate() {
        let text = text.map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        if n == 0 {
            continue;
        }
        let bad = |what: &str| format!("{} line {}: {what}: '{text}'", path.display(), n + 1);
        let fields: Vec<&str> = text.split(',').collect();
        if fields.len() != 5 + Quantity::ALL.len() {
            return Err(bad(&format!(
                "{} fields, expected {}",
                fields.len(),
                5 + Quantity::ALL.len()
            )));
        }
        let number = |s: &str| -> Result<f64, String> {
            if s.is_empty() {
                Ok(f64::NAN)
            } else {
                s.parse()
                    .map_err(|_| bad(&format!("'{s}' is not a number")))
            }
        };
        let time = number(fields[0])?;
        if time < from - 1e-9 {
            continue;
        }
        let mut values = [f64::NAN; 7];
        for (v, s) in values.iter_mut().zip(&fields[5..]) {
            *v = number(s)?;
        }
        lines.push(Line {
            time,
            part: Part::named(fields[1]).ok_or_else(|| bad("unknown part"))?,
            index: fields[2]
                .parse()
                .map_err(|_| bad("the index is not a whole number"))?,
            md: number(fields[3])?,
            length: number(fields[4])?,
            values,
            torque_sign: 1.0,
        });
    }
    Ok(lines)
}

/// The lines' torque signs from `layout` (a line of no place in it keeps 1).
pub fn sign_torques(lines: &mut [Line], layout: &Layout) {
    for line in lines {
        if let Some(p) = layout
            .places
            .iter()
            .find(|p| p.part == line.part && p.index == line.index)
        {
            line.torque_sign = p.torque_sign;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_scenario() -> Scenario {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        Scenario::load(&dir.join("septimus-horizontal.toml")).expect("default")
    }

    /// Segment i lies where the string unit's own layout puts it, the bit at the deepest MD,
    /// the BHA's top where the string ends; each line of the table reads its own place's
    /// variables.
    #[test]
    fn each_segment_and_body_lies_at_its_own_measured_depth() {
        let s = default_scenario();
        let layout = Layout::of(&s);
        let config = crate::configs::drillstring_config(&s);
        let segments = fmu_drillstring::section::Segments::new(&config);
        let string: Vec<&Place> = layout
            .places
            .iter()
            .filter(|p| p.part == Part::Segment)
            .collect();
        assert_eq!(string.len(), segments.segments.len());
        for (i, (p, seg)) in string.iter().zip(&segments.segments).enumerate() {
            assert_eq!(p.index, i + 1);
            assert_eq!((p.md_top, p.md_bottom), (seg.md_top, seg.md_bottom));
        }
        let bodies: Vec<&Place> = layout
            .places
            .iter()
            .filter(|p| p.part == Part::Body)
            .collect();
        let bha: f64 = s.bha.components.iter().map(|c| c.length).sum();
        assert_eq!(
            bodies.len(),
            s.bha.components.iter().map(|c| c.bodies).sum::<usize>()
        );
        assert!((bodies[0].md_bottom - s.bit_depth()).abs() < 1e-9);
        assert!((bodies[bodies.len() - 1].md_top - (s.bit_depth() - bha)).abs() < 1e-9);
        assert!((layout.string_bottom_md - string[string.len() - 1].md_bottom).abs() < 1e-9);
        assert!((layout.string_bottom_md - (s.bit_depth() - bha)).abs() < 1e-9);
        let table = layout.snapshots(Path::new("p.csv"), 0.5, &["drillstring".into()]);
        assert_eq!(
            table.lines.len(),
            string.len(),
            "no BHA lines without a BHA"
        );
        let table = layout.snapshots(
            Path::new("p.csv"),
            0.5,
            &["drillstring".into(), "bha".into()],
        );
        let line = &table.lines[4];
        assert_eq!(
            line.labels[..3],
            ["drillstring_segment", "5", &format!("{}", string[4].md())]
        );
        assert_eq!(
            line.variables[0].as_deref(),
            Some("drillstring.segment[5].tension")
        );
        let joint = table
            .lines
            .iter()
            .find(|l| l.labels[0] == "bha_joint" && l.labels[1] == "3")
            .expect("joint 3");
        assert_eq!(joint.labels[2], format!("{}", bodies[3].md_top));
        assert_eq!(
            joint.variables[1].as_deref(),
            Some("bha.joint[3].axial_force")
        );
    }
}
