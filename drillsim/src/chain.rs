//! drillsim's own chain of units, as its exporter writes them: topdrive → drillstring → bha →
//! bitrock, found by file name in an output directory, connected as docs/PORTS.md §3 says. A
//! missing unit is bridged (without a BHA, `drillstring.bottom_*` drives `bitrock.bit_*`), and
//! when the top of the chain is missing a [`Prescribed`] source drives the first unit's upper
//! port with the scenario's motion. (`drillsim run --ssp` needs none of this: the SSP says
//! what is connected to what.)

use std::path::{Path, PathBuf};

use fmi2::port;
use master::slave::Slave;
use master::source::{Motion, Prescribed};
use master::system::{System, ROLES};

use crate::scenario::Scenario;

fn position(unit: &str) -> Option<usize> {
    ROLES.iter().position(|r| *r == unit)
}

/// The `.fmu` in `dir` that plays `part` in the chain: the first of the units that may play it
/// (`units.rs`: for `bitrock`, `bitrock.fmu` or the other law's `bitrock_rgd.fmu`), loaded
/// under the part's name, so its variables are `bitrock.*` in the results.
pub fn unit_fmu(dir: &Path, part: &str) -> Option<PathBuf> {
    crate::units::ids_for(part)
        .iter()
        .map(|n| dir.join(format!("{n}.fmu")))
        .find(|p| p.exists())
}

/// Load the FMU of every unit of the chain that exists in `dir` (except `skip`).
pub fn load_fmus(
    dir: &Path,
    skip: &[String],
    isolation: master::isolated::Isolation,
) -> Result<Vec<Box<dyn Slave>>, String> {
    let mut units: Vec<Box<dyn Slave>> = Vec::new();
    for role in ROLES {
        if let Some(path) = unit_fmu(dir, role).filter(|_| !skip.iter().any(|s| s == role)) {
            units.push(master::isolated::load(&path, role, isolation)?);
        }
    }
    if units.is_empty() {
        return Err(format!(
            "no unit FMUs (topdrive, drillstring, bha, bitrock) in {}",
            dir.display()
        ));
    }
    Ok(units)
}

/// What the prescribed-motion source gives when the top of the chain is missing: the bit's
/// speed (top drive plus mud motor) and the steady feed at which the scenario's bit–rock law
/// drills at the WOB setpoint (eq 3.34, or RGD's closed form), so a bit–rock unit alone settles
/// at it.
pub fn source_motion(s: &Scenario, first_unit: &str) -> Result<Motion, String> {
    let motor = if s.bha.mud_motor.mode == fmu_bha::mud_motor::MotorMode::None {
        0.0
    } else {
        s.bha.mud_motor.speed
    };
    let bit_speed = s.operation.speed_setpoint + motor;
    let speed = if first_unit == "bitrock" {
        bit_speed
    } else {
        s.operation.speed_setpoint
    };
    let law = crate::units::bit_rock_law(s)?;
    let velocity = (law.steady_rop)(s, s.operation.wob_setpoint, bit_speed)?;
    let p = &s.top_drive.pumps;
    let on = if s.operation.pumps_on { 1.0 } else { 0.0 };
    Ok(Motion {
        velocity,
        speed,
        flow_mean: on * p.mean_flow_rate,
        flow_amplitude: on * p.pulsation_amplitude,
        flow_frequency: p.pulsation_frequency,
    })
}

/// Where each unit of a chain sits: the chain's order of the given units (indices into
/// them), the place of each (a source's first when the top drive is missing), and the port the
/// source drives.
pub struct Layout {
    pub order: Vec<usize>,
    pub places: Vec<Option<port::Role>>,
    pub source: Option<&'static str>,
}

/// The chain of the units named `names` (each a role, docs/PORTS.md §3): ordered top to bottom,
/// a source above the first when the top drive is missing.
pub fn layout(names: &[&str]) -> Result<Layout, String> {
    if let Some(unknown) = names.iter().find(|n| position(n).is_none()) {
        return Err(format!(
            "unknown unit '{unknown}': the chain is {}",
            ROLES.join(", ")
        ));
    }
    let mut order: Vec<usize> = (0..names.len()).collect();
    order.sort_by_key(|&i| position(names[i]));
    if order.windows(2).any(|w| names[w[0]] == names[w[1]]) {
        return Err("a unit appears twice".into());
    }
    let mut places: Vec<Option<port::Role>> = order
        .iter()
        .filter_map(|&i| port::role(names[i]).copied())
        .map(Some)
        .collect();
    let Some(Some(first)) = places.first().copied() else {
        return Err("no units to simulate".into());
    };
    let source = first.upper.map(|upper| upper.port);
    if source.is_some() {
        places.insert(0, None);
    }
    Ok(Layout {
        order,
        places,
        source,
    })
}

/// Order `units` along the chain, add a source if the top drive is missing ([`layout`]), and
/// connect them by the port declaration (`master::system::connect`). `motion` is what the
/// source prescribes.
pub fn assemble(units: Vec<Box<dyn Slave>>, motion: Motion) -> Result<System, String> {
    let names: Vec<&str> = units.iter().map(|u| u.name()).collect();
    let layout = layout(&names)?;
    let mut units: Vec<Option<Box<dyn Slave>>> = units.into_iter().map(Some).collect();
    let mut slaves: Vec<Box<dyn Slave>> = Vec::new();
    if let Some(port) = layout.source {
        slaves.push(Box::new(Prescribed::new(port, motion)));
    }
    slaves.extend(layout.order.iter().filter_map(|&i| units[i].take()));
    master::system::connect(slaves, &layout.places).map_err(String::from)
}

#[cfg(test)]
mod tests {
    use super::*;
    use master::slave::InProcess;
    use master::{run, Options, Recording, Scheme};

    /// The master's source and loop with a real unit (the master's own tests use mock units):
    /// the bit–rock unit alone, driven at a steady feed and speed for 3 s, settles at its law's
    /// closed-form WOB.
    #[test]
    fn a_source_drives_the_bit_rock_unit_to_its_closed_form_steady_state() {
        let params = fmu_bitrock::BitRockParams {
            profile_amplitude: 0.0,
            ..Default::default()
        };
        let unit = InProcess::<fmu_bitrock::BitRock>::new("bitrock", &params).expect("valid");
        let motion = Motion {
            velocity: 5e-3,
            speed: 18.9,
            flow_mean: 0.0,
            flow_amplitude: 0.0,
            flow_frequency: 0.0,
        };
        let mut system = assemble(vec![Box::new(unit)], motion).expect("assembled");
        let options = Options {
            start: 0.0,
            stop: 3.0,
            step: 1e-4,
            record_interval: 1e-2,
            progress: false,
            overrides: Vec::new(),
            schedule: Vec::new(),
            scheme: Scheme::GaussSeidel,
            ports_only: false,
            recording: Recording::default(),
        };
        let r = run(&mut system, &options).expect("ran");
        let expect = fmu_bitrock::bit_rock::steady_state(&params, 5e-3, 18.9);
        let wob = r.series("bitrock.bit_force").expect("recorded");
        let last = wob[wob.len() - 1];
        assert!(
            ((last - expect.wob) / expect.wob).abs() < 1e-3,
            "WOB {last} vs {}",
            expect.wob
        );
        assert_eq!(r.rows.len(), 301);
        assert!(r.stopped.is_none());
    }

    /// Without a BHA the string sits on the bit: below the source's motion at its top, the
    /// chain connects it to the bit–rock unit as the declared link does, optional extensions
    /// included (both units offer them), and the mud flow to the string.
    #[test]
    fn without_a_bha_the_string_sits_on_the_bit_as_the_declared_link() {
        let string =
            InProcess::<fmu_drillstring::DrillStringUnit>::new("drillstring", &Default::default())
                .expect("string");
        let bit =
            InProcess::<fmu_bitrock::BitRock>::new("bitrock", &Default::default()).expect("bit");
        let motion = Motion {
            velocity: 0.0,
            speed: 5.0,
            flow_mean: 0.0,
            flow_amplitude: 0.0,
            flow_frequency: 0.0,
        };
        let system = assemble(vec![Box::new(bit), Box::new(string)], motion).expect("assembled");
        let names: Vec<&str> = system.slaves.iter().map(|s| s.name()).collect();
        assert_eq!(names, ["source", "drillstring", "bitrock"]);
        let got: Vec<(usize, &str, usize, &str)> = system
            .connections
            .iter()
            .map(|c| (c.from, c.from_var.as_str(), c.to, c.to_var.as_str()))
            .collect();
        let mut want: Vec<(usize, String, usize, String)> = fmi2::port::MOTION
            .iter()
            .map(|q| {
                let name = format!("top_{}", q.suffix);
                (0, name.clone(), 1, name)
            })
            .collect();
        let link = fmi2::port::LINKS
            .iter()
            .find(|l| l.upper.name == "drillstring" && l.lower.name == "bitrock")
            .expect("declared");
        for w in link.wires() {
            let (from, to) = if w.from_upper { (1, 2) } else { (2, 1) };
            want.push((from, w.from, to, w.to));
        }
        want.push((0, "mud_flow_rate".into(), 1, "mud_flow_rate".into()));
        let want: Vec<(usize, &str, usize, &str)> = want
            .iter()
            .map(|(a, b, c, d)| (*a, b.as_str(), *c, d.as_str()))
            .collect();
        assert_eq!(got, want);
        assert_eq!(got.len(), 4 + 16 + 1);
    }
}
