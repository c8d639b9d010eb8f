//! The kicks' implicit torsional dampers: the joints' about the body axes and the top link's,
//! which explicit would set the internal step on the light drill-pipe bodies.

use crate::body::BodyProps;

/// Backward Euler over `h` of the torsional dampers alone on the bodies' spins (in: after the
/// explicit part of the kick; out: after the dampers): (I_z + h L) ω' = I_z ω + h c_top ω_top,
/// L the dampers' tridiagonal matrix (joint j between body j and j + 1), c_top the top link's
/// damper and ω_top the speed it pulls towards. Stable for any h·c/I_z, exact in a steady slip.
/// The matrix is factored once per h (Thomas algorithm); a solve is then two passes of
/// multiply–adds, no division.
#[derive(Debug, Clone, Default)]
pub(crate) struct SpinDampers {
    h: f64,
    c_top: f64,
    inertia: Vec<f64>,
    /// h times the damper below body i (0 for the bit).
    below: Vec<f64>,
    /// The forward sweep's −above/pivot and 1/pivot.
    sweep: Vec<f64>,
    inv_pivot: Vec<f64>,
}

impl SpinDampers {
    /// `dampers[j]`: joint j's torsional damper (0 at a bearing) [N·m·s/rad].
    pub(crate) fn new(props: &[BodyProps], dampers: &[f64], c_top: f64, h: f64) -> Self {
        let n = props.len();
        let mut f = SpinDampers {
            h,
            c_top,
            inertia: props.iter().map(|p| p.inertia[2]).collect(),
            below: vec![0.0; n],
            sweep: vec![0.0; n],
            inv_pivot: vec![0.0; n],
        };
        for i in 0..n {
            let above = if i + 1 < n { h * dampers[i] } else { 0.0 };
            let mut pivot = f.inertia[i] + above;
            if i > 0 {
                f.below[i] = h * dampers[i - 1];
                pivot += f.below[i] * (1.0 + f.sweep[i - 1]);
            }
            if i + 1 == n {
                pivot += h * c_top;
            }
            f.sweep[i] = -above / pivot;
            f.inv_pivot[i] = 1.0 / pivot;
        }
        f
    }

    pub(crate) fn step(&self) -> f64 {
        self.h
    }

    /// Solve in place: `spin(&mut bodies[i])` is ω_z of body i, bit first (the bodies'
    /// states themselves in the kicks, so no copy of the spins is kept).
    pub(crate) fn solve<T>(&self, bodies: &mut [T], spin: fn(&mut T) -> &mut f64, w_top: f64) {
        let n = bodies.len();
        let mut prev = 0.0;
        for (i, b) in bodies.iter_mut().enumerate() {
            let w = spin(b);
            let mut rhs = self.inertia[i] * *w + self.below[i] * prev;
            if i + 1 == n {
                rhs += self.h * self.c_top * w_top;
            }
            prev = rhs * self.inv_pivot[i];
            *w = prev;
        }
        for i in (0..n.saturating_sub(1)).rev() {
            let w = spin(&mut bodies[i]);
            prev = *w - self.sweep[i] * prev;
            *w = prev;
        }
    }
}
