//! The papers' worked examples (Xiong, Ding & Wang 2002), as restated in
//! ALGORITHMS.md §2.2–2.5, including its errata.

use fixel_core::{
    Contact3, ContactModel, Frame, Options, Verdict, Wrenches, analyze, closure, simplex_grasp,
};

type G = Wrenches<f64, 64>;

fn raw(ws: &[&[f64]]) -> G {
    G::from_raw(ws).unwrap()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn xiong_planar_three_contacts_not_closed_with_escape_twist() {
    // P1 = (0,1,0), P2 = (0,1,1), P3 = (1,0,0): not form closed.
    let g = raw(&[&[0.0, 1.0, 0.0], &[0.0, 1.0, 1.0], &[1.0, 0.0, 0.0]]);
    let c = closure(&g).unwrap();
    assert_eq!(c.verdict, Verdict::NotClosed);
    assert_eq!(c.rank, 3);
    assert!(c.c_determinate);
    assert!(c.margin.is_none(), "0 is not in conv G");
    let d = c.escape_twist.unwrap();
    // No contact resists it: every w·d ≥ 0 and d ≠ 0; it lies in the freedom
    // cone whose extreme rays (outer-normal convention) are (0,0,-1), (-1,0,0),
    // (0,-1,1): with our inward convention the cone is their negatives.
    for w in g.columns() {
        let s: f64 = w.iter().zip(d.iter()).map(|(a, b)| a * b).sum();
        assert!(s >= -1e-12, "a contact resists the escape twist: {s}");
    }
    // d is a non-negative combination of (0,0,1), (1,0,0), (0,1,-1).
    // In that basis the coefficients are (d2 + d1, d0, d1); all must be >= 0.
    assert!(
        d[0] >= -1e-12 && d[1] >= -1e-12 && d[2] + d[1] >= -1e-12,
        "{d:?}"
    );
}

#[test]
fn xiong_planar_four_contacts_simplex_grasp() {
    // Adding P4 = (-1,-2,-1) = -(P1+P2+P3) completes form closure.
    let g = raw(&[
        &[0.0, 1.0, 0.0],
        &[0.0, 1.0, 1.0],
        &[1.0, 0.0, 0.0],
        &[-1.0, -2.0, -1.0],
    ]);
    let a = analyze(&g, &Options::default()).unwrap();
    assert_eq!(a.closure.verdict, Verdict::Form);
    assert!(a.closure.escape_twist.is_none());
    assert!(close(a.closure.margin.unwrap(), 0.25, 1e-12));
    let s = a.simplex.unwrap();
    for l in &s.lambda[..4] {
        assert!(close(*l, 0.25, 1e-12), "{l}");
    }
    assert!(close(s.max, 0.25, 1e-12) && close(s.min, 0.25, 1e-12));
    assert!(close(s.volume, 2.0 / 3.0, 1e-12), "volume {}", s.volume);
    // Prop. 1: a clamp force of 10 on P4 gives 10 on every contact.
    let f = s.scaled_to(3, 10.0).unwrap();
    assert!(f[..4].iter().all(|x| close(*x, 10.0, 1e-9)));
}

fn sphere_contacts(points: &[[f64; 3]]) -> G {
    // Unit sphere, inward normals n = -p.
    let cs: Vec<Contact3<f64>> = points
        .iter()
        .map(|p| {
            let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            let u = [p[0] / l, p[1] / l, p[2] / l];
            Contact3 {
                p: u,
                n: [-u[0], -u[1], -u[2]],
            }
        })
        .collect();
    G::from_spatial(&cs, ContactModel::Frictionless, Frame::default()).unwrap()
}

#[test]
fn sphere_tetrahedron_relative_closure_in_3d() {
    let g = sphere_contacts(&[[1., 1., 1.], [1., -1., -1.], [-1., 1., -1.], [-1., -1., 1.]]);
    let a = analyze(&g, &Options::default()).unwrap();
    assert_eq!(a.closure.verdict, Verdict::Relative { rank: 3 });
    assert!(!a.closure.c_determinate);
    // The escape twists are the rotations (the forces pass through the centre).
    let d = a.closure.escape_twist.unwrap();
    assert!(d[..3].iter().all(|x| x.abs() < 1e-12), "{d:?}");
    let s = a.simplex.unwrap();
    assert!(s.lambda[..4].iter().all(|l| close(*l, 0.25, 1e-12)));
    assert!(
        close(s.volume, 8.0 * 3f64.sqrt() / 27.0, 1e-12),
        "{}",
        s.volume
    );
    assert!(close(a.closure.margin.unwrap(), 0.25, 1e-12));
}

#[test]
fn sphere_great_circle_triangle_relative_closure_in_2d() {
    let h = 3f64.sqrt() / 2.0;
    let g = sphere_contacts(&[[1., 0., 0.], [-0.5, h, 0.], [-0.5, -h, 0.]]);
    let a = analyze(&g, &Options::default()).unwrap();
    assert_eq!(a.closure.verdict, Verdict::Relative { rank: 2 });
    let s = a.simplex.unwrap();
    assert!(s.lambda[..3].iter().all(|l| close(*l, 1.0 / 3.0, 1e-12)));
    assert!(
        close(s.volume, 3.0 * 3f64.sqrt() / 4.0, 1e-12),
        "{}",
        s.volume
    );
}

#[test]
fn sphere_antipodal_pair_relative_closure_in_1d() {
    let g = sphere_contacts(&[[0., 0., 1.], [0., 0., -1.]]);
    let a = analyze(&g, &Options::default()).unwrap();
    assert_eq!(a.closure.verdict, Verdict::Relative { rank: 1 });
    let s = a.simplex.unwrap();
    assert!(s.lambda[..2].iter().all(|l| close(*l, 0.5, 1e-12)));
    assert!(
        close(s.volume, 2.0, 1e-12),
        "segment [-1, 1] has length 2: {}",
        s.volume
    );
}

/// Xiong §3.5 cylinder: raw 4-D wrenches (f_x, f_y, m_x, m_y) of five
/// contacts at angles 0°, 72°, …, 288° and heights z.
fn cylinder(z: [f64; 5]) -> G {
    let cols: Vec<[f64; 4]> = (0..5)
        .map(|i| {
            let t = (72.0 * i as f64).to_radians();
            [t.cos(), t.sin(), -z[i] * t.sin(), z[i] * t.cos()]
        })
        .collect();
    let refs: Vec<&[f64]> = cols.iter().map(|c| &c[..]).collect();
    G::from_raw(&refs).unwrap()
}

fn assert_uniform(g: &G) {
    let s = simplex_grasp(g).unwrap().expect("a simplex grasp");
    for l in &s.lambda[..5] {
        assert!(close(*l, 0.2, 1e-6), "lambda {:?}", &s.lambda[..5]);
    }
    assert_eq!(closure(g).unwrap().verdict, Verdict::Form);
}

#[test]
fn cylinder_g1_uniform_at_corrected_ratio_not_printed_one() {
    // z2 = z5, z3 = z4, z3/z2 = 1/φ² = 0.381966 (the paper prints 0.62).
    let r = 0.381_966_011_250_105_1;
    assert_uniform(&cylinder([0.0, 1.0, r, r, 1.0]));
    // The printed 0.62 does not give a uniform distribution.
    let s = simplex_grasp(&cylinder([0.0, 1.0, 0.62, 0.62, 1.0]))
        .unwrap()
        .unwrap();
    assert!(s.lambda[..5].iter().any(|l| (l - 0.2).abs() > 1e-3));
}

#[test]
fn cylinder_g2_and_g3_uniform_as_printed() {
    let p = 0.618_033_988_749_894_9;
    assert_uniform(&cylinder([0.0, p, p, 0.0, 1.0]));
    assert_uniform(&cylinder([0.0, 0.0, 1.0, -p, 1.0]));
}

#[test]
fn cylinder_volume_matches_the_reproducible_printed_value() {
    // §4.5: 3.0781/4! with the printed pattern (0.62) scaled to z2 = z5 = 2.
    let s = simplex_grasp(&cylinder([0.0, 2.0, 1.24, 1.24, 2.0]))
        .unwrap()
        .unwrap();
    assert!(close(s.volume * 24.0, 3.0781, 2e-4), "{}", s.volume * 24.0);
    // Scaling z by 2 scales det by exactly 4 (two moment rows).
    let s1 = simplex_grasp(&cylinder([0.0, 1.0, 0.62, 0.62, 1.0]))
        .unwrap()
        .unwrap();
    assert!(close(s.volume / s1.volume, 4.0, 1e-9));
}
