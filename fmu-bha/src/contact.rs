//! Where the BHA can touch the wall: one contact point at the centre of every tube body
//! (thesis eq 5.15) or, with `tube_contact_at_ends`, at every joint of tubes and the two ends
//! of the chain; for a stabiliser the ends of its blades, and with a bent housing its kink
//! (and the bit at its face instead of its centre).
//!
//! A blade is straight and rigid on a piecewise-rigid chain of bodies, so the points of it
//! farthest from the hole axis are the vertices of that chain inside the blade: its two ends
//! and every body joint the blade spans. Those are the stabiliser's contact points, each with
//! the blade's stiffness, damping and friction and the blade radius as the friction lever. A
//! point off the body centre (offset `s` along the body axis) moves with the body's rotation
//! and its normal force turns the body: that is what makes a stabiliser a pivot rather than
//! a fat body centre.

use serde::{Deserialize, Serialize};

use crate::body::BodyProps;
use crate::config::{ComponentKind, Config};
use crate::wall::WallParams;
use stick_slip::FrictionParams;

/// One point that may touch the wall.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct ContactPoint {
    /// Along the body axis from its centre, downhole + [m] (0: the centre, a tube).
    pub offset: f64,
    /// r_w − radius [m].
    pub clearance: f64,
    /// Distance from the body axis to the touching surface: the friction lever [m].
    pub radius: f64,
    pub wall: WallParams,
    /// The point's own friction (tangential, axial); `None`: the wall's, read from the
    /// configuration at every evaluation because its coefficients are tunable.
    pub friction: Option<[FrictionParams; 2]>,
    /// A non-rotating sleeve's bearing: the wall's friction does not turn with the pipe, the
    /// pipe turns in the sleeve against this.
    pub bearing: Option<SleeveBearing>,
}

/// The bearing between a sleeve and its mandrel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SleeveBearing {
    /// Coefficient [-] and radius [m]: the bearing torque is μ_b F_n r_b.
    pub friction: f64,
    pub radius: f64,
}

/// The contact points of every body, bit upward, and for body i the range
/// `first[i]..first[i + 1]` of its points.
pub fn points(config: &Config, props: &[BodyProps]) -> (Vec<ContactPoint>, Vec<usize>) {
    let mut points = Vec::with_capacity(props.len() + 4);
    let mut first = Vec::with_capacity(props.len() + 1);
    let mut body = 0;
    for (ci, c) in config.components.iter().enumerate() {
        let dz = c.length / c.bodies as f64;
        for k in 0..c.bodies {
            first.push(points.len());
            let p = &props[body];
            match &c.kind {
                ComponentKind::Tube => {
                    let point = |offset: f64| ContactPoint {
                        offset,
                        clearance: config.wellbore_radius - p.outer_radius,
                        radius: p.outer_radius,
                        wall: config.wall,
                        friction: None,
                        bearing: None,
                    };
                    if config.tube_contact_at_ends {
                        // Each joint once: the body below put its top end there if it is a
                        // tube at least as thick; else this body's lower end touches first.
                        let joint_has_point = body > 0
                            && (k > 0 || config.components[ci - 1].kind == ComponentKind::Tube)
                            && props[body - 1].outer_radius >= p.outer_radius;
                        if !joint_has_point {
                            points.push(point(p.half_length));
                        }
                        points.push(point(-p.half_length));
                    } else {
                        points.push(point(0.0));
                    }
                }
                ComponentKind::Sleeve(sl) => {
                    // The sleeve's two ends, centred on the component as a stabiliser's blades.
                    let (lo, hi) = (0.5 * (c.length - sl.length), 0.5 * (c.length + sl.length));
                    let (bottom, top) = (k as f64 * dz, (k + 1) as f64 * dz);
                    let eps = 1e-9 * c.length;
                    let point = |u: f64| ContactPoint {
                        offset: (k as f64 + 0.5) * dz - u,
                        clearance: config.wellbore_radius - 0.5 * sl.diameter,
                        radius: 0.5 * sl.diameter,
                        wall: config.wall,
                        friction: None,
                        bearing: Some(SleeveBearing {
                            friction: sl.bearing_friction,
                            radius: p.outer_radius,
                        }),
                    };
                    if lo >= bottom - eps && lo < top - eps {
                        points.push(point(lo));
                    }
                    if hi > bottom + eps && lo < top - eps {
                        points.push(point(hi.min(top)));
                    }
                }
                ComponentKind::Stabiliser(b) => {
                    let radius = 0.5 * b.diameter;
                    let with = |mut f: FrictionParams| {
                        if let Some(mu) = b.kinetic_friction {
                            // The blade's own kinetic coefficient, the wall's static/kinetic
                            // ratio unless its static one is given too.
                            let ratio = if f.kinetic_coefficient > 0.0 {
                                f.static_coefficient / f.kinetic_coefficient
                            } else {
                                1.0
                            };
                            f.kinetic_coefficient = mu;
                            f.static_coefficient = mu * ratio;
                        }
                        if let Some(mu) = b.static_friction {
                            f.static_coefficient = mu;
                        }
                        f
                    };
                    let point = |u: f64| ContactPoint {
                        // u upward from the component's bottom; the body centre is at (k+½)dz.
                        offset: (k as f64 + 0.5) * dz - u,
                        clearance: config.wellbore_radius - radius,
                        radius,
                        wall: WallParams {
                            stiffness: b.stiffness.unwrap_or(config.wall.stiffness),
                            damping: b.damping.unwrap_or(config.wall.damping),
                        },
                        friction: (b.static_friction.is_some() || b.kinetic_friction.is_some())
                            .then(|| {
                                [
                                    with(config.tangential_friction),
                                    with(config.axial_friction),
                                ]
                            }),
                        bearing: None,
                    };
                    let (lo, hi) = (0.5 * (c.length - b.length), 0.5 * (c.length + b.length));
                    let (bottom, top) = (k as f64 * dz, (k + 1) as f64 * dz);
                    // The blade's lower end, if in this body; then the body's top end or the
                    // blade's upper end, whichever is lower, if the blade reaches past it.
                    let eps = 1e-9 * c.length;
                    if lo >= bottom - eps && lo < top - eps {
                        points.push(point(lo));
                    }
                    if hi > bottom + eps && lo < top - eps {
                        points.push(point(hi.min(top)));
                    }
                }
            }
            body += 1;
        }
    }
    first.push(points.len());
    // A bent housing's kink is a vertex of the chain too, the first part of the housing to
    // reach the low side; body centres alone would hold it off the wall by the bend's sag.
    // (With the tubes touching at their ends it is a contact point already.)
    if let Some(j) = crate::mud_motor::bend_joint(config).filter(|_| !config.tube_contact_at_ends) {
        let p = &props[j];
        let at = first[j + 1];
        points.insert(
            at,
            ContactPoint {
                offset: -p.half_length,
                clearance: config.wellbore_radius - p.outer_radius,
                radius: p.outer_radius,
                wall: config.wall,
                friction: None,
                bearing: None,
            },
        );
        first[j + 1..].iter_mut().for_each(|f| *f += 1);
        // And the bit, tilted by about the bend, touches with its gauge at the face: the rest
        // of a bit is under gauge, and a tilted rigid bit held at its centre too would be
        // jammed between the two walls (1.5° over a 0.3 m bit is 4 mm, ten times its
        // clearance in gauge).
        if config.components[0].kind == ComponentKind::Tube {
            points[0].offset = props[0].half_length;
        }
    }
    (points, first)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Blades, Component};

    fn stabiliser(length: f64, bodies: usize, blade: f64) -> Config {
        let mut c = Config::default();
        c.components.insert(
            2,
            Component {
                kind: ComponentKind::Stabiliser(Blades::new(0.199, blade)),
                ..Component::new("stabiliser", length, bodies, 0.125, 0.06)
            },
        );
        c
    }

    fn offsets(c: &Config) -> Vec<(usize, f64)> {
        let props = crate::Bha::new(&Config {
            settle_at_start: false,
            ..c.clone()
        })
        .expect("valid")
        .body_props()
        .to_vec();
        let (pts, first) = points(c, &props);
        (0..props.len())
            .flat_map(|i| (first[i]..first[i + 1]).map(move |k| (i, k)))
            .filter(|&(i, _)| (9..9 + 3).contains(&i))
            .map(|(i, k)| (i, pts[k].offset))
            .collect()
    }

    #[test]
    fn tubes_touching_at_their_ends_have_one_point_per_joint() {
        // Bit (0.159 m), then 8 housing bodies (0.121 m, thinner: the joint is the bit's top
        // end), then the collars (0.125 m, thicker: their lower end touches too).
        let c = Config {
            tube_contact_at_ends: true,
            settle_at_start: false,
            ..Config::default()
        };
        let props = crate::Bha::new(&c).expect("valid").body_props().to_vec();
        let (pts, first) = points(&c, &props);
        let at = |i: usize| -> Vec<f64> {
            pts[first[i]..first[i + 1]]
                .iter()
                .map(|p| p.offset / props[i].half_length)
                .collect()
        };
        assert_eq!(at(0), [1.0, -1.0]);
        assert_eq!(at(1), [-1.0]);
        assert_eq!(at(8), [-1.0]);
        assert_eq!(at(9), [1.0, -1.0]);
        assert_eq!(at(10), [-1.0]);
        // One top end per body, plus the lower ends of the bit, the collars and both subs.
        assert_eq!(pts.len(), props.len() + 4);
    }

    #[test]
    fn blade_ends_and_spanned_joints_are_the_points() {
        // One 1.5 m body, 0.5 m blades centred: ends 0.25 m either side of the centre.
        let c = stabiliser(1.5, 1, 0.5);
        assert_eq!(offsets(&c)[..2], [(9, 0.25), (9, -0.25)]);
        // Three 0.5 m bodies, 1 m blades from 0.25 to 1.25 m: the lower end in body 0, the
        // joints at 0.5 and 1.0 m (each once, as the top end of the body below), the upper end
        // at the centre of body 2.
        let c = stabiliser(1.5, 3, 1.0);
        let o: Vec<(usize, f64)> = offsets(&c).into_iter().collect();
        let want = [(9, 0.0), (9, -0.25), (10, -0.25), (11, 0.0)];
        assert_eq!(o.len(), want.len(), "{o:?}");
        for ((i, s), (wi, ws)) in o.iter().zip(want) {
            assert_eq!(*i, wi);
            assert!((s - ws).abs() < 1e-12, "{o:?}");
        }
    }
}
