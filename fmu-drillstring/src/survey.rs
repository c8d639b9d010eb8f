//! Well path from survey stations by the minimum-curvature method.
//!
//! Between two stations the path is the circular arc tangent to both station directions
//! (the standard minimum-curvature assumption, e.g. SPE 84246). Coordinates are north, east and
//! true vertical depth (z down), so gravity points along +z.

use serde::{Deserialize, Serialize};

/// A 3-vector in (north, east, down) [m] or a unit direction.
pub type Vec3 = [f64; 3];

pub(crate) fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn add_scaled(a: Vec3, s: f64, b: Vec3) -> Vec3 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

pub(crate) fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// One survey station.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SurveyStation {
    /// measured depth along the hole [m]
    #[serde(deserialize_with = "quantity::de::length")]
    pub md: f64,
    /// inclination from vertical [rad]
    #[serde(deserialize_with = "quantity::de::angle")]
    pub inclination: f64,
    /// azimuth from north, clockwise seen from above [rad]
    #[serde(deserialize_with = "quantity::de::angle")]
    pub azimuth: f64,
}

impl SurveyStation {
    /// A station given in the units of a survey sheet (m, degrees, degrees).
    pub fn from_degrees(md: f64, inclination_deg: f64, azimuth_deg: f64) -> Self {
        SurveyStation {
            md,
            inclination: inclination_deg.to_radians(),
            azimuth: azimuth_deg.to_radians(),
        }
    }

    fn tangent(&self) -> Vec3 {
        let (si, ci) = self.inclination.sin_cos();
        let (sa, ca) = self.azimuth.sin_cos();
        [si * ca, si * sa, ci]
    }
}

/// The thesis's default well (Appx A config IX, Appx C build constants): vertical to the
/// kick-off point at 1720 m, build with radius 294.1 m to 90°, horizontal to `td`.
pub fn default_well(td: f64) -> Vec<SurveyStation> {
    let kop = 1720.0;
    let radius = 294.1;
    let end_of_build = kop + radius * std::f64::consts::FRAC_PI_2;
    vec![
        SurveyStation::from_degrees(0.0, 0.0, 0.0),
        SurveyStation::from_degrees(kop, 0.0, 0.0),
        SurveyStation::from_degrees(end_of_build, 90.0, 0.0),
        SurveyStation::from_degrees(td.max(end_of_build + 1.0), 90.0, 0.0),
    ]
}

/// A point of the well path: where it is and which way it points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// position (north, east, TVD) [m]
    pub position: Vec3,
    /// unit tangent, pointing downhole
    pub tangent: Vec3,
}

/// The interpolated well path. Built once from validated stations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WellPath {
    stations: Vec<SurveyStation>,
    /// position of each station (north, east, TVD) [m]
    positions: Vec<Vec3>,
}

impl WellPath {
    /// Integrates station positions by minimum curvature. The stations must be validated
    /// (at least one, MD strictly increasing, finite); see `Config::validate`.
    pub fn new(stations: &[SurveyStation]) -> Self {
        let mut positions = Vec::with_capacity(stations.len());
        let mut p = [0.0, 0.0, stations.first().map_or(0.0, |s| s.md)];
        positions.push(p);
        for w in stations.windows(2) {
            let (t1, t2) = (w[0].tangent(), w[1].tangent());
            let ds = w[1].md - w[0].md;
            let dogleg = dogleg(t1, t2);
            // ratio factor RF = 2/β·tan(β/2) → 1 for a straight interval
            let rf = if dogleg < 1e-9 {
                1.0
            } else {
                2.0 / dogleg * (dogleg / 2.0).tan()
            };
            let half = 0.5 * ds * rf;
            p = add_scaled(add_scaled(p, half, t1), half, t2);
            positions.push(p);
        }
        WellPath {
            stations: stations.to_vec(),
            positions,
        }
    }

    /// Each interval between stations: its top and bottom MD [m] and its dogleg severity,
    /// the dogleg over the interval's length [rad/m].
    pub fn dogleg_severities(&self) -> Vec<(f64, f64, f64)> {
        self.stations
            .windows(2)
            .map(|w| {
                let beta = dogleg(w[0].tangent(), w[1].tangent());
                (w[0].md, w[1].md, beta / (w[1].md - w[0].md))
            })
            .collect()
    }

    /// Measured depth of the last station [m].
    pub fn end_md(&self) -> f64 {
        self.stations.last().map_or(0.0, |s| s.md)
    }

    /// Position and tangent at measured depth `md`; beyond the last station the path goes on
    /// straight, above the first it is straight too.
    pub fn at(&self, md: f64) -> PathPoint {
        let n = self.stations.len();
        if n == 0 {
            return PathPoint {
                position: [0.0, 0.0, md],
                tangent: [0.0, 0.0, 1.0],
            };
        }
        // interval index k such that stations[k].md <= md < stations[k+1].md
        let k = match self.stations.iter().rposition(|s| s.md <= md) {
            None => {
                let s = &self.stations[0];
                let t = s.tangent();
                return PathPoint {
                    position: add_scaled(self.positions[0], md - s.md, t),
                    tangent: t,
                };
            }
            Some(k) if k + 1 == n => {
                let s = &self.stations[k];
                let t = s.tangent();
                return PathPoint {
                    position: add_scaled(self.positions[k], md - s.md, t),
                    tangent: t,
                };
            }
            Some(k) => k,
        };
        let (s1, s2) = (&self.stations[k], &self.stations[k + 1]);
        let (t1, t2) = (s1.tangent(), s2.tangent());
        let ds = s2.md - s1.md;
        let f = (md - s1.md) / ds;
        let beta = dogleg(t1, t2);
        if beta < 1e-9 {
            return PathPoint {
                position: add_scaled(self.positions[k], md - s1.md, t1),
                tangent: t1,
            };
        }
        // On the arc: t(φ) = [sin(β−φ) t1 + sin φ t2] / sin β, and the position is the integral
        // of t over the arc length ds·φ/β.
        let phi = f * beta;
        let sb = beta.sin();
        let (a, b) = (((beta - phi).sin()) / sb, phi.sin() / sb);
        let tangent = [
            a * t1[0] + b * t2[0],
            a * t1[1] + b * t2[1],
            a * t1[2] + b * t2[2],
        ];
        let r = ds / beta; // radius of the arc
                           // p(φ) = p1 + r/sin β·[(cos(β−φ) − cos β) t1 + (1 − cos φ) t2]
        let c1 = r * ((beta - phi).cos() - beta.cos()) / sb;
        let c2 = r * (1.0 - phi.cos()) / sb;
        let position = add_scaled(add_scaled(self.positions[k], c1, t1), c2, t2);
        PathPoint { position, tangent }
    }
}

/// Angle between two unit tangents [rad], robust near 0.
pub fn dogleg(t1: Vec3, t2: Vec3) -> f64 {
    // atan2(|t1×t2|, t1·t2) keeps precision for small doglegs where acos does not.
    let c = [
        t1[1] * t2[2] - t1[2] * t2[1],
        t1[2] * t2[0] - t1[0] * t2[2],
        t1[0] * t2[1] - t1[1] * t2[0],
    ];
    norm(c).atan2(dot(t1, t2))
}

/// Geometry of one segment's span of the path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpanGeometry {
    /// mean inclination (of the chord) [rad]
    pub inclination: f64,
    /// mean azimuth (of the chord) [rad]
    pub azimuth: f64,
    /// dogleg over the span [rad]
    pub dogleg: f64,
    /// t_bottom − t_top = ∫κ⃗ ds over the span: the curvature vector times the length [-]
    pub tangent_change: Vec3,
    /// unit mean tangent (chord direction)
    pub mean_tangent: Vec3,
    /// true vertical depth gained over the span [m]
    pub tvd_span: f64,
    /// largest inclination at the span's ends [rad]
    pub max_inclination: f64,
}

impl WellPath {
    /// Geometry of the span between measured depths `top` and `bottom`.
    pub fn span(&self, top: f64, bottom: f64) -> SpanGeometry {
        let (a, b) = (self.at(top), self.at(bottom));
        let chord = sub(b.position, a.position);
        let len = norm(chord);
        let mean_tangent = if len > 1e-12 {
            [chord[0] / len, chord[1] / len, chord[2] / len]
        } else {
            a.tangent
        };
        let inclination = mean_tangent[2].clamp(-1.0, 1.0).acos();
        let azimuth = mean_tangent[1]
            .atan2(mean_tangent[0])
            .rem_euclid(std::f64::consts::TAU);
        let inc_a = a.tangent[2].clamp(-1.0, 1.0).acos();
        let inc_b = b.tangent[2].clamp(-1.0, 1.0).acos();
        SpanGeometry {
            inclination,
            azimuth,
            dogleg: dogleg(a.tangent, b.tangent),
            tangent_change: sub(b.tangent, a.tangent),
            mean_tangent,
            tvd_span: chord[2],
            max_inclination: inc_a.max(inc_b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_well_has_the_thesis_geometry() {
        let path = WellPath::new(&default_well(4346.2));
        let (kop, r) = (1720.0, 294.1);
        let eob = kop + r * std::f64::consts::FRAC_PI_2;
        let p = path.at(eob);
        assert!(
            (p.position[2] - (kop + r)).abs() < 1e-9,
            "TVD at end of build {}",
            p.position[2]
        );
        assert!((p.position[0] - r).abs() < 1e-9);
        assert!((p.tangent[0] - 1.0).abs() < 1e-12);
        // halfway round the build: TVD = KOP + R sin 45°, north = R (1 − cos 45°)
        let m = path.at(kop + r * std::f64::consts::FRAC_PI_4);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert!((m.position[2] - (kop + r * s)).abs() < 1e-9);
        assert!((m.position[0] - r * (1.0 - s)).abs() < 1e-9);
        let span = path.span(kop, eob);
        assert!((span.dogleg - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((span.tvd_span - r).abs() < 1e-9);
    }

    #[test]
    fn three_d_interval_matches_the_ratio_factor_formula() {
        // a turning and dropping interval; the station positions are the textbook formula and
        // interpolation must land on them and stay on the arc (|p − centre| = R)
        let s = [
            SurveyStation::from_degrees(1000.0, 30.0, 40.0),
            SurveyStation::from_degrees(1100.0, 50.0, 80.0),
        ];
        let path = WellPath::new(&s);
        let end = path.at(1100.0 - 1e-9);
        let (t1, t2) = (s[0].tangent(), s[1].tangent());
        let beta = dogleg(t1, t2);
        let rf = 2.0 / beta * (beta / 2.0).tan();
        let expected = add_scaled(add_scaled([0.0, 0.0, 1000.0], 50.0 * rf, t1), 50.0 * rf, t2);
        assert!(
            norm(sub(end.position, expected)) < 1e-6,
            "{:?} vs {:?}",
            end.position,
            expected
        );
        assert!(norm(sub(end.tangent, t2)) < 1e-9);
        // the span's tangent change is the curvature vector times the length: |Δt| = 2 sin(β/2)
        let span = path.span(1000.0, 1100.0);
        assert!((norm(span.tangent_change) - 2.0 * (beta / 2.0).sin()).abs() < 1e-9);
        assert!((span.dogleg - beta).abs() < 1e-9);
    }
}
