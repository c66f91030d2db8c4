//! Grasps sampled on meshes: antipodal geometry on a box, epsilons of
//! grasps through the centre against a closed form on a box, a cylinder
//! and a sphere, scale invariance bit for bit, thread independence, and
//! the batch path against the single-grasp analysis.

use fixel_host::rigid::analysis::{Options, Verdict, analyse};
use fixel_host::rigid::grasp::{ContactIn, GraspIn, ModelIn};
use fixel_host::sampling::antipodal::jaws;
use fixel_host::sampling::rank::Stage;
use fixel_host::sampling::robust::Uncertainty;
use fixel_host::sampling::{Candidate, Request, SampleError, sample, score};
use fixel_host::solid::shapes::{cuboid, cylinder, sphere};
use fixel_host::solid::{Solid, Soup, Units};

const MU: f64 = 0.5;
const EDGES: u8 = 8;
const R: f64 = 5.0;

fn solid(s: Soup) -> Solid {
    Solid::new(s, Units::Mm).unwrap()
}

fn request(s: &Solid, fingers: usize, samples: usize) -> Request {
    let model = if fingers == 2 {
        ModelIn::SoftPatch {
            mu: MU,
            edges: EDGES,
            radius: R,
            axis: None,
        }
    } else {
        ModelIn::Coulomb {
            mu: MU,
            edges: EDGES,
            axis: None,
        }
    };
    Request {
        fingers,
        samples,
        attempts: 200 * samples,
        model,
        max_width: f64::INFINITY,
        torque_scale: s.radius,
        robust: Uncertainty {
            trials: 10,
            position_sigma: 0.01 * s.diagonal,
            rotation_sigma: 0.05,
            mu_sigma: 0.1,
            epsilon: true,
        },
        seed: 7,
        threads: 2,
    }
}

fn quiet(_: Stage, _: usize, _: usize) {}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The Ferrari–Canny epsilon of two soft-patch contacts facing each other
/// at ±A along a line through the centre of mass, torques divided by L.
///
/// In coordinates (f_t, R90ᵀτ_t/L, f_n, τ_n/L) the cone edges are
/// (μe, ±λμe, ∓1, 0) with λ = A/L and the patch moments (0, 0, 0, ±k),
/// k = πr²μ/L. The nearest facet's normal puts the tangential part on an
/// edge normal of the m-gon (support μ cos(π/m)|p|), loads one contact's
/// terms only, and balances the two contacts with the normal component;
/// that gives β = cλ / √(1 + λ²(1 + c²)), c = μ cos(π/m) (or 1, a pure
/// normal direction, if smaller), and the moment term combines as
/// ε = βk / √(β² + k²). Checked against scipy's qhull on the box below
/// (0.130964, 0.197468, 0.263059 for A = 15, 25, 40 with r = 5, all in
/// one unit). The soft patch's moments are Dex-Net's, in metres: lengths
/// here are in metres.
fn closed_form(a: f64, l: f64, r: f64) -> f64 {
    let c = MU * (std::f64::consts::PI / f64::from(EDGES)).cos();
    let lam = a / l;
    let beta = (c * lam / (1.0 + lam * lam * (1.0 + c * c)).sqrt()).min(1.0);
    let k = std::f64::consts::PI * r * r * MU / l;
    beta * k / (beta * beta + k * k).sqrt()
}

fn through_centre(s: &Solid, axis: [f64; 3]) -> Candidate {
    let [a, b] = jaws(s, s.com, axis).unwrap();
    Candidate {
        attempt: 0,
        contacts: vec![
            (a.point, a.normal.map(|x| -x)),
            (b.point, b.normal.map(|x| -x)),
        ],
        jaw: Some((
            axis,
            dot(axis, std::array::from_fn(|k| b.point[k] - a.point[k])),
        )),
    }
}

fn eps_through_centre(s: &Solid, axis: [f64; 3]) -> (f64, f64) {
    let c = through_centre(s, axis);
    let half = dot(
        [
            c.contacts[1].0[0] - c.contacts[0].0[0],
            c.contacts[1].0[1] - c.contacts[0].0[1],
            c.contacts[1].0[2] - c.contacts[0].0[2],
        ],
        axis,
    ) / 2.0;
    let mut req = request(s, 2, 1);
    req.robust.trials = 0;
    let r = score(s, &req, vec![c], &quiet).unwrap();
    assert_eq!(r[0].verdict, Verdict::Form);
    let m = s.units.metres();
    (r[0].epsilon, closed_form(half * m, s.radius * m, R * m))
}

#[test]
fn epsilon_through_the_centre_matches_the_closed_form() {
    // a box, moved: A = 40, 25, 15 along x, y, z
    let mut b = cuboid([40.0, 25.0, 15.0]);
    for v in &mut b.vertices {
        *v = [v[0] + 100.0, v[1] - 30.0, v[2] + 0.25];
    }
    let b = solid(b);
    for axis in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
        let (got, want) = eps_through_centre(&b, axis);
        assert!((got - want).abs() < 1e-9, "box {axis:?}: {got} vs {want}");
    }
    // the qhull figures of the doc comment
    let l = (40.0f64 * 40.0 + 25.0 * 25.0 + 15.0 * 15.0).sqrt();
    for (a, q) in [
        (15.0, 0.130964210871),
        (25.0, 0.197467832506),
        (40.0, 0.263058706043),
    ] {
        assert!((closed_form(a, l, R) - q).abs() < 1e-11, "{a}");
    }
    // a cylinder: the caps (A = h), and across the axis through two side
    // facets' middles (A = r cos(π/n))
    let c = solid(cylinder(20.0, 30.0, 64));
    let (got, want) = eps_through_centre(&c, [0.0, 0.0, 1.0]);
    assert!((got - want).abs() < 1e-9, "caps: {got} vs {want}");
    let t = std::f64::consts::PI / 64.0 * 11.0;
    let (got, want) = eps_through_centre(&c, [t.cos(), t.sin(), 0.0]);
    assert!((got - want).abs() < 1e-9, "side: {got} vs {want}");
    // a UV sphere along a planar band face's normal
    let s = solid(sphere(25.0, 24, 48));
    let n = s.normal(3 * 2 + 7);
    let (got, want) = eps_through_centre(&s, n);
    assert!((got - want).abs() < 1e-9, "sphere: {got} vs {want}");
}

/// Every sampled jaw grasp on a box sits on two opposite faces, inside
/// both friction cones, its width the distance along the axis, and closes.
#[test]
fn box_grasps_are_antipodal_on_opposite_faces() {
    let h = [40.0, 25.0, 15.0];
    let s = solid(cuboid(h));
    let out = sample(&s, &request(&s, 2, 300), &quiet).unwrap();
    assert_eq!(out.grasps.len(), 300);
    let cos = MU.atan().cos();
    for g in &out.grasps {
        let [(p1, n1), (p2, n2)] = [g.candidate.contacts[0], g.candidate.contacts[1]];
        let k = (0..3).find(|&k| n1[k] != 0.0).unwrap();
        assert_eq!(n1[k], -n2[k], "{g:?}");
        assert!(
            n1[k].abs() == 1.0 && (p1[k].abs() - h[k]).abs() < 1e-9 && (p2[k] + p1[k]).abs() < 1e-9
        );
        let (axis, width) = g.candidate.jaw.unwrap();
        assert!(dot(axis, n1) >= cos - 1e-12 && -dot(axis, n2) >= cos - 1e-12);
        let d = [p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]];
        assert!((dot(d, d).sqrt() - width).abs() < 1e-9 * width);
        assert!((width - 2.0 * h[k] / dot(axis, n1)).abs() < 1e-9 * width);
        // the 8-edge cone holds the circular cone of half-angle atan(μ cos π/8)
        let inner = (MU * (std::f64::consts::PI / 8.0).cos()).atan().cos();
        if dot(axis, n1) > inner && -dot(axis, n2) > inner {
            assert_eq!(g.verdict, Verdict::Form, "{g:?}");
            assert!(g.epsilon > 0.0);
        }
    }
    // ranked: robustness, then epsilon, never increasing
    for w in out.grasps.windows(2) {
        let key = |g: &fixel_host::sampling::Ranked| (g.robustness.unwrap(), g.epsilon);
        assert!(key(&w[0]) >= key(&w[1]));
    }
}

/// Scaling the mesh by 1024 (exact in binary) scales every length of the
/// result and leaves epsilon and robustness bit for bit the same. Dex-Net's
/// soft-patch moments π r² μ grow with the square of a length, so its
/// radius scales by 32 for the moments over L to stay the same.
#[test]
fn scaling_by_a_power_of_two_is_exact() {
    for (shape, fingers) in [(sphere(25.0, 12, 24), 2), (cylinder(20.0, 30.0, 32), 3)] {
        let a = solid(shape.clone());
        let mut big = shape;
        for v in &mut big.vertices {
            *v = v.map(|x| x * 1024.0);
        }
        let b = solid(big);
        let ra = request(&a, fingers, 40);
        let mut rb = request(&b, fingers, 40);
        if let ModelIn::SoftPatch { radius, .. } = &mut rb.model {
            *radius *= 32.0;
        }
        let (ga, gb) = (
            sample(&a, &ra, &quiet).unwrap(),
            sample(&b, &rb, &quiet).unwrap(),
        );
        assert_eq!(ga.attempts, gb.attempts);
        for (x, y) in ga.grasps.iter().zip(&gb.grasps) {
            assert_eq!(x.epsilon, y.epsilon);
            assert_eq!(x.robustness, y.robustness);
            assert_eq!(x.robust_epsilon, y.robust_epsilon);
            for (c, d) in x.candidate.contacts.iter().zip(&y.candidate.contacts) {
                assert_eq!(c.0.map(|v| v * 1024.0), d.0);
                assert_eq!(c.1, d.1);
            }
        }
    }
}

/// The same seed gives the same grasps on 1 and 3 threads; another seed
/// gives others.
#[test]
fn results_do_not_depend_on_threads() {
    let s = solid(sphere(25.0, 12, 24));
    let mut r = request(&s, 3, 30);
    r.threads = 1;
    let one = sample(&s, &r, &quiet).unwrap();
    r.threads = 3;
    assert_eq!(one, sample(&s, &r, &quiet).unwrap());
    r.seed += 1;
    assert_ne!(one, sample(&s, &r, &quiet).unwrap());
}

/// The batch rows of sampled 3- and 4-finger grasps equal fixel's
/// single-grasp analysis of the same contacts written as a grasp file.
#[test]
fn batch_scores_equal_the_single_grasp_analysis() {
    let s = solid(cuboid([40.0, 25.0, 15.0]));
    for fingers in [3, 4] {
        let req = request(&s, fingers, 20);
        let out = sample(&s, &req, &quiet).unwrap();
        assert!(!out.grasps.is_empty());
        for g in &out.grasps {
            let grasp = GraspIn {
                contacts: Some(
                    g.candidate
                        .contacts
                        .iter()
                        .map(|(p, n)| ContactIn {
                            p: p.to_vec(),
                            n: n.to_vec(),
                        })
                        .collect(),
                ),
                model: req.model,
                torque_scale: Some(req.torque_scale),
                reference_point: Some(s.com.to_vec()),
                ..GraspIn::default()
            };
            let opts = Options {
                normalize: true,
                ..Options::default()
            };
            let r = analyse(&grasp, &opts).unwrap();
            assert_eq!(r.closure, Verdict::Form);
            assert_eq!(g.verdict, Verdict::Form);
            assert_eq!(r.epsilon, Some(g.epsilon), "{fingers} fingers");
        }
    }
}

#[test]
fn bad_requests_name_the_field() {
    let s = solid(cuboid([1.0, 1.0, 1.0]));
    type Change = Box<dyn Fn(&mut Request)>;
    let cases: Vec<(Change, &str)> = vec![
        (Box::new(|r| r.fingers = 5), "fingers"),
        (Box::new(|r| r.samples = 0), "samples"),
        (Box::new(|r| r.attempts = 1), "attempts"),
        (
            Box::new(|r| r.model = ModelIn::Frictionless),
            "frictionless",
        ),
        (
            Box::new(|r| r.robust.position_sigma = -1.0),
            "position_sigma",
        ),
        (Box::new(|r| r.robust.trials = 5000), "trials"),
        (Box::new(|r| r.torque_scale = f64::NAN), "torque_scale"),
        (Box::new(|r| r.max_width = 0.0), "max_width"),
    ];
    for (change, field) in cases {
        let mut r = request(&s, 2, 10);
        change(&mut r);
        match sample(&s, &r, &quiet) {
            Err(SampleError::Invalid(m)) => assert!(m.contains(field), "{m}"),
            other => panic!("{field}: {other:?}"),
        }
    }
}

/// One part drawn in millimetres and in metres: the same epsilons (the
/// soft patch's 5 mm radius stated in each unit).
#[test]
fn drawing_units_do_not_change_the_epsilon() {
    let mm = Solid::new(cuboid([40.0, 25.0, 15.0]), Units::Mm).unwrap();
    let m = Solid::new(cuboid([0.040, 0.025, 0.015]), Units::M).unwrap();
    for axis in [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]] {
        let e = |s: &Solid, radius: f64| {
            let mut req = request(s, 2, 1);
            req.model = ModelIn::SoftPatch {
                mu: MU,
                edges: EDGES,
                radius,
                axis: None,
            };
            req.robust.trials = 0;
            score(s, &req, vec![through_centre(s, axis)], &quiet).unwrap()[0].epsilon
        };
        let (a, b) = (e(&mm, 5.0), e(&m, 0.005));
        assert!((a - b).abs() <= 1e-12 * a, "{a} vs {b}");
    }
}
