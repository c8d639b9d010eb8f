//! A panic inside a call from C reaches no panic hook (issue 22): the default hook printed
//! "thread … panicked at …" and a backtrace note on the importer's stderr, beside the line the
//! guard logs. Its own test binary: the hooks are the process's.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

#[test]
fn a_panic_in_the_guard_prints_nothing_and_one_outside_still_reaches_the_hook() {
    let printed = Arc::new(AtomicUsize::new(0));
    let count = printed.clone();
    std::panic::set_hook(Box::new(move |_| {
        count.fetch_add(1, Ordering::SeqCst);
    }));
    assert!(fmi2::api::catch_panic(|| panic!("inside")).is_err());
    assert_eq!(printed.load(Ordering::SeqCst), 0);
    assert_eq!(fmi2::api::catch_panic(|| 7).expect("no panic"), 7);
    assert!(std::panic::catch_unwind(|| panic!("outside")).is_err());
    assert_eq!(printed.load(Ordering::SeqCst), 1);
}
