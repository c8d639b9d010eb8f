//! Thesis §5.4: a 100 m drill pipe in a horizontal hole, turning at 16 rad/s under a growing
//! axial load, goes straight → sinusoidal (snaking) → helical (whirling); the thesis has 150 kN
//! snaking and 200 kN whirling with about six coils. The rig and how the shape is read are in
//! `common/buckling.rs`: the load grows from the bit end while the top connection holds the
//! pipe axially and turns it; snaking is a 40° wave of the contact line round the hole, the
//! first coil a full turn, both more than 20 m from the ends.
//!
//! Reference loads for this pipe (EI 5.64e5 N·m², w 189 N/m, r_c 0.0492 m; `formulas()`):
//! Dawson–Paslay sinusoidal 93.1 kN; Chen–Lin–Cheatham helical 131.7 kN; Wu–Juvkam-Wold fully
//! developed helix 170.3 kN.
//!
//! Touching at the body centres (eq 5.15, the default) the first coil moves with the mesh
//! (137.5 / 117.5 kN at 50 / 100 bodies, this rig): a chain coiling round the hole holds its
//! joints up to 3 mm into the wall (2 m bodies), and the free end's last contact sits half a
//! body short of its tip. Touching at the body ends (`tube_contact_at_ends`) it converges; the
//! 200-body point is `cargo run --release -p fmu-bha --example buckling_mesh -- 200` (its
//! figures in docs/MODEL.md, V4).

mod common;

use common::buckling::{formulas, pipe, ramp};

#[test]
fn snaking_and_first_coil_converge_with_the_body_count() {
    // Quasi-static: 5 kN/s; at half that rate the loads move by < 3 % (50 bodies).
    let runs: Vec<(usize, common::buckling::Onsets)> = [50, 100]
        .into_iter()
        .map(|n| (n, ramp(&pipe(n, true), 5e3, 160e3, true)))
        .collect();
    let [sinusoidal, helical, developed] = formulas();
    eprintln!(
        "formulas: sinusoidal {:.1} kN, helical {:.1} … {:.1} kN",
        sinusoidal / 1e3,
        helical / 1e3,
        developed / 1e3
    );
    for (n, on) in &runs {
        eprintln!("{n} bodies: {on:?}");
        let snake = on.snaking.expect("snakes");
        let coil = on.first_coil.expect("coils");
        // Snaking between the sinusoidal and the helical onset; the first full coil between
        // the helical onset and the fully developed helix. Quasi-statically the coil forms at
        // the helical onset itself (130.5 kN at 2.5 kN/s, 133 at 5 kN/s: 50 bodies), so that
        // edge of the band is taken with the 3 % by which the ramp rate moves it.
        assert!((sinusoidal..helical).contains(&snake), "{n} bodies: {on:?}");
        assert!(
            (0.97 * helical..developed).contains(&coil),
            "{n} bodies: {on:?}"
        );
    }
    let (a, b) = (&runs[0].1, &runs[1].1);
    for (what, x, y) in [
        ("snaking", a.snaking, b.snaking),
        ("first coil", a.first_coil, b.first_coil),
    ] {
        let (x, y) = (x.unwrap_or(0.0), y.unwrap_or(0.0));
        assert!(
            (x - y).abs() <= 0.05 * x.min(y),
            "{what}: {:.1} kN at 50 bodies, {:.1} kN at 100",
            x / 1e3,
            y / 1e3
        );
    }
}

#[test]
fn straight_then_snaking_then_helical() {
    // The thesis's picture at its 50 bodies and a faster ramp (25 kN/s) to 200 kN.
    let on = ramp(&pipe(50, true), 25e3, 200e3, false);
    eprintln!("{on:?}");
    let snake = on.snaking.expect("snakes");
    let coil = on.first_coil.expect("coils");
    assert!(snake < 150e3 && snake < coil, "{on:?}");
    assert!((3.0..=8.0).contains(&on.coils_at_end), "{on:?}");
}
