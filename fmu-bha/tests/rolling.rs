//! Thesis §5.3.2: a short heavy shaft (Ø101.6 mm, 100 mm long, 8e4 kg/m³) in a 180 mm wall
//! driven by T = A sin(5 t) about its axis rolls without slip while the friction holds: its
//! whirl speed is −spin · r_o/(r_w − r_o); a larger torque rolls it further, 40 N·m all the way
//! round. Contact 1.3e8 N/m, 2e3 N·s/m (the §5.3.1 validation), μ_s 0.6 / μ_k 0.5 (the
//! LS-DYNA FS/FD).

use fmu_bha::{Bha, Component, Config, FrictionMode, Material, MotorMode, TopBoundary};

const RO: f64 = 0.0508;
const RW: f64 = 0.09;

fn shaft() -> Config {
    let mut c = Config {
        components: vec![Component::new("shaft", 0.1, 1, 2.0 * RO, 0.0)],
        material: Material {
            youngs_modulus: 2.1e11,
            shear_modulus: 8.08e10,
            density: 8.0e4,
            poisson_ratio: 0.3,
        },
        wellbore_radius: RW,
        buoyancy_factor: 1.0,
        friction_mode: FrictionMode::Separate,
        fluid_lateral_damping: 0.0,
        fluid_axial_damping: 0.0,
        fluid_spin_damping: 0.0,
        ..Config::default()
    };
    c.wall.stiffness = 1.3e8;
    c.wall.damping = 2e3;
    for f in [&mut c.tangential_friction, &mut c.axial_friction] {
        f.static_coefficient = 0.6;
        f.kinetic_coefficient = 0.5;
    }
    c.mud_motor.mode = MotorMode::None;
    c.top.boundary = TopBoundary::Free;
    c
}

struct Roll {
    /// Max |whirl + spin·r_o/(r_w − r_o)| / |spin·r_o/(r_w − r_o)| over samples rolling.
    worst_ratio_error: f64,
    rolling_samples: usize,
    /// Range of the unwrapped whirl angle over the run [rad].
    excursion: f64,
    /// Range over the first half period of the torque (the first roll, t < π/5 s) [rad].
    first_roll: f64,
}

fn roll(amplitude: f64) -> Roll {
    let mut bha = Bha::new(&shaft()).expect("valid shaft");
    let h = 1e-4;
    let (mut worst, mut samples) = (0.0f64, 0usize);
    let mut prev = bha.outputs.bodies[0].whirl_angle;
    let (mut angle, mut lo, mut hi, mut first) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut was_stuck = false;
    for k in 0..(4.0 / h) as usize {
        bha.inputs.bit_drive_torque = amplitude * (5.0 * k as f64 * h).sin();
        bha.step(h).expect("step");
        let b = bha.outputs.bodies[0];
        let mut d = b.whirl_angle - prev;
        d -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
        angle += d;
        prev = b.whirl_angle;
        lo = lo.min(angle);
        hi = hi.max(angle);
        if (k as f64 + 1.0) * h <= std::f64::consts::PI / 5.0 {
            first = hi - lo;
        }
        let rolling_whirl = -b.spin_speed * RO / (RW - RO);
        // The stick spring lets the contact point creep at up to v_threshold = 5e-4 m/s, i.e.
        // v_threshold/(r_o |spin|) of the rolling speed: below 1 % for |spin| > 1 rad/s.
        // "Rolling": the stick has held over the whole last step (the flag is set inside the
        // step, so the sample right after a slip or an impact is not yet rolling).
        let stuck = b.in_contact && !b.sliding;
        let rolling = stuck && was_stuck;
        was_stuck = stuck;
        if rolling && b.spin_speed.abs() > 1.0 {
            samples += 1;
            worst = worst.max((b.whirl_speed - rolling_whirl).abs() / rolling_whirl.abs());
        }
    }
    Roll {
        worst_ratio_error: worst,
        rolling_samples: samples,
        excursion: hi - lo,
        first_roll: first,
    }
}

#[test]
fn rolls_without_slip_and_further_with_more_torque() {
    let runs: Vec<Roll> = [20.0, 30.0, 40.0].iter().map(|&a| roll(a)).collect();
    for (a, r) in [20, 30, 40].iter().zip(&runs) {
        eprintln!(
            "{a} sin(5t) N·m: whirl-speed error while rolling {:.3} % over {} samples, first roll {:.0}°, whirl excursion in 4 s {:.0}°",
            100.0 * r.worst_ratio_error,
            r.rolling_samples,
            r.first_roll.to_degrees(),
            r.excursion.to_degrees()
        );
        assert!(r.rolling_samples > 500);
        assert!(r.worst_ratio_error < 0.02);
    }
    assert!(runs[0].first_roll < runs[1].first_roll && runs[1].first_roll < runs[2].first_roll);
    // 40 N·m rolls over the whole circumference (thesis Fig 5.17(c)).
    assert!(
        runs[2].excursion > std::f64::consts::TAU,
        "{}",
        runs[2].excursion
    );
}
