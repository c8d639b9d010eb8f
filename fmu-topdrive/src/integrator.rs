//! Classical fourth-order Runge–Kutta on a fixed-size state (no allocation).

/// One RK4 step of size `h` from `(t, x)` for dx/dt = f(t, x).
pub fn rk4_step<const N: usize>(
    x: &mut [f64; N],
    t: f64,
    h: f64,
    mut f: impl FnMut(f64, &[f64; N]) -> [f64; N],
) {
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &axpy(x, 0.5 * h, &k1));
    let k3 = f(t + 0.5 * h, &axpy(x, 0.5 * h, &k2));
    let k4 = f(t + h, &axpy(x, h, &k3));
    for i in 0..N {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

fn axpy<const N: usize>(x: &[f64; N], a: f64, k: &[f64; N]) -> [f64; N] {
    let mut out = *x;
    for i in 0..N {
        out[i] += a * k[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_oscillator_fourth_order() {
        // x'' = −x over one period; error falls ≈ 16× when h halves.
        let run = |n: usize| {
            let h = 2.0 * std::f64::consts::PI / n as f64;
            let mut x = [1.0, 0.0];
            for k in 0..n {
                rk4_step(&mut x, k as f64 * h, h, |_, s| [s[1], -s[0]]);
            }
            (x[0] - 1.0).abs() + x[1].abs()
        };
        let ratio = run(50) / run(100);
        assert!((12.0..20.0).contains(&ratio), "convergence ratio {ratio}");
    }
}
