//! The hot step allocates nothing (workspace sized once), and the same inputs give bitwise the
//! same outputs (DESIGN.md invariants).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use fmu_bha::{Bha, Config};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn drilling(bha: &mut Bha, steps: std::ops::Range<usize>) {
    for k in steps {
        bha.inputs.top_speed = 5.2;
        bha.inputs.top_angle = 5.2e-4 * k as f64;
        bha.inputs.bit_force = 1e5;
        bha.inputs.bit_torque = 2e3;
        bha.step(1e-4).expect("step");
    }
}

#[test]
fn step_does_not_allocate_and_is_deterministic() {
    let mut a = Bha::new(&Config::default()).expect("default BHA");
    let mut b = a.clone();
    drilling(&mut a, 0..10);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    drilling(&mut a, 10..510);
    let during = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert_eq!(during, 0, "{during} allocations in 500 steps");
    drilling(&mut b, 0..510);
    assert_eq!(a.outputs, b.outputs);
    assert!(a
        .state
        .iter()
        .zip(&b.state)
        .all(|(x, y)| x.position == y.position && x.angular_velocity == y.angular_velocity));
}
