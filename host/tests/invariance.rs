//! Issue 15.4: a verdict does not depend on where the part is. Contacts
//! moved far from the origin (or a reference point far from them) leave the
//! verdict and the margin unchanged, the escape twist of an open grasp is a
//! twist of the user's frame that no contact resists, and distinct contacts
//! so far out that their coordinates are one or two ulps apart are refused
//! by name (contacts that rounding merged into one point are coincident
//! contacts as far as any program can tell).

use fixel_host::rigid::analysis::{Options, Verdict, analyse};
use fixel_host::rigid::grasp::{ContactIn, GraspError, GraspIn};

/// The square block of `examples/grasps/square_four_planar.toml`, moved by t.
fn square(t: [f64; 2]) -> Vec<ContactIn> {
    [
        ([-1.0, 0.5], [1.0, 0.0]),
        ([1.0, -0.5], [-1.0, 0.0]),
        ([0.5, -1.0], [0.0, 1.0]),
        ([-0.5, 1.0], [0.0, -1.0]),
    ]
    .iter()
    .map(|(p, n)| ContactIn {
        p: vec![p[0] + t[0], p[1] + t[1]],
        n: n.to_vec(),
    })
    .collect()
}

fn grasp(contacts: Vec<ContactIn>, reference: Option<Vec<f64>>, l: Option<f64>) -> GraspIn {
    GraspIn {
        contacts: Some(contacts),
        reference_point: reference,
        torque_scale: l,
        ..GraspIn::default()
    }
}

#[test]
fn moving_the_part_or_the_reference_point_keeps_the_verdict() {
    let opts = Options::default();
    let base = analyse(&grasp(square([0.0, 0.0]), None, None), &opts).unwrap();
    assert_eq!(base.closure, Verdict::Form);
    let t0 = base.margin.unwrap();
    for t in [1e4, 1e7, 1e10, 1e13, 1e15] {
        for (contacts, reference) in [
            (square([t, -t]), None),
            (square([0.0, 0.0]), Some(vec![t, t])),
        ] {
            for l in [None, Some(1e-300), Some(1e300)] {
                let r = analyse(&grasp(contacts.clone(), reference.clone(), l), &opts).unwrap();
                assert_eq!(r.closure, Verdict::Form, "t {t} ref {reference:?} L {l:?}");
                let m = r.margin.unwrap();
                assert!((m - t0).abs() < 1e-9, "t {t}: margin {m} vs {t0}");
            }
        }
    }
}

#[test]
fn an_open_grasp_far_away_escapes_in_the_users_frame() {
    // three of the four contacts: the block can slide in −y
    let opts = Options::default();
    for t in [0.0, 1e4, 1e8] {
        let mut cs = square([t, t]);
        cs.remove(2);
        let g = grasp(cs.clone(), None, None);
        let r = analyse(&g, &opts).unwrap();
        assert_eq!(r.closure, Verdict::NotClosed, "t {t}");
        let d = r.escape_twist.expect("escape twist");
        let (v, w) = ([d[0], d[1]], d[2]);
        // unit in the user's dual coordinates (v, L ω), L = 1
        assert!((d.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() < 1e-9);
        // no contact resists: n·(v + ω × (p − c)) ≥ 0, c the origin
        for c in &cs {
            let (p, n) = (&c.p, &c.n);
            let vel = [v[0] - w * p[1], v[1] + w * p[0]];
            let power = n[0] * vel[0] + n[1] * vel[1];
            let scale = 1.0 + (w * p[0]).abs() + (w * p[1]).abs();
            assert!(
                power >= -1e-9 * scale,
                "t {t}: contact {p:?} resists ({power})"
            );
        }
    }
}

#[test]
fn contacts_that_rounding_merged_are_refused() {
    // at 2^53 the ulp is 1 below and 2 above: the square's contacts (1
    // apart) round to points one or two ulps apart
    let t = 2f64.powi(53);
    let r = analyse(&grasp(square([t, t]), None, None), &Options::default());
    match r {
        Err(GraspError::Invalid(m)) => {
            assert!(m.contains("cannot tell them apart"), "{m}");
        }
        other => panic!("{other:?}"),
    }
}
