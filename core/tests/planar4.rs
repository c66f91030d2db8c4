//! The O(1) four-contact test (Cornellà & Suárez, ALGORITHMS.md §7.1–7.2)
//! against the general LP of `closure()`, hand-computed cases, invariances,
//! and the controller's region check.

use fixel_core::planar4::{Interval, Regions4, planar4, planar4_angles, planar4_forces};
use fixel_core::{Contact2, ContactModel, Frame, Verdict, Wrenches, closure};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn c2(p: [f64; 2], n: [f64; 2]) -> Contact2<f64> {
    Contact2 { p, n }
}

fn lp_form(cs: &[Contact2<f64>; 4]) -> Option<bool> {
    let g =
        Wrenches::<f64, 8>::from_planar(cs, ContactModel::Frictionless, Frame::default()).ok()?;
    closure(&g).ok().map(|c| c.verdict == Verdict::Form)
}

fn lp_form32(cs: &[Contact2<f32>; 4]) -> Option<bool> {
    let g =
        Wrenches::<f32, 8>::from_planar(cs, ContactModel::Frictionless, Frame::default()).ok()?;
    closure(&g).ok().map(|c| c.verdict == Verdict::Form)
}

fn unit(a: f64) -> [f64; 2] {
    [a.cos(), a.sin()]
}

/// Four random contacts: uniform points, uniform normal directions.
fn random_set(rng: &mut ChaCha8Rng) -> [Contact2<f64>; 4] {
    core::array::from_fn(|_| {
        c2(
            [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)],
            unit(rng.random_range(0.0..std::f64::consts::TAU)),
        )
    })
}

/// Four random contacts on an ellipse with its inward normals (many of them
/// form closed, some close to critical).
fn ellipse_set(rng: &mut ChaCha8Rng) -> [Contact2<f64>; 4] {
    let (a, b) = (rng.random_range(0.5..2.0), rng.random_range(0.3..1.5));
    core::array::from_fn(|_| {
        let u: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let p = [a * u.cos(), b * u.sin()];
        let n = [-b * u.cos(), -a * u.sin()];
        let l = (n[0] * n[0] + n[1] * n[1]).sqrt();
        c2(p, [n[0] / l, n[1] / l])
    })
}

/// The kernel of the 3 × 4 wrench matrix by cofactors: FC iff all four
/// cofactors are non-zero with one sign (an independent third method).
fn cofactor_form(cs: &[Contact2<f64>; 4]) -> bool {
    let w: Vec<[f64; 3]> = cs
        .iter()
        .map(|c| [c.n[0], c.n[1], c.p[0] * c.n[1] - c.p[1] * c.n[0]])
        .collect();
    let det3 = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0])
    };
    let l = [
        det3(w[1], w[2], w[3]),
        -det3(w[0], w[2], w[3]),
        det3(w[0], w[1], w[3]),
        -det3(w[0], w[1], w[2]),
    ];
    l.iter().all(|x| *x > 0.0) || l.iter().all(|x| *x < 0.0)
}

#[test]
fn square_hand_case_form_closed_with_gamma_plus_minus_one() {
    // Left (−1, ½) pushes +x, right (1, −½) pushes −x: torques −½ each;
    // bottom (½, −1) pushes +y, top (−½, 1) pushes −y: torques +½ each.
    let cs = [
        c2([-1.0, 0.5], [1.0, 0.0]),
        c2([1.0, -0.5], [-1.0, 0.0]),
        c2([0.5, -1.0], [0.0, 1.0]),
        c2([-0.5, 1.0], [0.0, -1.0]),
    ];
    let r = planar4(&cs).unwrap();
    assert!(r.spanning && r.form_closed, "{r:?}");
    // Every labelling here has an antiparallel pair: Γ_i, Γ_j = ±1 (the torque
    // of the couple left+right is −1, of bottom+top +1).
    assert!((r.margin - 1.0).abs() < 1e-12, "{r:?}");
    assert!((r.gamma[0] * r.gamma[1] + 1.0).abs() < 1e-12, "{r:?}");
    assert!((r.span_slack - 1.0).abs() < 1e-12);
    assert_eq!(lp_form(&cs), Some(true));

    // Top moved to x = ½: both couples have zero net torque → critical, not FC.
    let mut crit = cs;
    crit[3].p = [0.5, 1.0];
    let r = planar4(&crit).unwrap();
    assert!(!r.form_closed && r.margin.abs() < 1e-12, "{r:?}");
    // Top at x = 0.8: couples −1 and −0.3 turn the same way → not FC, margin −0.3.
    let mut same = cs;
    same[3].p = [0.8, 1.0];
    let r = planar4(&same).unwrap();
    assert!(!r.form_closed && (r.margin + 0.3).abs() < 1e-12, "{r:?}");
    assert_eq!(lp_form(&same), Some(false));
}

#[test]
fn non_spanning_forces_are_rejected() {
    // All normals in the upper half-plane: nothing holds the part from lifting off downwards.
    let cs = [
        c2([0.0, 0.0], unit(0.1)),
        c2([1.0, 0.0], unit(1.0)),
        c2([0.0, 1.0], unit(2.0)),
        c2([1.0, 1.0], unit(3.0)),
    ];
    let r = planar4(&cs).unwrap();
    assert!(
        !r.spanning && !r.form_closed && r.span_slack <= 0.0,
        "{r:?}"
    );
    // Three directions exactly 120° apart plus a duplicate still span.
    let cs = [
        c2([1.0, 0.0], unit(std::f64::consts::PI)),
        c2([1.0, 0.3], unit(std::f64::consts::PI)),
        c2([-0.5, 0.866], unit(-std::f64::consts::FRAC_PI_3)),
        c2([-0.5, -0.866], unit(std::f64::consts::FRAC_PI_3)),
    ];
    let r = planar4(&cs).unwrap();
    assert!(r.spanning, "{r:?}");
    assert_eq!(Some(r.form_closed), lp_form(&cs));
}

#[test]
fn beta_are_the_coordinates_of_f_rho_and_lemma1_holds() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    for _ in 0..2000 {
        let cs = random_set(&mut rng);
        let r = planar4(&cs).unwrap();
        if !r.spanning {
            continue;
        }
        let l = r.labels;
        let (fh, fk) = (cs[l.h].n, cs[l.k].n);
        // 0 < θ_k − θ_h < π  ⟺  f_h × f_k > 0 (eq. 5).
        assert!(fh[0] * fk[1] - fh[1] * fk[0] > 0.0);
        for (row, rho) in [l.i, l.j].into_iter().enumerate() {
            let [bh, bk] = r.beta[row];
            let f = cs[rho].n;
            // eqs. (1)–(2): f_ρ = β_{ρ,hk} f_h + β_{ρ,kh} f_k.
            assert!((bh * fh[0] + bk * fk[0] - f[0]).abs() < 1e-9);
            assert!((bh * fh[1] + bk * fk[1] - f[1]).abs() < 1e-9);
            // eq. (6): f_ρ in the cone opposite f_h, f_k ⟺ both β ≤ 0.
            assert!(bh <= 1e-12 && bk <= 1e-12, "{r:?}");
            // eq. (4) written with sines of the angles, as the paper does.
            let th = |v: [f64; 2]| v[1].atan2(v[0]);
            let (a_r, a_h, a_k) = (th(f), th(fh), th(fk));
            let b1 = (a_r - a_k).sin() / (a_h - a_k).sin();
            let b2 = (a_h - a_r).sin() / (a_h - a_k).sin();
            assert!((b1 - bh).abs() < 1e-9 && (b2 - bk).abs() < 1e-9);
            let tau = |c: &Contact2<f64>| c.p[0] * c.n[1] - c.p[1] * c.n[0];
            let g = b1 * tau(&cs[l.h]) + b2 * tau(&cs[l.k]) - tau(&cs[rho]);
            assert!(
                (g - r.gamma[row]).abs() < 1e-9,
                "Γ independent of the reference"
            );
        }
        checked += 1;
    }
    assert!(checked > 800);
}

/// ≥ 10^4 random four-contact sets: the β/Γ test agrees with the LP
/// everywhere outside the tolerance band, and with the cofactor test.
#[test]
fn agrees_with_lp_on_random_sets_f64() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261213);
    let (mut n, mut fc, mut band, mut disagree) = (0, 0, 0, Vec::new());
    for t in 0..24_000 {
        let cs = if t % 2 == 0 {
            random_set(&mut rng)
        } else {
            ellipse_set(&mut rng)
        };
        let r = planar4(&cs).unwrap();
        if r.marginal(1e-7) {
            band += 1;
            continue;
        }
        let lp = lp_form(&cs);
        n += 1;
        fc += usize::from(r.form_closed);
        if lp != Some(r.form_closed) || cofactor_form(&cs) != r.form_closed {
            disagree.push((cs, r, lp));
        }
    }
    assert!(
        disagree.is_empty(),
        "{} disagreements, first {:?}",
        disagree.len(),
        disagree[0]
    );
    assert!(n >= 20_000, "only {n} outside the band ({band} inside)");
    assert!(band < 50, "band too populated: {band}");
    assert!(fc > 2000 && fc < n - 2000, "a useful mix: {fc} FC of {n}");
}

#[test]
fn agrees_with_lp_on_random_sets_f32() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let (mut n, mut band, mut lp_errors) = (0, 0, 0);
    for t in 0..10_000 {
        let cs = if t % 2 == 0 {
            random_set(&mut rng)
        } else {
            ellipse_set(&mut rng)
        };
        let cs32: [Contact2<f32>; 4] = core::array::from_fn(|i| {
            let n = [cs[i].n[0] as f32, cs[i].n[1] as f32];
            Contact2 {
                p: [cs[i].p[0] as f32, cs[i].p[1] as f32],
                n,
            }
        });
        let r = planar4(&cs32).unwrap();
        let r64 = planar4(&cs).unwrap();
        if r.marginal(2e-3) || r64.marginal(2e-3) {
            band += 1;
            continue;
        }
        n += 1;
        assert_eq!(r.form_closed, r64.form_closed, "f32 vs f64 on {cs:?}");
        // The f32 LP may refuse an ill-conditioned input (an error, not a
        // verdict): count those, compare every verdict it gives.
        match lp_form32(&cs32) {
            None => lp_errors += 1,
            Some(v) => assert_eq!(v, r.form_closed, "f32 LP on {cs:?}"),
        }
    }
    assert!(n >= 9000, "{n} checked, {band} in the band");
    assert!(lp_errors < 50, "{lp_errors} f32 LP errors");
}

#[test]
fn invariant_under_relabelling_rigid_motion_and_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..2000 {
        let cs = ellipse_set(&mut rng);
        let r = planar4(&cs).unwrap();
        // Permutation.
        let perm = [2, 0, 3, 1];
        let pc: [Contact2<f64>; 4] = core::array::from_fn(|i| cs[perm[i]]);
        let rp = planar4(&pc).unwrap();
        assert_eq!(r.form_closed, rp.form_closed);
        assert!((r.margin - rp.margin).abs() < 1e-9, "{r:?} {rp:?}");
        // Rotation by 0.7 and translation by (3, −2).
        let (c, s) = (0.7f64.cos(), 0.7f64.sin());
        let rot = |v: [f64; 2]| [c * v[0] - s * v[1], s * v[0] + c * v[1]];
        let mc: [Contact2<f64>; 4] = core::array::from_fn(|i| {
            let p = rot(cs[i].p);
            c2([p[0] + 3.0, p[1] - 2.0], rot(cs[i].n))
        });
        let rm = planar4(&mc).unwrap();
        assert_eq!(r.form_closed, rm.form_closed);
        assert!((r.margin - rm.margin).abs() < 1e-9);
        // Torques about another reference through planar4_forces.
        let f: [[f64; 2]; 4] = core::array::from_fn(|i| cs[i].n);
        let tau: [f64; 4] = core::array::from_fn(|i| {
            let r = [cs[i].p[0] - 5.0, cs[i].p[1] + 1.0];
            r[0] * cs[i].n[1] - r[1] * cs[i].n[0]
        });
        let rf = planar4_forces(f, tau).unwrap();
        assert_eq!(r.form_closed, rf.form_closed);
        assert!((r.margin - rf.margin).abs() < 1e-9);
        // The angle form.
        let theta: [f64; 4] = core::array::from_fn(|i| cs[i].n[1].atan2(cs[i].n[0]));
        let ra = planar4_angles(theta, tau).unwrap();
        assert_eq!(r.form_closed, ra.form_closed);
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let mut cs = [
        c2([-1.0, 0.5], [1.0, 0.0]),
        c2([1.0, -0.5], [-1.0, 0.0]),
        c2([0.5, -1.0], [0.0, 1.0]),
        c2([-0.5, 1.0], [0.0, -1.0]),
    ];
    cs[2].n = [0.0, 2.0];
    assert!(planar4(&cs).is_err());
    cs[2].n = [f64::NAN, 1.0];
    assert!(planar4(&cs).is_err());
    cs[2].n = [0.0, 0.0];
    assert!(planar4(&cs).is_err());
    // All forces parallel: not spanning, no panic.
    let r = planar4_forces([[1.0, 0.0]; 4], [0.0, 1.0, 2.0, 3.0]).unwrap();
    assert!(!r.spanning && !r.form_closed);
    // Finite forces whose cross products overflow: an error, not a verdict
    // from infinities. Scaled down (the test is invariant) they are closed.
    let f = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];
    let tau = [0.5, -0.5, 0.5, 0.5];
    assert!(planar4_forces(f, tau).unwrap().spanning);
    let huge = f.map(|v| v.map(|x| x * 1e200));
    assert_eq!(
        planar4_forces(huge, tau).unwrap_err(),
        fixel_core::Error::Parameter("force directions so long that their cross products overflow")
    );
    // Points so far out that the torques overflow: NonFinite, as before.
    let mut far = cs;
    far[2].n = [0.0, 1.0];
    for (c, x) in far
        .iter_mut()
        .zip([-f64::MAX, f64::MAX, -f64::MAX, -f64::MAX])
    {
        c.p = [x, 0.0];
    }
    assert!(matches!(
        planar4(&far),
        Err(fixel_core::Error::NonFinite { .. })
    ));
}

#[test]
fn region_check_with_wrap_around() {
    let tau = std::f64::consts::TAU;
    let r = Regions4::new(
        [
            Interval { lo: 2.0, hi: 2.4 },
            Interval { lo: 3.9, hi: 4.3 },
            Interval {
                lo: 5.718,
                hi: 6.118,
            },
            Interval {
                lo: 6.461,
                hi: 6.861,
            },
        ],
        Some(tau),
    )
    .unwrap();
    assert!(r.contains([2.2, 4.1, 5.918, 6.661]));
    // 6.661 − 2π = 0.378: the same point of the curve.
    assert!(r.contains([2.2, 4.1, 5.918, 6.661 - tau]));
    assert!(r.contains([2.2 + tau, 4.1 - tau, 5.918, 0.2]));
    assert!(!r.contains([2.2, 4.1, 5.918, 0.6]));
    assert!(!r.contains([1.99, 4.1, 5.918, 6.661]));
    assert!(!r.contains([2.2, f64::NAN, 5.918, 6.661]));
    // Edge coordinates: no wrap.
    let e = Regions4::new([Interval { lo: 0.0, hi: 1.0 }; 4], None).unwrap();
    assert!(e.contains([0.0, 0.5, 1.0, 0.2]));
    assert!(!e.contains([0.0, 0.5, 1.0 + tau, 0.2]));
    assert!(Regions4::new([Interval { lo: 1.0, hi: 0.0 }; 4], None).is_err());
    assert!(Regions4::new([Interval { lo: 0.0, hi: 7.0 }; 4], Some(tau)).is_err());
}
