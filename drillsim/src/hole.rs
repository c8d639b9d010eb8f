//! The hole and the BHA's outer surface along it, as the orbit plot draws them: the wall at
//! the hole's radius and, at each probe, the circle the tool's centre can move in (the hole's
//! radius less the tool's outer radius there). From the scenario's `[well]` and
//! `[[bha.components]]`, the same values the BHA unit's contact is built from.

/// The hole's radius and the BHA's outer radius along it, bit upward.
#[derive(Debug, Clone, PartialEq)]
pub struct Hole {
    /// [m]
    pub radius: f64,
    /// Stretches of the BHA, each (from, to) behind the bit face [m] and the radius of what
    /// touches the wall there [m]: a tube's outer radius, a stabiliser's or sleeve's over its
    /// blades or sleeve (which are centred on their component).
    pub tool: Vec<(f64, f64, f64)>,
}

impl Hole {
    /// The hole and the BHA of a scenario.
    pub fn of(hole_radius: f64, components: &[fmu_bha::Component]) -> Hole {
        use fmu_bha::ComponentKind;
        let mut tool = Vec::new();
        let mut bottom = 0.0;
        for c in components {
            let top = bottom + c.length;
            tool.push((bottom, top, 0.5 * c.outer_diameter));
            let centred = |length: f64, diameter: f64| {
                let middle = bottom + 0.5 * c.length;
                (middle - 0.5 * length, middle + 0.5 * length, 0.5 * diameter)
            };
            match c.kind {
                ComponentKind::Tube => {}
                ComponentKind::Stabiliser(b) => tool.push(centred(b.length, b.diameter)),
                ComponentKind::Sleeve(s) => tool.push(centred(s.length, s.diameter)),
            }
            bottom = top;
        }
        Hole {
            radius: hole_radius,
            tool,
        }
    }

    /// The outer radius of the tool `distance` behind the bit face [m]: the largest of what
    /// is there (blades over their mandrel). `None` above the BHA.
    pub fn tool_radius(&self, distance: f64) -> Option<f64> {
        // A probe's distance is rounded in its description; a hair's tolerance keeps the bit
        // face (0) and a component's top on the BHA.
        let eps = 1e-6;
        self.tool
            .iter()
            .filter(|(from, to, _)| distance >= from - eps && distance <= to + eps)
            .map(|(_, _, r)| *r)
            .reduce(f64::max)
    }

    /// The radius the tool's centre can move in `distance` behind the bit [m]: the hole's
    /// radius less the tool's outer radius there.
    pub fn clearance(&self, distance: f64) -> Option<f64> {
        self.tool_radius(distance).map(|r| self.radius - r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_bha::{Blades, Component, ComponentKind};

    #[test]
    fn the_clearance_is_the_hole_less_what_touches_the_wall_there() {
        let stabiliser = Component {
            kind: ComponentKind::Stabiliser(Blades::new(0.210, 0.5)),
            ..Component::new("stabiliser", 1.5, 1, 0.165, 0.07)
        };
        let hole = Hole::of(
            0.108,
            &[
                Component::new("bit", 0.3, 1, 0.2159, 0.0),
                stabiliser,
                Component::new("collars", 9.0, 3, 0.165, 0.07),
            ],
        );
        let near = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-12);
        assert!(near(hole.clearance(0.0), 0.108 - 0.10795));
        // The stabiliser's mandrel below its blades, then the blades (0.3 + 0.5 to 0.3 + 1.0).
        assert!(near(hole.clearance(0.4), 0.108 - 0.0825));
        assert!(near(hole.clearance(1.05), 0.108 - 0.105));
        assert!(near(hole.clearance(5.0), 0.108 - 0.0825));
        assert_eq!(hole.clearance(11.0), None, "above the BHA");
    }
}
