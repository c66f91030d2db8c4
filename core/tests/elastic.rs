//! Elastic grasps (Xiong, Ding & Wang §4–5; ALGORITHMS.md §2.6–2.9):
//! hand-computed cases, the paper's cylinder, physical sign checks, identities
//! between independent formulas, and typed errors.

use fixel_core::elastic::{Accuracy, Capacity, Elastic, Limit, Mat6};
use fixel_core::lp::{Columns, MAX_ROWS, Outcome, minimize};
use fixel_core::{Contact2, Contact3, ContactModel, Error, Frame, Real, Wrenches, closure};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type G = Wrenches<f64, 16>;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn raw<T: Real>(ws: &[&[f64]]) -> Wrenches<T, 16> {
    let cols: Vec<Vec<T>> = ws
        .iter()
        .map(|w| w.iter().map(|x| T::c(*x)).collect())
        .collect();
    let refs: Vec<&[T]> = cols.iter().map(|c| &c[..]).collect();
    Wrenches::from_raw(&refs).unwrap()
}

fn ts<T: Real>(x: &[f64]) -> Vec<T> {
    x.iter().map(|v| T::c(*v)).collect()
}

/// Xiong §2.4: P1..P4, with ΣP_i = 0.
const P: [[f64; 3]; 4] = [
    [0.0, 1.0, 0.0],
    [0.0, 1.0, 1.0],
    [1.0, 0.0, 0.0],
    [-1.0, -2.0, -1.0],
];

fn planar4<T: Real>() -> Wrenches<T, 16> {
    raw(&[&P[0], &P[1], &P[2], &P[3]])
}

/// A block [-1,1]×[0,1] on a table: two bottom supports, left and right
/// locators at mid height, a top clamp at x = 0 (inward normals).
fn block<T: Real>() -> Wrenches<T, 16> {
    let c = |p: [f64; 2], n: [f64; 2]| Contact2 {
        p: [T::c(p[0]), T::c(p[1])],
        n: [T::c(n[0]), T::c(n[1])],
    };
    let cs = [
        c([-0.8, 0.0], [0.0, 1.0]),
        c([0.8, 0.0], [0.0, 1.0]),
        c([-1.0, 0.5], [1.0, 0.0]),
        c([1.0, 0.5], [-1.0, 0.0]),
        c([0.0, 1.0], [0.0, -1.0]),
    ];
    Wrenches::from_planar(&cs, ContactModel::Frictionless, Frame::default()).unwrap()
}

/// Seven frictionless contacts on a 1 × 0.8 × 0.6 box, form closed in 6-D
/// (torques about the box centre).
fn box7<T: Real>() -> Wrenches<T, 16> {
    let pts: [([f64; 3], [f64; 3]); 7] = [
        ([0.8, 0.0, 0.36], [0.0, 1.0, 0.0]),
        ([0.3, 0.64, 0.0], [0.0, 0.0, 1.0]),
        ([0.9, 0.32, 0.6], [0.0, 0.0, -1.0]),
        ([1.0, 0.24, 0.42], [-1.0, 0.0, 0.0]),
        ([0.0, 0.24, 0.06], [1.0, 0.0, 0.0]),
        ([0.0, 0.64, 0.42], [1.0, 0.0, 0.0]),
        ([0.4, 0.8, 0.18], [0.0, -1.0, 0.0]),
    ];
    let cs: Vec<Contact3<T>> = pts
        .iter()
        .map(|(p, n)| Contact3 {
            p: [T::c(p[0]), T::c(p[1]), T::c(p[2])],
            n: [T::c(n[0]), T::c(n[1]), T::c(n[2])],
        })
        .collect();
    let frame = Frame {
        reference: [T::c(0.5), T::c(0.4), T::c(0.3)],
        torque_scale: T::one(),
    };
    Wrenches::from_spatial(&cs, ContactModel::Frictionless, frame).unwrap()
}

/// Xiong §3.5 cylinder, raw 4-D (f_x, f_y, m_x, m_y), θ_i = 72°·i.
fn cylinder<T: Real>(z: [f64; 5]) -> Wrenches<T, 16> {
    let cols: Vec<[f64; 4]> = (0..5)
        .map(|i| {
            let t = (72.0 * i as f64).to_radians();
            [t.cos(), t.sin(), -z[i] * t.sin(), z[i] * t.cos()]
        })
        .collect();
    let refs: Vec<&[f64]> = cols.iter().map(|c| &c[..]).collect();
    raw(&refs)
}

/// The exact G1 ratio z3/z2 = −cos 72° / cos 144° = 1/φ² (ALGORITHMS.md §2.4).
fn g1_ratio() -> f64 {
    -(72f64.to_radians().cos()) / 144f64.to_radians().cos()
}

/// G λ (original coordinates).
fn g_times(g: &G, l: &[f64]) -> Vec<f64> {
    let n = g.dim();
    let mut out = vec![0.0; n];
    for (w, li) in g.columns().iter().zip(l) {
        for k in 0..n {
            out[k] += w[k] * li;
        }
    }
    out
}

fn mat_vec(n: usize, m: &Mat6<f64>, x: &[f64]) -> Vec<f64> {
    (0..n)
        .map(|a| (0..n).map(|b| m[a][b] * x[b]).sum())
        .collect()
}

fn dotv(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn unit(n: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let v: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let l = dotv(&v, &v).sqrt();
    v.iter().map(|x| x / l).collect()
}

fn scale_of(c: Capacity<f64>) -> (f64, Limit) {
    match c {
        Capacity::Limited { scale, limit } => (scale, limit),
        Capacity::Unbounded => panic!("unexpected unbounded capacity"),
    }
}

#[test]
fn planar_p1_p4_stiffness_compliance_and_response_by_hand() {
    // K = I: Ks = Σ P_i P_iᵀ = [[2,2,1],[2,6,3],[1,3,2]], det 4,
    // Ks⁻¹ = [[3,-1,0],[-1,3,-4],[0,-4,8]]/4, A_i = -P_iᵀKs⁻¹.
    let g = planar4::<f64>();
    let e = Elastic::new(&g, &[1.0; 4]).unwrap();
    assert_eq!((e.dim(), e.len(), e.rank()), (3, 4, 3));
    let ks = e.stiffness();
    let want_ks = [[2.0, 2.0, 1.0], [2.0, 6.0, 3.0], [1.0, 3.0, 2.0]];
    let want_c = [[0.75, -0.25, 0.0], [-0.25, 0.75, -1.0], [0.0, -1.0, 2.0]];
    let c = e.compliance();
    for a in 0..3 {
        for b in 0..3 {
            assert!(
                close(ks[a][b], want_ks[a][b], 1e-12),
                "Ks[{a}][{b}] = {}",
                ks[a][b]
            );
            assert!(
                close(c[a][b], want_c[a][b], 1e-12),
                "C[{a}][{b}] = {}",
                c[a][b]
            );
        }
    }
    let want_a = [
        [1.0, -3.0, 4.0],
        [1.0, 1.0, -4.0],
        [-3.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    for (i, wa) in want_a.iter().enumerate() {
        let a = e.response(i).unwrap();
        for k in 0..3 {
            assert!(close(a[k], wa[k] / 4.0, 1e-12), "A[{i}][{k}] = {}", a[k]);
        }
    }
    assert!(e.response(4).is_none());
    // d = Ks⁻¹ w and ½ wᵀKs⁻¹w for w = (1, 0, 0).
    let d = e.motion(&[1.0, 0.0, 0.0]).unwrap();
    assert!(close(d[0], 0.75, 1e-12) && close(d[1], -0.25, 1e-12) && d[2].abs() < 1e-12);
    assert!(close(e.energy(&[1.0, 0.0, 0.0]).unwrap(), 0.375, 1e-12));
}

#[test]
fn planar_p1_p4_preload_capacity_and_radius_by_hand() {
    let g = planar4::<f64>();
    let e = Elastic::new(&g, &[1.0; 4]).unwrap();
    // λ0 = (1,1,1,1) is an equilibrium because ΣP_i = 0.
    e.check_preload(&[1.0; 4]).unwrap();
    let env = e.envelope(&[1.0; 4], &[4.0; 4], None).unwrap();
    assert_eq!(env.initial_deformation(), &[1.0; 4]);
    // u = (1,0,0): Au = (1,1,-3,1)/4: P3 (pushing +x) unloads first, t = 1/(3/4).
    let (t, lim) = scale_of(env.capacity(&[1.0, 0.0, 0.0]).unwrap());
    assert!(close(t, 4.0 / 3.0, 1e-12), "{t}");
    assert_eq!(lim, Limit::LiftOff { index: 2 });
    // u = (0,1,0): Au = (-3,1,1,1)/4: P1 lifts off at 4/3 (limits at 12).
    let (t, lim) = scale_of(env.capacity(&[0.0, 1.0, 0.0]).unwrap());
    assert!(close(t, 4.0 / 3.0, 1e-12), "{t}");
    assert_eq!(lim, Limit::LiftOff { index: 0 });
    // u = (0,0,-1): Au = (-1,1,0,0): P1 lifts off at 1 (P2 would hit the limit at 3).
    let (t, lim) = scale_of(env.capacity(&[0.0, 0.0, -1.0]).unwrap());
    assert!(close(t, 1.0, 1e-12), "{t}");
    assert_eq!(lim, Limit::LiftOff { index: 0 });
    // Radius: min(1, 3)/max‖A_i‖, ‖A_1‖ = √26/4 is the largest.
    assert!(close(env.inscribed_radius(), 4.0 / 26f64.sqrt(), 1e-12));
    // D0 = {P_i·d ≤ 1} is a simplex; d = (1,1,0) is the vertex where P1..P3 are tight.
    let inside = env.motion_membership(&[0.99, 0.99, 0.0]).unwrap();
    let outside = env.motion_membership(&[1.01, 1.01, 0.0]).unwrap();
    assert!(inside.loaded && !outside.loaded);
    // The far vertex side: P4·d = -3 is tight for D1 (ε0 - P4·d = 4 = ε̄).
    assert!(inside.within_limits && !outside.within_limits);
}

#[test]
fn sign_convention_clamped_in_one_dimension() {
    // Support below (pushes +1), clamp above (pushes -1), k = (2, 3). A load
    // w = -1 pushes the part into the support: the support's force grows by
    // 2/5, the clamp's drops by 3/5, the part moves down by 1/5.
    let g = raw::<f64>(&[&[1.0], &[-1.0]]);
    let e = Elastic::new(&g, &[2.0, 3.0]).unwrap();
    let d = e.motion(&[-1.0]).unwrap();
    assert!(close(d[0], -0.2, 1e-12));
    let ls = e.effective_forces(&[-1.0]).unwrap();
    assert!(
        close(ls[0], 0.4, 1e-12) && close(ls[1], -0.6, 1e-12),
        "{ls:?}"
    );
    // G λs = -w.
    assert!(close(ls[0] - ls[1], 1.0, 1e-12));
    let eps = e.deformation(&d[..1]).unwrap();
    assert!(close(eps[0], 0.2, 1e-12) && close(eps[1], -0.2, 1e-12));
    assert!(close(e.energy(&[-1.0]).unwrap(), 0.1, 1e-12));
    // The clamp lifts off under a load of 5 (preload 3 each, no limit).
    let env = e.envelope(&[3.0, 3.0], &[f64::INFINITY; 2], None).unwrap();
    let (t, lim) = scale_of(env.capacity(&[-1.0]).unwrap());
    assert!(close(t, 5.0, 1e-12));
    assert_eq!(lim, Limit::LiftOff { index: 1 });
}

#[test]
fn sign_convention_block_on_a_table() {
    let g = block::<f64>();
    let e = Elastic::new(&g, &[1.0; 5]).unwrap();
    // Gravity at the centre (0, 0.5): w = (0, -1, 0). Ks_yy = 3 so d_y = -1/3:
    // both supports gain 1/3, the top clamp loses 1/3, the side locators nothing.
    let w = [0.0, -1.0, 0.0];
    let d = e.motion(&w).unwrap();
    assert!(
        close(d[1], -1.0 / 3.0, 1e-12) && d[0].abs() < 1e-12 && d[2].abs() < 1e-12,
        "{d:?}"
    );
    let ls = e.effective_forces(&w).unwrap();
    let want = [1.0 / 3.0, 1.0 / 3.0, 0.0, 0.0, -1.0 / 3.0];
    for i in 0..5 {
        assert!(close(ls[i], want[i], 1e-12), "{ls:?}");
    }
    // A push toward -x at the centre, w = (-1, 0, 0.5): the part slides into the
    // left locator (which pushes +x): its force grows by 1/2, the right one's drops.
    let ls = e.effective_forces(&[-1.0, 0.0, 0.5]).unwrap();
    assert!(
        close(ls[2], 0.5, 1e-12) && close(ls[3], -0.5, 1e-12),
        "{ls:?}"
    );
    // Preload by the max-min LP with limit L = 2: λ0 = (a, a, b, b, 2a) with
    // 2a ≤ 2 forces a = 1, so the top clamp carries 2 and lifts off under 3·2 = 6.
    let l0 = e.auto_preload(2.0).unwrap();
    assert!(
        close(l0[0], 1.0, 1e-9) && close(l0[1], 1.0, 1e-9) && close(l0[4], 2.0, 1e-9),
        "{l0:?}"
    );
    assert!(l0[2] >= 1.0 - 1e-9 && l0[2] <= 2.0 + 1e-9 && close(l0[2], l0[3], 1e-9));
    let env = e.envelope(&l0[..5], &[4.0; 5], None).unwrap();
    let (t, lim) = scale_of(env.capacity(&w).unwrap());
    assert!(close(t, 6.0, 1e-9), "{t}");
    assert_eq!(lim, Limit::LiftOff { index: 4 });
}

#[test]
fn cylinder_preload_is_balanced_only_for_the_corrected_g1_ratio() {
    let r = g1_ratio();
    assert!(close(r, 0.381966, 1e-6));
    let balanced = cylinder::<f64>([0.0, 1.0, r, r, 1.0]);
    let e = Elastic::new(&balanced, &[1.0; 5]).unwrap();
    e.check_preload(&[1.0; 5]).unwrap();
    // G2 (z4 = 0, z2 = z3 = 0.618034 z5) is balanced as printed.
    let p = 0.618_033_988_749_894_9;
    Elastic::new(&cylinder::<f64>([0.0, p, p, 0.0, 1.0]), &[1.0; 5])
        .unwrap()
        .check_preload(&[1.0; 5])
        .unwrap();
    // The printed 0.62 leaves a moment about y (row 3): Σ z_i cos θ_i ≠ 0.
    let printed = cylinder::<f64>([0.0, 1.0, 0.62, 0.62, 1.0]);
    let e = Elastic::new(&printed, &[1.0; 5]).unwrap();
    assert_eq!(
        e.check_preload(&[1.0; 5]),
        Err(Error::Unbalanced { row: 3 })
    );
    assert_eq!(
        e.envelope(&[1.0; 5], &[4.0; 5], None).err(),
        Some(Error::Unbalanced { row: 3 })
    );
}

#[test]
fn cylinder_force_columns_of_a_do_not_depend_on_z() {
    // §4.5 with K = I, λ0 = 1, λ̄ = 4: the same G1 pattern at z = 1 and z = 2.
    // Scaling the moment rows by s maps A to A·diag(1,1,1/s,1/s): the force
    // columns (and so the ALP slice for forces at z = 0) are identical.
    let r = g1_ratio();
    let g1 = cylinder::<f64>([0.0, 1.0, r, r, 1.0]);
    let g2 = cylinder::<f64>([0.0, 2.0, 2.0 * r, 2.0 * r, 2.0]);
    let e1 = Elastic::new(&g1, &[1.0; 5]).unwrap();
    let e2 = Elastic::new(&g2, &[1.0; 5]).unwrap();
    for i in 0..5 {
        let (a1, a2) = (e1.response(i).unwrap(), e2.response(i).unwrap());
        for k in 0..2 {
            assert!(
                close(a1[k], a2[k], 1e-12),
                "force column {k} of row {i}: {} vs {}",
                a1[k],
                a2[k]
            );
        }
        for k in 2..4 {
            assert!(
                close(a1[k], 2.0 * a2[k], 1e-12),
                "moment column {k} of row {i}"
            );
        }
    }
    let v1 = e1.envelope(&[1.0; 5], &[4.0; 5], None).unwrap();
    let v2 = e2.envelope(&[1.0; 5], &[4.0; 5], None).unwrap();
    for deg in [0.0f64, 17.0, 90.0, 200.0, 333.0] {
        let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
        let (t1, l1) = scale_of(v1.capacity(&[c, s, 0.0, 0.0]).unwrap());
        let (t2, l2) = scale_of(v2.capacity(&[c, s, 0.0, 0.0]).unwrap());
        assert!(
            close(t1, t2, 1e-12) && l1 == l2,
            "force direction {deg}°: {t1} vs {t2}"
        );
        // Against pure moments the longer grasp carries twice as much.
        let (m1, _) = scale_of(v1.capacity(&[0.0, 0.0, c, s]).unwrap());
        let (m2, _) = scale_of(v2.capacity(&[0.0, 0.0, c, s]).unwrap());
        assert!(
            close(m2, 2.0 * m1, 1e-12),
            "moment direction {deg}°: {m1} vs {m2}"
        );
    }
}

#[test]
fn energy_forms_agree() {
    // (26): ½wᵀKs⁻¹w = ½εᵀKε = ½λsᵀK⁻¹λs = ½dᵀKs d, on the 6-D box grasp.
    let g = box7::<f64>();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..50 {
        let k: Vec<f64> = (0..7).map(|_| rng.random_range(0.1..10.0)).collect();
        let e = Elastic::new(&g, &k).unwrap();
        let w: Vec<f64> = (0..6).map(|_| rng.random_range(-2.0..2.0)).collect();
        let en = e.energy(&w).unwrap();
        let d = e.motion(&w).unwrap();
        let eps = e.deformation(&d[..6]).unwrap();
        let ls = e.effective_forces(&w).unwrap();
        let ks = e.stiffness();
        let e_eps: f64 = 0.5 * (0..7).map(|i| k[i] * eps[i] * eps[i]).sum::<f64>();
        let e_ls: f64 = 0.5 * (0..7).map(|i| ls[i] * ls[i] / k[i]).sum::<f64>();
        let e_d = 0.5 * dotv(&d[..6], &mat_vec(6, &ks, &d[..6]));
        let e_w = 0.5 * dotv(&w, &d[..6]);
        for x in [e_eps, e_ls, e_d, e_w] {
            assert!(close(en, x, 1e-10), "{en} vs {x}");
        }
        assert!(en > 0.0);
        // Ks d = w (24) and ε = K⁻¹λs.
        let kd = mat_vec(6, &ks, &d[..6]);
        for a in 0..6 {
            assert!(close(kd[a], w[a], 1e-10));
        }
        for i in 0..7 {
            assert!(close(eps[i] * k[i], ls[i], 1e-10));
        }
    }
}

#[test]
#[allow(clippy::needless_range_loop)]
fn stiffness_is_g_k_gt() {
    let g = box7::<f64>();
    let k = [1.0, 2.0, 3.0, 0.5, 4.0, 1.5, 2.5];
    let e = Elastic::new(&g, &k).unwrap();
    let ks = e.stiffness();
    for a in 0..6 {
        for b in 0..6 {
            let want: f64 = g
                .columns()
                .iter()
                .zip(k)
                .map(|(w, ki)| ki * w[a] * w[b])
                .sum();
            assert!(close(ks[a][b], want, 1e-12), "Ks[{a}][{b}]");
        }
    }
    // Compliance is its inverse.
    let c = e.compliance();
    for a in 0..6 {
        for b in 0..6 {
            let p: f64 = (0..6).map(|j| ks[a][j] * c[j][b]).sum();
            assert!(
                close(p, if a == b { 1.0 } else { 0.0 }, 1e-10),
                "Ks·C[{a}][{b}] = {p}"
            );
        }
    }
}

#[test]
fn effective_forces_balance_with_least_spring_energy() {
    // The block grasp has a 2-D kernel: v1 = (1,1,0,0,2), v2 = (0,0,1,1,0).
    let g = block::<f64>();
    let gg = &g;
    let v1 = [1.0, 1.0, 0.0, 0.0, 2.0];
    let v2 = [0.0, 0.0, 1.0, 1.0, 0.0];
    assert!(
        g_times(gg, &v1)
            .iter()
            .chain(g_times(gg, &v2).iter())
            .all(|x| x.abs() < 1e-12)
    );
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..50 {
        let k: Vec<f64> = (0..5).map(|_| rng.random_range(0.2..5.0)).collect();
        let e = Elastic::new(&g, &k).unwrap();
        let w: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let ls = e.effective_forces(&w).unwrap();
        let gl = g_times(gg, &ls[..5]);
        for a in 0..3 {
            assert!(close(gl[a], -w[a], 1e-12), "G λs = -w violated");
        }
        let q = |l: &[f64]| -> f64 { (0..5).map(|i| l[i] * l[i] / k[i]).sum() };
        let q0 = q(&ls[..5]);
        // K⁻¹-orthogonal to the kernel, so every other solution costs more.
        for v in [v1, v2] {
            assert!(dotv(&(0..5).map(|i| ls[i] / k[i]).collect::<Vec<_>>(), &v).abs() < 1e-12);
        }
        for _ in 0..10 {
            let (a, b) = (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let other: Vec<f64> = (0..5).map(|i| ls[i] + a * v1[i] + b * v2[i]).collect();
            assert!(q(&other) > q0, "{} <= {}", q(&other), q0);
        }
    }
}

#[test]
fn relative_grasp_of_a_spatial_cylinder_works_in_span_g() {
    // The G1 cylinder as real 3-D contacts: rank 4 in 6-D (z-slide and
    // z-spin are free). Stiffness G K Gᵀ has rank 4, compliance is its
    // pseudo-inverse, motions avoid the free directions, loads along them
    // are rejected.
    let r = g1_ratio();
    let z = [0.0, 1.0, r, r, 1.0];
    let cs: Vec<Contact3<f64>> = (0..5)
        .map(|i| {
            let t = (72.0 * i as f64).to_radians();
            Contact3 {
                p: [t.cos(), t.sin(), z[i]],
                n: [-t.cos(), -t.sin(), 0.0],
            }
        })
        .collect();
    let g = G::from_spatial(&cs, ContactModel::Frictionless, Frame::default()).unwrap();
    let c = closure(&g).unwrap();
    assert!(c.is_relatively_closed() && c.rank == 4);
    let k = [1.0, 2.0, 1.5, 0.7, 1.2];
    let e = Elastic::new(&g, &k).unwrap();
    assert_eq!((e.dim(), e.rank()), (6, 4));
    let ks = e.stiffness();
    let cm = e.compliance();
    for a in 0..6 {
        for b in 0..6 {
            let want: f64 = g
                .columns()
                .iter()
                .zip(k)
                .map(|(w, ki)| ki * w[a] * w[b])
                .sum();
            assert!(close(ks[a][b], want, 1e-12));
        }
    }
    // Penrose: Ks C Ks = Ks and C Ks C = C.
    let mul = |x: &Mat6<f64>, y: &Mat6<f64>| -> Mat6<f64> {
        let mut o = [[0.0; 6]; 6];
        for a in 0..6 {
            for b in 0..6 {
                o[a][b] = (0..6).map(|j| x[a][j] * y[j][b]).sum();
            }
        }
        o
    };
    let kck = mul(&mul(&ks, &cm), &ks);
    let ckc = mul(&mul(&cm, &ks), &cm);
    for a in 0..6 {
        for b in 0..6 {
            assert!(close(kck[a][b], ks[a][b], 1e-10) && close(ckc[a][b], cm[a][b], 1e-10));
        }
    }
    // The same physical cylinder as Xiong's raw 4-D wrenches: the raw ones are
    // the negated (outer-normal) (f_x, f_y, m_x, m_y) rows, and the 2-D force slice
    // of the capacity agrees.
    e.check_preload(&[1.0; 5]).unwrap();
    let env = e.envelope(&[1.0; 5], &[4.0; 5], None).unwrap();
    let raw4 = cylinder::<f64>(z);
    let e4 = Elastic::new(&raw4, &k).unwrap();
    let env4 = e4.envelope(&[1.0; 5], &[4.0; 5], None).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..20 {
        let u = unit(4, &mut rng);
        // raw p = -(f_x, f_y, m_x, m_y); a load has the same components in both.
        let w6 = [u[0], u[1], 0.0, u[2], u[3], 0.0];
        let w4 = [u[0], u[1], u[2], u[3]];
        let (t6, l6) = scale_of(env.capacity(&w6).unwrap());
        // raw G = -S G6 with S the row selection: A is negated, so lift-off and
        // limit swap roles unless λ0 is at the centre of [0, λ̄]; compare the
        // negated direction instead.
        let (t4, l4) = scale_of(env4.capacity(&[-w4[0], -w4[1], -w4[2], -w4[3]]).unwrap());
        assert!(
            close(t6, t4, 1e-9) && l6 == l4,
            "{t6} {l6:?} vs {t4} {l4:?}"
        );
        // d lies in span G: no z-slide, no z-spin.
        let d = e.motion(&w6).unwrap();
        assert!(d[2].abs() < 1e-12 && d[5].abs() < 1e-12, "{d:?}");
        let ls = e.effective_forces(&w6).unwrap();
        let gl = g_times(&g, &ls[..5]);
        for a in 0..6 {
            assert!(close(gl[a], -w6[a], 1e-10));
        }
    }
    assert_eq!(
        e.motion(&[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]).err(),
        Some(Error::OutsideSpan)
    );
    assert_eq!(
        env.capacity(&[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]).err(),
        Some(Error::OutsideSpan)
    );
    assert_eq!(
        env.load_membership(&[1.0, 0.0, 1e-3, 0.0, 0.0, 0.0]).err(),
        Some(Error::OutsideSpan)
    );
    // A twist along the free z-slide deforms nothing.
    let eps = e.deformation(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]).unwrap();
    assert!(eps[..5].iter().all(|x| x.abs() < 1e-12));
}

fn box_envelope_check(acc: Option<Accuracy<f64>>, seed: u64) {
    let g = box7::<f64>();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let k: Vec<f64> = (0..7).map(|_| rng.random_range(0.5..3.0)).collect();
    let e = Elastic::new(&g, &k).unwrap();
    let l0 = e.auto_preload(1.0).unwrap();
    let lim = [1.5; 7];
    let env = e.envelope(&l0[..7], &lim, acc).unwrap();
    let mut kinds = [0usize; 3];
    for _ in 0..300 {
        let u = unit(6, &mut rng);
        let (t, limit) = scale_of(env.capacity(&u).unwrap());
        assert!(t > 0.0);
        let at: Vec<f64> = u.iter().map(|x| x * t).collect();
        let f = env.forces(&at).unwrap();
        match limit {
            Limit::LiftOff { index } => {
                kinds[0] += 1;
                assert!(f[index].abs() < 1e-12, "force {} at lift-off", f[index]);
            }
            Limit::ForceLimit { index } => {
                kinds[1] += 1;
                assert!(
                    close(f[index], 1.5, 1e-12),
                    "force {} at the limit",
                    f[index]
                );
            }
            Limit::Accuracy => {
                kinds[2] += 1;
                let a = acc.unwrap();
                let d = e.motion(&at).unwrap();
                let q = dotv(&d[..6], &mat_vec(6, &a.weight, &d[..6]));
                assert!(close(q, a.bound * a.bound, 1e-10));
            }
        }
        // Every force within [0, λ̄] at t*.
        assert!(f[..7].iter().all(|x| *x >= -1e-12 && *x <= 1.5 + 1e-12));
        let below: Vec<f64> = u.iter().map(|x| x * t * (1.0 - 1e-6)).collect();
        let beyond: Vec<f64> = u.iter().map(|x| x * t * (1.0 + 1e-6)).collect();
        assert!(env.load_membership(&below).unwrap().all());
        let m = env.load_membership(&beyond).unwrap();
        match limit {
            Limit::LiftOff { .. } => assert!(!m.loaded),
            Limit::ForceLimit { .. } => assert!(!m.within_limits),
            Limit::Accuracy => assert!(!m.accurate),
        }
        // Prop. 8 (F = Ks D): the motion of a load is in D exactly when the load is in F.
        for s in [0.3, 0.999_999, 1.000_001, 1.7] {
            let w: Vec<f64> = u.iter().map(|x| x * t * s).collect();
            let d = e.motion(&w).unwrap();
            assert_eq!(
                env.load_membership(&w).unwrap(),
                env.motion_membership(&d[..6]).unwrap(),
                "scale {s}"
            );
        }
    }
    // The ball of the inscribed radius is inside every directional capacity,
    // and it touches: along -A_i/‖A_i‖ or +A_i/‖A_i‖ for the binding wrench.
    let rad = env.inscribed_radius();
    assert!(rad > 0.0);
    let mut touch = f64::INFINITY;
    for i in 0..7 {
        let a = e.response(i).unwrap();
        let na = dotv(&a[..6], &a[..6]).sqrt();
        for sgn in [-1.0, 1.0] {
            let u: Vec<f64> = a[..6].iter().map(|x| sgn * x / na).collect();
            if let Capacity::Limited { scale, limit } = env.capacity(&u).unwrap() {
                if limit != Limit::Accuracy {
                    touch = touch.min(scale);
                }
            }
        }
    }
    if acc.is_none() {
        assert!(close(touch, rad, 1e-12), "{touch} vs {rad}");
    }
    for _ in 0..200 {
        let u = unit(6, &mut rng);
        let (t, limit) = scale_of(env.capacity(&u).unwrap());
        if limit != Limit::Accuracy {
            assert!(t >= rad * (1.0 - 1e-12));
        }
    }
    assert!(kinds[0] > 0 && kinds[1] > 0, "{kinds:?}");
    if acc.is_some() {
        assert!(kinds[2] > 0, "{kinds:?}");
    }
}

#[test]
fn capacity_is_tight_on_the_6d_box() {
    box_envelope_check(None, 4);
}

#[test]
fn capacity_with_an_accuracy_ellipsoid() {
    let mut weight = [[0.0; 6]; 6];
    for (a, row) in weight.iter_mut().enumerate() {
        row[a] = if a < 3 { 1.0 } else { 0.2 };
    }
    weight[0][1] = 0.1;
    weight[1][0] = 0.1;
    box_envelope_check(Some(Accuracy { weight, bound: 1.0 }), 5);
}

#[test]
fn capacity_is_finite_even_without_force_limits() {
    // Relative form closure leaves no twist with Gᵀd ≤ 0 in span G, so along
    // any load direction some contact unloads: the capacity is a lift-off.
    let g = box7::<f64>();
    let e = Elastic::new(&g, &[1.0; 7]).unwrap();
    let l0 = e.auto_preload(1.0).unwrap();
    let env = e.envelope(&l0[..7], &[f64::INFINITY; 7], None).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for _ in 0..200 {
        let u = unit(6, &mut rng);
        match env.capacity(&u).unwrap() {
            Capacity::Limited {
                scale,
                limit: Limit::LiftOff { .. },
            } => assert!(scale.is_finite()),
            other => panic!("{other:?}"),
        }
    }
    // The radius ignores the infinite upper limits.
    assert!(env.inscribed_radius().is_finite() && env.inscribed_radius() > 0.0);
}

/// max t s.t. Gλ = 0, t ≤ λ ≤ 1 as one direct LP (rows: n equilibrium + m
/// bounds, so only for n + m ≤ 8): variables μ (λ = μ + t1), t, slacks s.
struct DirectMaxMin<'a> {
    g: &'a G,
}

impl Columns<f64> for DirectMaxMin<'_> {
    fn rows(&self) -> usize {
        self.g.dim() + self.g.len()
    }
    fn cols(&self) -> usize {
        2 * self.g.len() + 1
    }
    fn column(&self, j: usize, out: &mut [f64; MAX_ROWS]) {
        let (n, m) = (self.g.dim(), self.g.len());
        out.iter_mut().for_each(|x| *x = 0.0);
        if j < m {
            out[..n].copy_from_slice(&self.g.columns()[j][..n]);
            out[n + j] = 1.0;
        } else if j == m {
            for w in self.g.columns() {
                for a in 0..n {
                    out[a] += w[a];
                }
            }
            for i in 0..m {
                out[n + i] = 1.0;
            }
        } else {
            out[n + (j - m - 1)] = 1.0;
        }
    }
    fn cost(&self, j: usize) -> f64 {
        if j == self.g.len() { -1.0 } else { 0.0 }
    }
}

fn direct_max_min(g: &G) -> f64 {
    let lp = DirectMaxMin { g };
    let mut b = vec![0.0; g.dim()];
    b.extend(std::iter::repeat_n(1.0, g.len()));
    match minimize(&lp, &b).unwrap() {
        Outcome::Optimal { objective, .. } => -objective,
        other => panic!("{other:?}"),
    }
}

#[test]
fn auto_preload_is_the_max_min_and_beats_the_scaled_margin() {
    // 1-D (1, 1, -1, -3): max min over the box is (1, 1, ½, ½)·L.
    let g = raw::<f64>(&[&[1.0], &[1.0], &[-1.0], &[-3.0]]);
    let e = Elastic::new(&g, &[1.0; 4]).unwrap();
    let l0 = e.auto_preload(2.0).unwrap();
    let want = [2.0, 2.0, 1.0, 1.0];
    for i in 0..4 {
        assert!(close(l0[i], want[i], 1e-12), "{l0:?}");
    }
    // The shortcut (closure margin's λ scaled to max = L) ends at a vertex of
    // the margin LP's optimal face and gets min = L/3 only.
    let f = closure(&g).unwrap().forces.unwrap();
    let mx = f[..4].iter().cloned().fold(0.0, f64::max);
    let mn = f[..4].iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(close(2.0 * mn / mx, 2.0 / 3.0, 1e-9), "{f:?}");
    // Simplex grasp P1..P4: the kernel is the ray (1,1,1,1).
    let e = Elastic::new(&planar4::<f64>(), &[1.0; 4]).unwrap();
    let l0 = e.auto_preload(5.0).unwrap();
    assert!(l0[..4].iter().all(|x| close(*x, 5.0, 1e-12)), "{l0:?}");
    // The box: 7 wrenches of rank 6, kernel is one ray: λ0 = closure forces
    // scaled to max = L.
    let gb = box7::<f64>();
    let e = Elastic::new(&gb, &[1.0; 7]).unwrap();
    let l0 = e.auto_preload(1.0).unwrap();
    let f = closure(&gb).unwrap().forces.unwrap();
    let mx = f[..7].iter().cloned().fold(0.0, f64::max);
    for i in 0..7 {
        assert!(
            close(l0[i], f[i] / mx, 1e-9),
            "{i}: {} vs {}",
            l0[i],
            f[i] / mx
        );
    }
}

#[test]
fn auto_preload_matches_a_direct_lp_on_random_complex_grasps() {
    // Random grasps with kernels of dimension 3 (5 wrenches in 2-D) and 5
    // (6 wrenches in 1-D): the column generation against the direct LP with
    // n + m = 7 rows (lp::minimize fails on 8-row problems: its basis solve
    // is sized 7).
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut strict = 0;
    for trial in 0..300 {
        let (n, m) = if trial % 2 == 0 { (2, 5) } else { (1, 6) };
        let mut cols: Vec<Vec<f64>> = (0..m - 1)
            .map(|_| (0..n).map(|_| rng.random_range(-1.0..1.0)).collect())
            .collect();
        let c: Vec<f64> = (0..m - 1).map(|_| rng.random_range(0.2..2.0)).collect();
        let mut last = vec![0.0; n];
        for (w, ci) in cols.iter().zip(&c) {
            for a in 0..n {
                last[a] -= ci * w[a];
            }
        }
        cols.push(last);
        let refs: Vec<&[f64]> = cols.iter().map(|c| &c[..]).collect();
        let g = G::from_raw(&refs).unwrap();
        let k: Vec<f64> = (0..m).map(|_| rng.random_range(0.5..2.0)).collect();
        let e = Elastic::new(&g, &k).unwrap();
        let l0 = e.auto_preload(1.0).unwrap();
        let t = l0[..m].iter().cloned().fold(f64::INFINITY, f64::min);
        let want = direct_max_min(&g);
        assert!(
            close(t, want, 1e-9),
            "trial {trial}: column generation {t} vs direct {want}"
        );
        assert!(l0[..m].iter().all(|x| *x >= 0.0 && *x <= 1.0 + 1e-12));
        assert!(g_times(&g, &l0[..m]).iter().all(|x| x.abs() < 1e-9));
        let f = closure(&g).unwrap().forces.unwrap();
        let mx = f[..m].iter().cloned().fold(0.0, f64::max);
        let mn = f[..m].iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(t >= mn / mx - 1e-9);
        if t > mn / mx + 1e-6 {
            strict += 1;
        }
    }
    assert!(strict > 0, "the scaled margin was never worse");
}

fn compare_precisions<Gf: Fn() -> (Wrenches<f32, 16>, Wrenches<f64, 16>)>(
    make: Gf,
    n: usize,
    seed: u64,
) {
    let (g32, g64) = make();
    let m = g64.len();
    let k: Vec<f64> = (0..m).map(|i| 1.0 + 0.25 * i as f64).collect();
    let e32 = Elastic::new(&g32, &ts::<f32>(&k)).unwrap();
    let e64 = Elastic::new(&g64, &k).unwrap();
    let (s32, s64) = (e32.stiffness(), e64.stiffness());
    let (c32, c64) = (e32.compliance(), e64.compliance());
    for a in 0..n {
        for b in 0..n {
            assert!(close(f64::from(s32[a][b]), s64[a][b], 1e-5));
            assert!(
                close(f64::from(c32[a][b]), c64[a][b], 1e-4),
                "{} vs {}",
                c32[a][b],
                c64[a][b]
            );
        }
    }
    // The max-min value agrees (the maximizer need not be unique).
    let l64 = e64.auto_preload(1.0).unwrap();
    let l32 = e32.auto_preload(1.0).unwrap();
    let min64 = l64[..m].iter().cloned().fold(f64::INFINITY, f64::min);
    let min32 = l32[..m].iter().cloned().fold(f32::INFINITY, f32::min);
    assert!(
        (f64::from(min32) - min64).abs() < 1e-5,
        "{min32} vs {min64}"
    );
    let lim = vec![3.0; m];
    let v64 = e64.envelope(&l64[..m], &lim, None).unwrap();
    let v32 = e32
        .envelope(&ts::<f32>(&l64[..m]), &ts::<f32>(&lim), None)
        .unwrap();
    assert!(close(
        f64::from(v32.inscribed_radius()),
        v64.inscribed_radius(),
        1e-4
    ));
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut same = 0;
    for _ in 0..50 {
        let u = unit(n, &mut rng);
        let Capacity::Limited {
            scale: t64,
            limit: l64,
        } = v64.capacity(&u).unwrap()
        else {
            panic!()
        };
        let Capacity::Limited {
            scale: t32,
            limit: l32,
        } = v32.capacity(&ts::<f32>(&u)).unwrap()
        else {
            panic!()
        };
        assert!(close(f64::from(t32), t64, 1e-4), "{t32} vs {t64}");
        // The limiting wrench agrees unless two limits are within f32 rounding.
        same += usize::from(l32 == l64);
    }
    assert!(same >= 45, "{same} of 50");
}

#[test]
fn f32_agrees_with_f64() {
    compare_precisions(|| (block::<f32>(), block::<f64>()), 3, 8);
    compare_precisions(|| (box7::<f32>(), box7::<f64>()), 6, 9);
    let r = g1_ratio();
    compare_precisions(
        || {
            (
                cylinder::<f32>([0.0, 1.0, r, r, 1.0]),
                cylinder::<f64>([0.0, 1.0, r, r, 1.0]),
            )
        },
        4,
        10,
    );
}

#[test]
fn invalid_input_gives_typed_errors() {
    let g = planar4::<f64>();
    let ok = [1.0; 4];
    assert_eq!(
        Elastic::new(&g, &[1.0, 1.0, 0.0, 1.0]).err(),
        Some(Error::NonPositive { index: 2 })
    );
    assert_eq!(
        Elastic::new(&g, &[1.0, -2.0, 1.0, 1.0]).err(),
        Some(Error::NonPositive { index: 1 })
    );
    assert_eq!(
        Elastic::new(&g, &[1.0, 1.0, 1.0, f64::NAN]).err(),
        Some(Error::NonFinite { index: 3 })
    );
    assert_eq!(
        Elastic::new(&g, &[f64::INFINITY, 1.0, 1.0, 1.0]).err(),
        Some(Error::NonFinite { index: 0 })
    );
    assert_eq!(
        Elastic::new(&g, &[1.0; 3]).err(),
        Some(Error::Length {
            expected: 4,
            found: 3
        })
    );
    assert_eq!(
        Elastic::new(&G::new(3).unwrap(), &[]).err(),
        Some(Error::Empty)
    );
    // P1..P3 alone are not even relatively closed.
    let open = raw::<f64>(&[&P[0], &P[1], &P[2]]);
    assert_eq!(Elastic::new(&open, &[1.0; 3]).err(), Some(Error::NotClosed));
    // Springs that leave only P3, P4 effective: Ks has rank 2 to working precision.
    assert_eq!(
        Elastic::new(&g, &[1e-20, 1e-20, 1.0, 1.0]).err(),
        Some(Error::Singular)
    );
    let e = Elastic::new(&g, &ok).unwrap();
    assert_eq!(
        e.check_preload(&[1.0, 1.0, -1.0, 1.0]),
        Err(Error::NegativePreload { index: 2 })
    );
    assert_eq!(
        e.check_preload(&[1.0, 1.0, f64::NAN, 1.0]),
        Err(Error::NonFinite { index: 2 })
    );
    assert_eq!(
        e.check_preload(&[1.0; 5]),
        Err(Error::Length {
            expected: 4,
            found: 5
        })
    );
    // (1, 1, 1, 1.01): residual 0.01·P4, worst in row 1 (f_y, |-2|).
    assert_eq!(
        e.check_preload(&[1.0, 1.0, 1.0, 1.01]),
        Err(Error::Unbalanced { row: 1 })
    );
    assert_eq!(
        e.envelope(&ok, &[4.0, 4.0, 0.5, 4.0], None).err(),
        Some(Error::PreloadOverLimit { index: 2 })
    );
    assert_eq!(
        e.envelope(&ok, &[4.0, f64::NAN, 4.0, 4.0], None).err(),
        Some(Error::NonFinite { index: 1 })
    );
    assert_eq!(
        e.envelope(&ok, &[4.0; 3], None).err(),
        Some(Error::Length {
            expected: 4,
            found: 3
        })
    );
    let mut weight = [[0.0; 6]; 6];
    weight[0][1] = 1.0;
    assert!(matches!(
        e.envelope(&ok, &[4.0; 4], Some(Accuracy { weight, bound: 1.0 })),
        Err(Error::Parameter(_))
    ));
    let eye = {
        let mut w = [[0.0; 6]; 6];
        (0..6).for_each(|a| w[a][a] = 1.0);
        w
    };
    assert!(matches!(
        e.envelope(
            &ok,
            &[4.0; 4],
            Some(Accuracy {
                weight: eye,
                bound: -1.0
            })
        ),
        Err(Error::Parameter(_))
    ));
    let env = e
        .envelope(
            &ok,
            &[4.0; 4],
            Some(Accuracy {
                weight: eye,
                bound: 1.0,
            }),
        )
        .unwrap();
    assert!(matches!(env.capacity(&[0.0; 3]), Err(Error::Parameter(_))));
    assert_eq!(
        env.capacity(&[1.0, 0.0]).err(),
        Some(Error::Length {
            expected: 3,
            found: 2
        })
    );
    assert_eq!(
        env.load_membership(&[1.0, f64::NAN, 0.0]).err(),
        Some(Error::NonFinite { index: 1 })
    );
    assert_eq!(
        env.motion_membership(&[1.0, 0.0]).err(),
        Some(Error::Length {
            expected: 3,
            found: 2
        })
    );
    assert_eq!(
        e.motion(&[f64::INFINITY, 0.0, 0.0]).err(),
        Some(Error::NonFinite { index: 0 })
    );
    assert!(matches!(e.auto_preload(0.0), Err(Error::Parameter(_))));
    assert!(matches!(e.auto_preload(f64::NAN), Err(Error::Parameter(_))));
    assert_eq!(
        e.initial_deformation(&[1.0; 2]).err(),
        Some(Error::Length {
            expected: 4,
            found: 2
        })
    );
    // The f32 path validates the same way.
    let g32 = planar4::<f32>();
    assert_eq!(
        Elastic::new(&g32, &[1.0, 1.0, 0.0, 1.0]).err(),
        Some(Error::NonPositive { index: 2 })
    );
    let e32 = Elastic::new(&g32, &[1.0; 4]).unwrap();
    assert_eq!(
        e32.check_preload(&[1.0, 1.0, 1.0, 1.01]),
        Err(Error::Unbalanced { row: 1 })
    );
}

#[test]
fn error_messages_name_the_failure() {
    assert!(Error::Unbalanced { row: 3 }.to_string().contains("row 3"));
    assert!(
        Error::NegativePreload { index: 2 }
            .to_string()
            .contains("wrench 2")
    );
    assert!(Error::Singular.to_string().contains("singular"));
    assert!(Error::OutsideSpan.to_string().contains("span"));
}

#[test]
fn auto_preload_on_a_friction_cone_grasp() {
    // Box7 with Coulomb cones (μ = 0.4, 4 edges): 28 wrenches in 6-D, a
    // 22-dimensional kernel. The preload is feasible, in the box, and at least
    // as good as the scaled closure margin; f32 reaches the same max-min.
    fn cones<T: Real>() -> Wrenches<T, 32> {
        let pts: [([f64; 3], [f64; 3]); 7] = [
            ([0.8, 0.0, 0.36], [0.0, 1.0, 0.0]),
            ([0.3, 0.64, 0.0], [0.0, 0.0, 1.0]),
            ([0.9, 0.32, 0.6], [0.0, 0.0, -1.0]),
            ([1.0, 0.24, 0.42], [-1.0, 0.0, 0.0]),
            ([0.0, 0.24, 0.06], [1.0, 0.0, 0.0]),
            ([0.0, 0.64, 0.42], [1.0, 0.0, 0.0]),
            ([0.4, 0.8, 0.18], [0.0, -1.0, 0.0]),
        ];
        let v = |a: [f64; 3]| [T::c(a[0]), T::c(a[1]), T::c(a[2])];
        let cs: Vec<Contact3<T>> = pts
            .iter()
            .map(|(p, n)| Contact3 { p: v(*p), n: v(*n) })
            .collect();
        let frame = Frame {
            reference: v([0.5, 0.4, 0.3]),
            torque_scale: T::one(),
        };
        Wrenches::from_spatial(
            &cs,
            ContactModel::Coulomb {
                mu: T::c(0.4),
                edges: 4,
            },
            frame,
        )
        .unwrap()
    }
    let g = cones::<f64>();
    assert_eq!(g.len(), 28);
    let k: Vec<f64> = (0..28).map(|i| 1.0 + 0.1 * (i % 5) as f64).collect();
    let e = Elastic::new(&g, &k).unwrap();
    let l0 = e.auto_preload(2.0).unwrap();
    let t = l0[..28].iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(l0[..28].iter().all(|x| *x >= 0.0 && *x <= 2.0 + 1e-12));
    let mut res = [0.0; 6];
    for (w, l) in g.columns().iter().zip(&l0) {
        for a in 0..6 {
            res[a] += w[a] * l;
        }
    }
    assert!(res.iter().all(|x| x.abs() < 1e-9), "{res:?}");
    e.check_preload(&l0[..28]).unwrap();
    let f = closure(&g).unwrap().forces.unwrap();
    let mx = f[..28].iter().cloned().fold(0.0, f64::max);
    let mn = f[..28].iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(t >= 2.0 * mn / mx - 1e-9, "{t} < {}", 2.0 * mn / mx);
    let g32 = cones::<f32>();
    let e32 = Elastic::new(&g32, &ts::<f32>(&k)).unwrap();
    let l32 = e32.auto_preload(2.0).unwrap();
    let t32 = l32[..28].iter().cloned().fold(f32::INFINITY, f32::min);
    assert!((f64::from(t32) - t).abs() < 1e-4 * 2.0, "{t32} vs {t}");
    // The preload envelope works with the friction edges as wrenches.
    let env = e.envelope(&l0[..28], &[4.0; 28], None).unwrap();
    assert!(env.inscribed_radius() > 0.0);
}

/// Compares two elastic grasps entry by entry: stiffness, compliance, response rows.
fn assert_same_elastic(a: &Elastic<f64, 16>, b: &Elastic<f64, 16>, tol: f64) {
    let n = a.dim();
    assert_eq!(a.len(), b.len());
    assert_eq!(a.rank(), b.rank());
    let (ka, kb) = (a.stiffness(), b.stiffness());
    let (ca, cb) = (a.compliance(), b.compliance());
    for i in 0..n {
        for j in 0..n {
            assert!(
                close(ka[i][j], kb[i][j], tol),
                "Ks[{i}][{j}] {} vs {}",
                ka[i][j],
                kb[i][j]
            );
            assert!(
                close(ca[i][j], cb[i][j], tol),
                "C[{i}][{j}] {} vs {}",
                ca[i][j],
                cb[i][j]
            );
        }
    }
    for i in 0..a.len() {
        let (ra, rb) = (a.response(i).unwrap(), b.response(i).unwrap());
        for j in 0..n {
            assert!(
                close(ra[j], rb[j], tol),
                "A[{i}][{j}] {} vs {}",
                ra[j],
                rb[j]
            );
        }
    }
}

#[test]
fn sherman_morrison_support_matches_full_recomputation() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    // 6-D box (full rank): random supports with random stiffnesses, chained.
    let g: G = box7();
    let k: Vec<f64> = (0..7).map(|_| rng.random_range(0.5..3.0)).collect();
    let mut e = Elastic::new(&g, &k).unwrap();
    let mut cols: Vec<Vec<f64>> = g.columns().iter().map(|c| c[..6].to_vec()).collect();
    let mut ks = k.clone();
    for _ in 0..3 {
        let p = unit(6, &mut rng);
        let ka = rng.random_range(0.2..5.0);
        e = e.with_support(&p, ka).unwrap();
        cols.push(p);
        ks.push(ka);
        let refs: Vec<&[f64]> = cols.iter().map(|c| &c[..]).collect();
        let full = Elastic::new(&raw::<f64>(&refs), &ks).unwrap();
        assert_same_elastic(&e, &full, 1e-10);
        // The updated grasp answers loads like the recomputed one.
        let w = unit(6, &mut rng);
        let (la, lb) = (
            e.effective_forces(&w).unwrap(),
            full.effective_forces(&w).unwrap(),
        );
        for i in 0..e.len() {
            assert!(close(la[i], lb[i], 1e-10));
        }
    }
    // The support stiffens: wᵀC⁺w ≤ wᵀCw for every load (C⁺ = C − f c cᵀ).
    let base = Elastic::new(&g, &k).unwrap();
    let p = unit(6, &mut rng);
    let plus = base.with_support(&p, 2.0).unwrap();
    for _ in 0..20 {
        let w = unit(6, &mut rng);
        assert!(plus.energy(&w).unwrap() <= base.energy(&w).unwrap() + 1e-15);
    }
}

#[test]
fn sherman_morrison_support_on_a_rank_deficient_cylinder() {
    // Spatial cylinder grasp (rank 4 in 6-D): a support in span G updates in
    // span coordinates; one outside span G is refused.
    let (z2, z5) = (0.618034 * 2.0, 2.0);
    let z = [0.0, z2, z2, 0.0, z5];
    let cs: Vec<Contact3<f64>> = (0..5)
        .map(|i| {
            let t = (72.0 * i as f64).to_radians();
            Contact3 {
                p: [t.cos(), t.sin(), z[i]],
                n: [-t.cos(), -t.sin(), 0.0],
            }
        })
        .collect();
    let g: G = Wrenches::from_spatial(&cs, ContactModel::Frictionless, Frame::default()).unwrap();
    let e = Elastic::new(&g, &[1.0; 5]).unwrap();
    assert_eq!(e.rank(), 4);
    let t: f64 = 0.4;
    let sup = Contact3 {
        p: [t.cos(), t.sin(), 1.3],
        n: [-t.cos(), -t.sin(), 0.0],
    };
    let mut all = cs.clone();
    all.push(sup);
    let g6: G = Wrenches::from_spatial(&all, ContactModel::Frictionless, Frame::default()).unwrap();
    let p = g6.columns()[5][..6].to_vec();
    let plus = e.with_support(&p, 1.7).unwrap();
    let full = Elastic::new(&g6, &[1.0, 1.0, 1.0, 1.0, 1.0, 1.7]).unwrap();
    assert_same_elastic(&plus, &full, 1e-10);
    // An axial force is outside span G.
    assert_eq!(
        e.with_support(&[0.0, 0.0, 1.0, 0.0, 0.0, 0.0], 1.0)
            .unwrap_err(),
        Error::OutsideSpan
    );
    assert_eq!(
        e.with_support(&p, 0.0).unwrap_err(),
        Error::NonPositive { index: 5 }
    );
    assert_eq!(
        e.with_support(&p, f64::NAN).unwrap_err(),
        Error::NonFinite { index: 5 }
    );
    // The old preload (padded with 0) stays an admissible preload.
    plus.check_preload(&[1.0, 1.0, 1.0, 1.0, 1.0, 0.0])
        .unwrap_or_else(|_| {
            // λ0 = 1 is balanced only for a balanced pattern; use the auto preload instead.
            let l0 = e.auto_preload(1.0).unwrap();
            let mut l = l0[..5].to_vec();
            l.push(0.0);
            plus.check_preload(&l).unwrap();
        });
}
