//! The v-grip test and its quality against the closure LP and closed forms.

use fixel_core::vgrip::{
    Groove, Kind, Notch, contacts, contacts_3d, sensitivity, sensitivity_3d,
    sensitivity_closed_form, test,
};
use fixel_core::{ContactModel, Frame, Verdict, Wrenches, closure};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn dir(a: f64) -> [f64; 2] {
    [a.cos(), a.sin()]
}

/// A random notch: vertex in [-1,1]², cone N = cone(n1, n2) of opening
/// `open` in (0, π) around `axis`.
fn notch(rng: &mut ChaCha8Rng, axis: f64, r: f64) -> Notch<f64> {
    let v = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
    let open = rng.random_range(0.05..PI - 0.05);
    let n1 = dir(axis - open / 2.0);
    let n2 = dir(axis + open / 2.0);
    Notch::new(v, n1, n2, r).unwrap()
}

/// A random pair: half the time with cones aimed roughly along the jaw line,
/// so that many pairs are grips.
fn pair(rng: &mut ChaCha8Rng) -> (Notch<f64>, Notch<f64>) {
    let r = if rng.random_bool(0.5) {
        0.0
    } else {
        rng.random_range(0.0..0.2)
    };
    if rng.random_bool(0.5) {
        let (xa, xb) = (
            rng.random_range(0.0..2.0 * PI),
            rng.random_range(0.0..2.0 * PI),
        );
        let a = notch(rng, xa, r);
        let b = notch(rng, xb, r);
        (a, b)
    } else {
        // Aim: place b's vertex, then aim cones at the other centre (±noise).
        let va: [f64; 2] = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let vb = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let ang = (vb[1] - va[1]).atan2(vb[0] - va[0]);
        let flip = if rng.random_bool(0.5) { 0.0 } else { PI };
        let mk = |rng: &mut ChaCha8Rng, v: [f64; 2], axis: f64| {
            let open = rng.random_range(0.05..PI - 0.05);
            let axis = axis + rng.random_range(-1.2..1.2);
            Notch::new(v, dir(axis - open / 2.0), dir(axis + open / 2.0), r).unwrap()
        };
        let a = mk(rng, va, ang + flip);
        let b = mk(rng, vb, ang + PI + flip);
        (a, b)
    }
}

fn lp_closure(a: &Notch<f64>, b: &Notch<f64>) -> (Verdict, Option<[f64; 4]>) {
    let cs = contacts(a, b);
    let g =
        Wrenches::<f64, 4>::from_planar(&cs, ContactModel::Frictionless, Frame::default()).unwrap();
    let c = closure(&g).unwrap();
    (c.verdict, c.forces)
}

#[test]
fn vgrip_test_agrees_with_closure_lp_on_20000_random_placements() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut grips, mut contracting, mut expanding, mut skipped) = (0, 0, 0, 0);
    let n = 20_000;
    for i in 0..n {
        let (a, b) = pair(&mut rng);
        let t = test(&a, &b).unwrap();
        if t.margin.abs() < 1e-6 {
            skipped += 1;
            continue;
        }
        let (verdict, forces) = lp_closure(&a, &b);
        let closed = verdict == Verdict::Form;
        assert_eq!(
            closed,
            t.kind.is_some(),
            "instance {i}: LP {verdict:?}, test {t:?}, a {a:?}, b {b:?}"
        );
        if let Some(kind) = t.kind {
            grips += 1;
            // Jaw a's net force on the part points toward b when contracting.
            let l = forces.unwrap();
            let u = [b.centre[0] - a.centre[0], b.centre[1] - a.centre[1]];
            let fa = [
                l[0] * a.normals[0][0] + l[1] * a.normals[1][0],
                l[0] * a.normals[0][1] + l[1] * a.normals[1][1],
            ];
            let along = fa[0] * u[0] + fa[1] * u[1];
            match kind {
                Kind::Contracting => {
                    contracting += 1;
                    assert!(along > 0.0, "instance {i}: contracting but f_a·u = {along}");
                }
                Kind::Expanding => {
                    expanding += 1;
                    assert!(along < 0.0, "instance {i}: expanding but f_a·u = {along}");
                }
            }
        }
    }
    // The sample must exercise both verdicts and both kinds.
    assert!(grips > 2000 && n - skipped - grips > 2000, "grips {grips}");
    assert!(contracting > 500 && expanding > 500);
    assert!(skipped < n / 100, "skipped {skipped}");
}

#[test]
fn vgrip_test_f32_agrees_with_f64() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..2000 {
        let (a, b) = pair(&mut rng);
        let t = test(&a, &b).unwrap();
        if t.margin.abs() < 1e-3 {
            continue;
        }
        let f = |x: [f64; 2]| [x[0] as f32, x[1] as f32];
        let a32 = Notch::<f32>::new(
            f(a.vertex),
            f(a.normals[0]),
            f(a.normals[1]),
            a.radius as f32,
        )
        .unwrap();
        let b32 = Notch::<f32>::new(
            f(b.vertex),
            f(b.normals[0]),
            f(b.normals[1]),
            b.radius as f32,
        )
        .unwrap();
        assert_eq!(test(&a32, &b32).unwrap().kind, t.kind);
    }
}

#[test]
fn jaw_centre_is_at_distance_r_from_both_edges_on_the_free_side() {
    // L-shaped part (CCW): reflex vertex (1,1) between (2,1) and (1,2).
    let n: Notch<f64> = Notch::from_corner([2.0, 1.0], [1.0, 1.0], [1.0, 2.0], 0.25)
        .unwrap()
        .unwrap();
    assert!((n.centre[0] - 1.25).abs() < 1e-12 && (n.centre[1] - 1.25).abs() < 1e-12);
    assert_eq!(n.normals, [[0.0, -1.0], [-1.0, 0.0]]);
    // A convex corner is no notch.
    assert!(
        Notch::from_corner([0.0, 0.0], [2.0, 0.0], [2.0, 1.0], 0.1)
            .unwrap()
            .is_none()
    );
    // r/sin(φ/2) along the bisector: φ = 90° here.
    let dist = ((n.centre[0] - 1.0).powi(2) + (n.centre[1] - 1.0).powi(2)).sqrt();
    assert!((dist - 0.25 / n.half_opening_sin()).abs() < 1e-12);
}

#[test]
fn symmetric_contracting_grip_has_the_hand_computed_sensitivity() {
    // a at the origin, b at (d, 0); normals at ±β from the jaw line.
    for &(beta, d) in &[(0.3, 1.0), (0.7, 2.5), (1.2, 0.4)] {
        let a = Notch::new([0.0, 0.0], dir(-beta), dir(beta), 0.0).unwrap();
        let b = Notch::new([d, 0.0], dir(PI + beta), dir(PI - beta), 0.0).unwrap();
        assert_eq!(test(&a, &b).unwrap().kind, Some(Kind::Contracting));
        let r = sensitivity(&a, &b, Kind::Contracting).unwrap();
        let expect = 1.0 / (d * beta.tan());
        assert!((r - expect).abs() < 1e-9 * expect, "{r} vs {expect}");
        // Swapping the jaws and flipping to an expanding grip (cones reversed).
        let a2 = Notch::new([0.0, 0.0], dir(PI - beta), dir(PI + beta), 0.0).unwrap();
        let b2 = Notch::new([d, 0.0], dir(beta), dir(-beta), 0.0).unwrap();
        assert_eq!(test(&a2, &b2).unwrap().kind, Some(Kind::Expanding));
        let r2 = sensitivity(&a2, &b2, Kind::Expanding).unwrap();
        assert!((r2 - expect).abs() < 1e-9 * expect, "{r2} vs {expect}");
    }
}

#[test]
fn sensitivity_lp_matches_closed_form_on_random_grips() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    while checked < 2000 {
        let (a, b) = pair(&mut rng);
        let t = test(&a, &b).unwrap();
        let Some(kind) = t.kind else { continue };
        if t.margin < 1e-3 {
            continue;
        }
        let lp = sensitivity(&a, &b, kind).unwrap();
        let cf = sensitivity_closed_form(&a, &b);
        let rel = (lp - cf).abs() / cf;
        worst = worst.max(rel);
        assert!(rel < 1e-7, "LP {lp} vs closed form {cf}: a {a:?} b {b:?}");
        checked += 1;
    }
    assert!(worst < 1e-7);
}

#[test]
fn sensitivity_scales_as_one_over_size_and_is_rotation_invariant() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut checked = 0;
    while checked < 200 {
        let (a, b) = pair(&mut rng);
        let Some(kind) = test(&a, &b).unwrap().kind else {
            continue;
        };
        let r = sensitivity(&a, &b, kind).unwrap();
        let (s, th) = (rng.random_range(0.1..10.0), rng.random_range(0.0..2.0 * PI));
        let tf = |n: &Notch<f64>| {
            let rot = |p: [f64; 2]| {
                [
                    th.cos() * p[0] - th.sin() * p[1],
                    th.sin() * p[0] + th.cos() * p[1],
                ]
            };
            let v = rot(n.vertex);
            Notch::new(
                [s * v[0] + 3.0, s * v[1] - 2.0],
                rot(n.normals[0]),
                rot(n.normals[1]),
                s * n.radius,
            )
            .unwrap()
        };
        let (a2, b2) = (tf(&a), tf(&b));
        assert_eq!(test(&a2, &b2).unwrap().kind, Some(kind));
        let r2 = sensitivity(&a2, &b2, kind).unwrap();
        assert!((r2 * s - r).abs() < 1e-7 * r, "{r2}·{s} vs {r}");
        checked += 1;
    }
}

#[test]
fn sensitivity_of_a_non_grip_is_an_error() {
    let a = Notch::new([0.0, 0.0], dir(-0.3), dir(0.3), 0.0).unwrap();
    // b's cone points away from a: not a grip.
    let b = Notch::new([1.0, 0.0], dir(-0.3), dir(0.3), 0.0).unwrap();
    assert_eq!(test(&a, &b).unwrap().kind, None);
    assert!(sensitivity(&a, &b, Kind::Contracting).is_err());
}

fn closure_3d(a: &Notch<f64>, b: &Notch<f64>, g: Groove<f64>) -> Verdict {
    let cs = contacts_3d(a, b, g).unwrap();
    let w = Wrenches::<f64, 8>::from_spatial(&cs, ContactModel::Frictionless, Frame::default())
        .unwrap();
    closure(&w).unwrap().verdict
}

#[test]
fn vg_grip_3d_closure_iff_planar_vgrip_and_cone_angle_strictly_inside() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let (mut pos, mut neg) = (0, 0);
    for _ in 0..600 {
        let (a0, b0) = pair(&mut rng);
        // Grooved jaws need a radius (or thickness) to resist rotation about the jaw line.
        let r = rng.random_range(0.02..0.2);
        let a = Notch::new(a0.vertex, a0.normals[0], a0.normals[1], r).unwrap();
        let b = Notch::new(b0.vertex, b0.normals[0], b0.normals[1], r).unwrap();
        let t = test(&a, &b).unwrap();
        if t.margin.abs() < 1e-4 {
            continue;
        }
        let h = if rng.random_bool(0.5) {
            0.0
        } else {
            rng.random_range(0.0..0.05)
        };
        for deg in [5.0, 20.0, 45.0, 70.0, 85.0] {
            let g = Groove {
                cone_angle: f64::to_radians(deg),
                half_thickness: h,
            };
            let v = closure_3d(&a, &b, g);
            assert_eq!(v == Verdict::Form, t.kind.is_some(), "ψ {deg}: {v:?} {t:?}");
            if t.kind.is_some() {
                pos += 1;
            } else {
                neg += 1;
            }
        }
        if t.kind.is_some() {
            for deg in [0.0, 90.0] {
                let g = Groove {
                    cone_angle: f64::to_radians(deg),
                    half_thickness: h,
                };
                assert_ne!(closure_3d(&a, &b, g), Verdict::Form, "ψ {deg} must fail");
            }
        }
    }
    assert!(pos > 500 && neg > 500, "{pos} {neg}");
}

#[test]
fn vg_grip_3d_sensitivity_is_finite_for_grips_and_scales_as_one_over_size() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut checked = 0;
    while checked < 100 {
        let (a0, b0) = pair(&mut rng);
        let r = rng.random_range(0.02..0.2);
        let a = Notch::new(a0.vertex, a0.normals[0], a0.normals[1], r).unwrap();
        let b = Notch::new(b0.vertex, b0.normals[0], b0.normals[1], r).unwrap();
        let t = test(&a, &b).unwrap();
        let Some(kind) = t.kind else { continue };
        if t.margin < 1e-3 {
            continue;
        }
        let g = Groove {
            cone_angle: rng.random_range(0.2..1.3),
            half_thickness: 0.01,
        };
        let s3 = sensitivity_3d(&a, &b, kind, g)
            .unwrap_or_else(|e| panic!("{e:?} {a:?} {b:?} {g:?} {kind:?}"));
        assert!(s3.q.is_finite() && s3.q > 0.0);
        assert_eq!(s3.q, s3.r_x.max(s3.r_y).max(s3.r_z));
        // Scale everything by s: every R scales by 1/s.
        let s = 2.44;
        let sc = |n: &Notch<f64>| {
            Notch::new(
                [s * n.vertex[0], s * n.vertex[1]],
                n.normals[0],
                n.normals[1],
                s * n.radius,
            )
            .unwrap()
        };
        let g2 = Groove {
            cone_angle: g.cone_angle,
            half_thickness: s * g.half_thickness,
        };
        let s3b = sensitivity_3d(&sc(&a), &sc(&b), kind, g2).unwrap();
        for (x, y) in [(s3.r_x, s3b.r_x), (s3.r_y, s3b.r_y), (s3.r_z, s3b.r_z)] {
            assert!((x - s * y).abs() <= 1e-7 * x.max(1e-12), "{x} vs {s}·{y}");
        }
        checked += 1;
    }
}
