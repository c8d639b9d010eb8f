//! Shared helpers for the drill-string tests.
#![allow(dead_code)]

use fmu_drillstring::{Damping, DrillString, Section, SurveyStation};

pub const G: f64 = 9.81;
pub const KOP: f64 = 1720.0;
pub const BUILD_RADIUS: f64 = 294.1;

/// True vertical depth of the default well at measured depth `md`, written out from its
/// geometry (vertical, circular build to 90°, horizontal), independent of the survey code.
pub fn default_well_tvd(md: f64) -> f64 {
    let eob = KOP + BUILD_RADIUS * std::f64::consts::FRAC_PI_2;
    if md <= KOP {
        md
    } else if md <= eob {
        KOP + BUILD_RADIUS * ((md - KOP) / BUILD_RADIUS).sin()
    } else {
        KOP + BUILD_RADIUS
    }
}

/// Inclination of the default well at `md` [rad].
pub fn default_well_inclination(md: f64) -> f64 {
    ((md - KOP) / BUILD_RADIUS).clamp(0.0, std::f64::consts::FRAC_PI_2)
}

/// A vertical hole to `td`.
pub fn vertical_survey(td: f64) -> Vec<SurveyStation> {
    vec![
        SurveyStation::from_degrees(0.0, 0.0, 0.0),
        SurveyStation::from_degrees(td, 0.0, 0.0),
    ]
}

/// A uniform steel pipe section.
pub fn pipe(
    name: &str,
    length: f64,
    od: f64,
    id: f64,
    segments: usize,
    damping: Damping,
) -> Section {
    Section {
        name: name.to_string(),
        length,
        outer_diameter: od,
        inner_diameter: id,
        material: fmu_drillstring::Material::STEEL,
        damping,
        segments,
    }
}

/// Buoyed weight per metre of a section [N/m].
pub fn buoyed_weight_per_length(s: &Section, bf: f64) -> f64 {
    let area = std::f64::consts::PI / 4.0 * (s.outer_diameter.powi(2) - s.inner_diameter.powi(2));
    s.material.density * area * G * bf
}

/// Runs `seconds` in communication steps of `h`, calling `drive(t, string)` before each step
/// to set the inputs (t at the step's start), and `observe(t_end, string)` after it.
pub fn run(
    string: &mut DrillString,
    seconds: f64,
    h: f64,
    mut drive: impl FnMut(f64, &mut DrillString),
    mut observe: impl FnMut(f64, &DrillString),
) {
    let steps = (seconds / h).round() as usize;
    for n in 0..steps {
        let t = n as f64 * h;
        drive(t, string);
        string.step(h).expect("finite state");
        observe(t + h, string);
    }
}

/// Mean of `f` over the samples observed after `from` seconds.
pub struct Mean {
    pub from: f64,
    sum: f64,
    count: usize,
}

impl Mean {
    pub fn after(from: f64) -> Self {
        Mean {
            from,
            sum: 0.0,
            count: 0,
        }
    }
    pub fn add(&mut self, t: f64, value: f64) {
        if t >= self.from {
            self.sum += value;
            self.count += 1;
        }
    }
    pub fn value(&self) -> f64 {
        self.sum / self.count.max(1) as f64
    }
}

/// Moves the quill at constant `velocity` after a smooth ramp over `ramp` seconds, keeping the
/// position input consistent with the velocity.
pub struct QuillMotion {
    pub velocity: f64,
    pub speed: f64,
    pub ramp: f64,
    position: f64,
    angle: f64,
}

impl QuillMotion {
    pub fn new(velocity: f64, speed: f64, ramp: f64) -> Self {
        QuillMotion {
            velocity,
            speed,
            ramp,
            position: 0.0,
            angle: 0.0,
        }
    }

    /// Sets the top inputs for the step from `t` to `t + h`.
    pub fn drive(&mut self, t: f64, h: f64, s: &mut DrillString) {
        let f = |t: f64| {
            if t >= self.ramp {
                1.0
            } else {
                0.5 - 0.5 * (std::f64::consts::PI * t / self.ramp).cos()
            }
        };
        let (v, w) = (self.velocity * f(t), self.speed * f(t));
        s.inputs.top_position = self.position;
        s.inputs.top_angle = self.angle;
        s.inputs.top_velocity = v;
        s.inputs.top_speed = w;
        self.position += v * h;
        self.angle += w * h;
    }
}

/// Smooth 0 → 1 between `t0` and `t1`.
pub fn smooth_step(t: f64, t0: f64, t1: f64) -> f64 {
    if t <= t0 {
        0.0
    } else if t >= t1 {
        1.0
    } else {
        0.5 - 0.5 * (std::f64::consts::PI * (t - t0) / (t1 - t0)).cos()
    }
}

/// Quill driven by velocity and speed profiles, position and angle integrated from them.
pub struct QuillProfile<V: Fn(f64) -> f64, W: Fn(f64) -> f64> {
    pub velocity: V,
    pub speed: W,
    position: f64,
    angle: f64,
}

impl<V: Fn(f64) -> f64, W: Fn(f64) -> f64> QuillProfile<V, W> {
    pub fn new(velocity: V, speed: W) -> Self {
        QuillProfile {
            velocity,
            speed,
            position: 0.0,
            angle: 0.0,
        }
    }

    pub fn drive(&mut self, t: f64, h: f64, s: &mut DrillString) {
        let (v, w) = ((self.velocity)(t), (self.speed)(t));
        s.inputs.top_position = self.position;
        s.inputs.top_angle = self.angle;
        s.inputs.top_velocity = v;
        s.inputs.top_speed = w;
        self.position += v * h;
        self.angle += w * h;
    }
}

/// Slow quill motion for torque and drag: from a static start, ramp the quill to `velocity`
/// (over 2 s) and `speed` (over 5 s), and return the mean hook load and surface torque over the
/// last 5 s of `seconds`, with the string left as it ends.
pub fn torque_and_drag(
    config: &fmu_drillstring::Config,
    velocity: f64,
    speed: f64,
    seconds: f64,
) -> (f64, f64, fmu_drillstring::DrillString) {
    let mut s = fmu_drillstring::DrillString::new(config).expect("valid");
    s.settle_static();
    let mut quill = QuillProfile::new(
        |t| velocity * smooth_step(t, 0.0, 2.0),
        |t| speed * smooth_step(t, 0.0, 5.0),
    );
    let (mut hook, mut torque) = (Mean::after(seconds - 5.0), Mean::after(seconds - 5.0));
    let h = 2e-3;
    run(
        &mut s,
        seconds,
        h,
        |t, s| quill.drive(t, h, s),
        |t, s| {
            hook.add(t, s.outputs.hook_load);
            torque.add(t, s.outputs.surface_torque);
        },
    );
    (hook.value(), torque.value(), s)
}
