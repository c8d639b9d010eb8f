//! The hot step allocates nothing (STYLE: workspaces sized at construction).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use fmu_drillstring::{Config, DrillString, FrictionMode};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_does_not_allocate() {
    for mode in [FrictionMode::Separate, FrictionMode::Combined] {
        let mut c = Config::default();
        c.agitator.enabled = true;
        c.friction.mode = mode;
        let mut s = DrillString::new(&c).expect("valid");
        s.inputs.mud_flow_rate = 0.022;
        s.inputs.bottom_force = -40e3;
        s.settle_static();
        s.inputs.top_speed = 5.2;
        s.inputs.top_velocity = -0.1;
        s.step(1e-4).expect("finite");
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..1000 {
            s.step(1e-4).expect("finite");
            s.update_outputs(0.0);
        }
        let during = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(during, 0, "{mode:?}: {during} allocations in 1000 steps");
    }
}
