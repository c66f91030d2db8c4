//! Issue 15.3 and 15.4: answers that do not depend on the units or the size
//! of the numbers. Verdicts and margins are the same for wrenches scaled
//! (uniformly or row by row) by powers of two across the whole float range,
//! and the epsilon of a grasp whose nearest facet is very close to the
//! origin is that facet's distance, not a farther one's.

use fixel_core::{Contact2, ContactModel, Frame, Verdict, Wrenches, analyze, closure};

type G = Wrenches<f64, 16>;

fn raw(rows: &[Vec<f64>]) -> G {
    let refs: Vec<&[f64]> = rows.iter().map(|r| r.as_slice()).collect();
    G::from_raw(&refs).unwrap()
}

/// Xiong's planar P1..P4 plus two more wrenches: form closed, not a simplex.
fn grasp() -> Vec<Vec<f64>> {
    vec![
        vec![0.0, 1.0, 0.0],
        vec![0.0, 1.0, 1.0],
        vec![1.0, 0.0, 0.0],
        vec![-1.0, -2.0, -1.0],
        vec![0.5, -1.0, 0.25],
        vec![-0.25, 0.5, -0.75],
    ]
}

/// Every wrench of [`grasp`] times `s`.
fn all_of(s: f64) -> Vec<Vec<f64>> {
    grasp()
        .iter()
        .map(|w| w.iter().map(|x| x * s).collect())
        .collect()
}

/// The square block of the host's examples: four frictionless contacts.
fn square() -> Vec<Contact2<f64>> {
    [
        ([-1.0, 0.5], [1.0, 0.0]),
        ([1.0, -0.5], [-1.0, 0.0]),
        ([0.5, -1.0], [0.0, 1.0]),
        ([-0.5, 1.0], [0.0, -1.0]),
    ]
    .iter()
    .map(|&(p, n)| Contact2 { p, n })
    .collect()
}

fn planar(cs: &[Contact2<f64>], torque_scale: f64) -> G {
    let frame = Frame {
        torque_scale,
        ..Frame::default()
    };
    G::from_planar(cs, ContactModel::Frictionless, frame).unwrap()
}

#[test]
fn verdict_and_margin_do_not_depend_on_the_units() {
    let base = closure(&raw(&grasp())).unwrap();
    assert_eq!(base.verdict, Verdict::Form);
    let t0 = base.margin.unwrap();
    let sq0 = closure(&planar(&square(), 1.0)).unwrap().margin.unwrap();
    for k in [-1000, -600, -200, -60, 60, 200, 600, 1000] {
        let s = 2f64.powi(k);
        // every wrench scaled
        let all = all_of(s);
        // contacts with a torque scale of 2^k (torques over 2^k)
        for (g, m0) in [(raw(&all), t0), (planar(&square(), s), sq0)] {
            let c = closure(&g).unwrap();
            assert_eq!(c.verdict, Verdict::Form, "2^{k}");
            let t = c.margin.unwrap();
            assert!((t - m0).abs() <= 1e-12 * m0, "2^{k}: margin {t} vs {m0}");
            let a = analyze(&g, &Default::default()).unwrap();
            assert_eq!(a.closure.verdict, Verdict::Form, "2^{k}: analyze");
            assert!(a.singular.max.is_finite() && a.singular.max > 0.0, "2^{k}");
            // epsilon alone decides closedness the same way (in a torque
            // scale of 2^±600 the hull is flat to rounding: its epsilon is
            // then refused as numerical, never reported as 0)
            match fixel_core::epsilon(&g, 1 << 20) {
                Ok(e) => assert!(e.value > 0.0, "2^{k}: epsilon {e:?}"),
                Err(e) => assert_eq!(e, fixel_core::Error::Numerical, "2^{k}"),
            }
        }
        // and scales with the wrenches
        let e0 = fixel_core::epsilon(&raw(&grasp()), 1 << 20).unwrap().value;
        let e = fixel_core::epsilon(&raw(&all_of(s)), 1 << 20)
            .unwrap()
            .value;
        assert!((e / s - e0).abs() <= 1e-12 * e0, "2^{k}: {e} vs {e0} x {s}");
    }
    // an escape twist stays a twist no contact resists (w·d ≥ 0: every
    // contact separates or slides) whatever the torque scale
    let mut open = square();
    open.remove(2);
    for k in [0, 300, -300] {
        let g = planar(&open, 2f64.powi(k));
        let c = closure(&g).unwrap();
        assert_ne!(c.verdict, Verdict::Form);
        let t = c.escape_twist.unwrap();
        // (v, ω): the power of contact i is n·(v + ω × p)
        for cs in &open {
            let vel = [t[0] - t[2] * cs.p[1], t[1] + t[2] * cs.p[0]];
            let p = cs.n[0] * vel[0] + cs.n[1] * vel[1];
            assert!(
                p >= -1e-12 * (1.0 + t[2].abs()),
                "2^{k}: {cs:?} resists {t:?} ({p})"
            );
        }
    }
    // a force that is rounding noise stays noise: normals along ±y but for
    // cos(π/2) ≈ 6e-17 in x cannot hold the part in x, at any torque scale
    let e = std::f64::consts::FRAC_PI_2.cos();
    let noisy: Vec<Contact2<f64>> = [
        ([0.3, -1.0], [e, 1.0]),
        ([-0.3, -1.0], [-e, 1.0]),
        ([0.3, 1.0], [-e, -1.0]),
        ([-0.3, 1.0], [e, -1.0]),
    ]
    .iter()
    .map(|&(p, n)| Contact2 { p, n })
    .collect();
    for k in [0, 300, -300] {
        assert_ne!(
            closure(&planar(&noisy, 2f64.powi(k))).unwrap().verdict,
            Verdict::Form
        );
    }
}

/// a·d − b·c to about one ulp (Kahan's algorithm with a fused multiply-add).
fn det2(a: f64, b: f64, c: f64, d: f64) -> f64 {
    let w = b * c;
    let e = (-b).mul_add(c, w);
    let f = a.mul_add(d, -w);
    f + e
}

/// The true epsilon of planar wrenches: the smallest distance from the
/// origin to a hull edge, the hull edges found with accurate orientations.
fn epsilon_2d(w: &[[f64; 2]]) -> f64 {
    let mut best = f64::INFINITY;
    for (i, a) in w.iter().enumerate() {
        for (j, b) in w.iter().enumerate() {
            if i == j {
                continue;
            }
            let side = |p: &[f64; 2]| det2(b[0] - a[0], p[0] - a[0], b[1] - a[1], p[1] - a[1]);
            // a→b with every wrench on its left (or on it) is a hull edge
            if w.iter().all(|p| side(p) >= 0.0) {
                let d = det2(a[0], b[0], a[1], b[1]).abs() / (b[0] - a[0]).hypot(b[1] - a[1]);
                best = best.min(d);
            }
        }
    }
    best
}

/// Found by an outside check (exact rational hulls): epsilon below 1e-8 of
/// the largest wrench was reported from a farther facet, up to 4e7 times
/// too large, because the facet test's tolerance did not scale with the
/// plane. It must be the nearest facet's distance to within the test's
/// documented tolerance, 8·n·eps of the largest wrench.
#[test]
fn epsilon_near_the_boundary_is_the_nearest_facet() {
    let cases: [&[[f64; 2]]; 2] = [
        &[
            [-0.7, 0.1],
            [0.0975, -0.02],
            [-0.56197315, 0.094534493],
            [0.195046604, -0.0328105208],
        ],
        &[
            [160000000.0, 330000000.0],
            [-423583948.0, -859311030.0],
            [244819386.5834, 496657150.0],
            [-340000000.0, -685000000.0],
        ],
    ];
    for w in cases {
        let rows: Vec<Vec<f64>> = w.iter().map(|r| r.to_vec()).collect();
        let g = raw(&rows);
        let a = analyze(&g, &Default::default()).unwrap();
        assert_eq!(a.closure.verdict, Verdict::Form);
        let e = a.epsilon.unwrap().unwrap().value;
        let want = epsilon_2d(w);
        let wmax = w.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
        assert!(
            want < 1e-8 * wmax,
            "a near-degenerate case: {want} vs {wmax}"
        );
        assert!(
            (e - want).abs() <= 8.0 * 2.0 * f64::EPSILON * wmax,
            "epsilon {e}, nearest facet {want} ({:.3e} of the largest wrench)",
            want / wmax
        );
    }
}
