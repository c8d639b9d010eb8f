//! Rainflow cycle counting, ASTM E1049-85 §5.4.4 (the three-point method with the starting
//! point rule), run as a stream: reversals go in as the signal turns, closed cycles come out at
//! once, and what is left open (the residue) counts as half cycles when asked.
//!
//! Streaming is what lets a run count the rotating bending stress of every joint without
//! storing its history: the work is per turning point, the memory a fixed stack. A residue
//! longer than [`STACK`] reversals (an amplitude that grows for 30 turning points in a row)
//! has its oldest range counted as a half cycle, which is what the end of the history would
//! do to it anyway.

use serde::{Deserialize, Serialize};

/// Reversals kept open at most.
pub const STACK: usize = 32;

/// One counted range: `count` 1 (a closed cycle) or ½.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    pub range: f64,
    pub mean: f64,
    pub count: f64,
}

/// The streaming counter and its turning-point detector. Plain data: no heap, so feeding it
/// inside a step allocates nothing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rainflow {
    /// Open reversals, oldest first (`len` of them); `stack[0]` is the starting point of
    /// ASTM's rule.
    stack: [f64; STACK],
    len: usize,
    /// The running extreme since the last reversal, and whether the signal rises to it
    /// (`None` before it has moved by more than the gate from the first sample).
    candidate: Option<f64>,
    rising: Option<bool>,
    /// Turns smaller than this are not reversals (noise) [signal units].
    gate: f64,
}

impl Rainflow {
    /// No more reversals open than the stack holds (a counter read back from a serialized
    /// state may claim more).
    pub fn within_its_stack(&self) -> bool {
        self.len <= STACK
    }

    pub fn new(gate: f64) -> Self {
        Rainflow {
            stack: [0.0; STACK],
            len: 0,
            candidate: None,
            rising: None,
            gate,
        }
    }

    /// Feed one sample; every cycle it closes goes to `counted`. True when it confirmed a
    /// reversal (the residue changed).
    pub fn sample(&mut self, x: f64, counted: &mut impl FnMut(Cycle)) -> bool {
        let Some(c) = self.candidate else {
            // The first sample is the starting point, a reversal by definition.
            reversal(&mut self.stack, &mut self.len, x, counted);
            self.candidate = Some(x);
            return true;
        };
        match self.rising {
            None => {
                let first = self.stack[0];
                if (x - first).abs() > self.gate {
                    self.rising = Some(x > first);
                    self.candidate = Some(x);
                }
                false
            }
            Some(true) if x >= c => {
                self.candidate = Some(x);
                false
            }
            Some(false) if x <= c => {
                self.candidate = Some(x);
                false
            }
            Some(up) => {
                if (x - c).abs() > self.gate {
                    reversal(&mut self.stack, &mut self.len, c, counted);
                    self.rising = Some(!up);
                    self.candidate = Some(x);
                    true
                } else {
                    false
                }
            }
        }
    }

    /// The open ranges between confirmed reversals, as half cycles (ASTM: "count each range
    /// that has not been previously counted as one-half cycle"), without changing the
    /// counter. The range to the running extreme is not among them until it turns.
    pub fn residue(&self, counted: &mut impl FnMut(Cycle)) {
        for w in self.stack[..self.len].windows(2) {
            counted(half(w[0], w[1]));
        }
    }

    /// End the history at the last sample: its running extreme is the last reversal.
    pub fn finish(mut self, counted: &mut impl FnMut(Cycle)) {
        if let (Some(c), Some(_)) = (self.candidate, self.rising) {
            reversal(&mut self.stack, &mut self.len, c, counted);
        }
        self.residue(counted);
    }
}

/// ASTM E1049 §5.4.4 on a new reversal `r`.
fn reversal(stack: &mut [f64; STACK], len: &mut usize, r: f64, counted: &mut impl FnMut(Cycle)) {
    if *len == STACK {
        counted(half(stack[0], stack[1]));
        stack.copy_within(1.., 0);
        *len -= 1;
    }
    stack[*len] = r;
    *len += 1;
    while *len >= 3 {
        let n = *len;
        let (a, b, c) = (stack[n - 3], stack[n - 2], stack[n - 1]);
        let (x, y) = ((c - b).abs(), (b - a).abs());
        if x < y {
            break;
        }
        if n == 3 {
            // Y contains the starting point: half a cycle, and the start moves on.
            counted(half(a, b));
            stack.copy_within(1..3, 0);
            *len = 2;
        } else {
            counted(Cycle {
                range: y,
                mean: 0.5 * (a + b),
                count: 1.0,
            });
            stack[n - 3] = c;
            *len = n - 2;
        }
    }
}

fn half(a: f64, b: f64) -> Cycle {
    Cycle {
        range: (b - a).abs(),
        mean: 0.5 * (a + b),
        count: 0.5,
    }
}

/// Count a whole history (closed cycles and the residue's halves).
pub fn count(history: &[f64]) -> Vec<Cycle> {
    let mut cycles = Vec::new();
    let mut rf = Rainflow::new(0.0);
    for &x in history {
        rf.sample(x, &mut |c| cycles.push(c));
    }
    rf.finish(&mut |c| cycles.push(c));
    cycles
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ASTM E1049-85 Fig. 6: the history −2, 1, −3, 5, −1, 3, −4, 4, −2 and its rainflow
    /// count (range: cycles) 3: ½, 4: 1½, 6: ½, 8: 1, 9: ½, nothing else.
    #[test]
    fn astm_e1049_example() {
        let history = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
        let cycles = count(&history);
        let mut table = [0.0; 11];
        for c in &cycles {
            table[c.range.round() as usize] += c.count;
        }
        let published = [0.0, 0.0, 0.0, 0.5, 1.5, 0.0, 0.5, 0.0, 1.0, 0.5, 0.0];
        assert_eq!(table, published, "{cycles:?}");
        // The same through sampled in-between points (the detector finds the reversals).
        let mut dense = Vec::new();
        for w in history.windows(2) {
            for k in 0..10 {
                dense.push(w[0] + (w[1] - w[0]) * k as f64 / 10.0);
            }
        }
        dense.push(-2.0);
        let mut table = [0.0; 11];
        for c in count(&dense) {
            table[c.range.round() as usize] += c.count;
        }
        assert_eq!(table, published);
    }

    #[test]
    fn a_growing_amplitude_keeps_the_stack_bounded() {
        let history: Vec<f64> = (0..200)
            .map(|k| if k % 2 == 0 { k as f64 } else { -(k as f64) })
            .collect();
        let total: f64 = count(&history).iter().map(|c| c.count).sum();
        // 199 ranges, each counted once as a half cycle (none closes).
        assert!((total - 99.5).abs() < 1e-12, "{total}");
    }
}
