//! An independent oracle for fixel-core's closure test, and the comparison of
//! fixel-core against it on more than 10^4 seeded random and near-degenerate grasps.
//!
//! # The oracle (f64, std, nothing from fixel-core's `linalg`, `lp` or `quality`)
//! * **Rank** and a basis of span W: a one-sided Jacobi SVD of the n × m wrench
//!   matrix (our own; its singular values are checked against nalgebra's
//!   values-only SVD — nalgebra 0.35's SVD is wrong when singular vectors are
//!   requested, dimforge/nalgebra#1172, seen here on a rank-2 5 × 7 matrix).
//!   A ratio σ_k/σ_1 in (`RANK_LO`, `RANK_HI`) makes the rank "too close to
//!   call" (the case counts as in the band): below 1e-6 the f64 data no longer
//!   fixes a thin hull's epsilon to the 1e-6 the comparison demands.
//! * **Facets** by exhaustive enumeration: every affinely independent n-subset
//!   S (normal ≠ 0) gives the hyperplane through S, whose normal `a` is the generalized cross
//!   product of the differences (cofactor determinants, our own Gaussian
//!   elimination; spot-checked against nalgebra's `determinant`). With the
//!   support value h(a) = max_i a·w_i, a subset is a facet when all wrenches lie
//!   on one side (h(±a) = ±b within `FACET_TOL`).
//! * **Decision**: e* = min over all candidate normals u = ±a of h(u). Every
//!   h(u) is ≥ the signed distance min_{|u|=1} h(u) of 0 to the hull boundary, and
//!   for a facet it equals its offset b, so e* is exactly "min over facets of the
//!   distance from 0 to the facet hyperplane" (the Ferrari–Canny epsilon) when 0
//!   is interior, is < 0 when 0 is outside some facet, and needs no support
//!   tolerance to decide. 0 is interior ⟺ rank n and e* > 0.
//! * **Relative closure** (rank r < n): the same oracle on the wrenches
//!   projected onto the top r left singular vectors.
//! * **Simplex grasps** (m = r + 1): t* = min λ of the unique barycentric
//!   coordinates (nalgebra LU), an exact value of the margin.
//! * **Margin bound** for every grasp: for any unit u with l(u) = min_i u·w_i,
//!   any λ ≥ 0 with Σλ = 1 and ‖Σλ_i w_i‖ ≤ res has min λ ≤ (h(u)+res)/(h(u)−l(u)),
//!   so core's t* must obey that bound for every candidate normal.
//!
//! # The band (where only consistency is required)
//! A case is *in the band* when `BOUNDARY_TOL`·s < |e*| ≤ `EPS_BAND`·s (s = the
//! largest wrench norm: 0 lies within 1e-7 relative of the hull boundary but
//! not on it up to round-off), or when its rank is too close to call. There
//! core's verdict is free (its LP tolerances are ~1e-9), but its certificates,
//! its rank range and the margin bound (so "margin tiny, or not Form, or the
//! hull is thin") are still checked. A case with |e*| ≤ 1e-12·s and a sure rank
//! is *on the boundary*: 0 ∈ ∂conv W up to round-off, and core must say
//! NotClosed. Everywhere outside the band verdict and rank must agree exactly,
//! and epsilon to a relative 1e-6. The test asserts that the band catches none
//! of the generic random grasps and under 10 % overall (it is the
//! constructed near-boundary families that land there, by design).

use fixel_core::{
    Contact2, Contact3, ContactModel, DEFAULT_EPSILON_BUDGET, Frame, Options, Origin, Verdict,
    Wrenches,
};
use nalgebra::{DMatrix, DVector};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

const CAP: usize = 64;
type W64 = Wrenches<f64, CAP>;
type V = [f64; 6];

/// |e*| ≤ EPS_BAND · s: the oracle's own decision is within 1e-7 (relative) of the boundary.
const EPS_BAND: f64 = 1e-7;
/// |e*| ≤ BOUNDARY_TOL · s with a sure rank: 0 lies on the hull boundary up to
/// round-off (by construction, or structurally: e.g. a box face without a contact
/// puts the hull in {f·n ≤ 0} with 0 on that face). The verdict must then be
/// NotClosed: not in the band, exact agreement required.
const BOUNDARY_TOL: f64 = 1e-12;
/// Singular-value ratios σ_k/σ_1 in (RANK_LO, RANK_HI) make the rank ambiguous.
const RANK_LO: f64 = 1e-14;
const RANK_HI: f64 = 1e-6;
/// Support tolerance (relative to s) for counting a candidate as a facet.
const FACET_TOL: f64 = 1e-10;
/// Certificates: w·d ≥ −CERT_TOL for escape twists; equilibrium residual of the forces.
const CERT_TOL: f64 = 1e-9;

// ---------------------------------------------------------------- small vector helpers

fn dot(n: usize, a: &V, b: &V) -> f64 {
    (0..n).map(|i| a[i] * b[i]).sum()
}

fn norm(n: usize, a: &V) -> f64 {
    dot(n, a, a).sqrt()
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

fn unit3(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v = [gauss(rng), gauss(rng), gauss(rng)];
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if l > 1e-3 {
            return [v[0] / l, v[1] / l, v[2] / l];
        }
    }
}

fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize3(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

// ---------------------------------------------------------------- the oracle

/// Determinant of the leading k × k block, Gaussian elimination with partial pivoting.
fn det(k: usize, mut a: [[f64; 6]; 6]) -> f64 {
    if k == 0 {
        return 1.0;
    }
    let mut d = 1.0;
    for c in 0..k {
        let mut p = c;
        let mut best = a[c][c].abs();
        for (r, row) in a.iter().enumerate().take(k).skip(c + 1) {
            if row[c].abs() > best {
                best = row[c].abs();
                p = r;
            }
        }
        if best == 0.0 {
            return 0.0;
        }
        if p != c {
            a.swap(p, c);
            d = -d;
        }
        let piv = a[c][c];
        d *= piv;
        let prow = a[c];
        for row in a.iter_mut().take(k).skip(c + 1) {
            let f = row[c] / piv;
            if f != 0.0 {
                for j in c..k {
                    row[j] -= f * prow[j];
                }
            }
        }
    }
    d
}

/// The hyperplane through n points of R^n: unit normal a (cofactors of the
/// difference matrix) and offset b, or None when the points are affinely dependent.
fn hyperplane(n: usize, pts: &[V]) -> Option<(V, f64)> {
    let mut a = [0.0; 6];
    if n == 1 {
        a[0] = 1.0;
        return Some((a, pts[0][0]));
    }
    let mut dm = [[0.0; 6]; 6];
    let mut prod = 1.0;
    for k in 1..n {
        for j in 0..n {
            dm[k - 1][j] = pts[k][j] - pts[0][j];
        }
        prod *= norm(n, &dm[k - 1]);
    }
    if prod == 0.0 {
        return None;
    }
    for (j, aj) in a.iter_mut().enumerate().take(n) {
        let mut minor = [[0.0; 6]; 6];
        for (row, drow) in minor.iter_mut().zip(dm.iter()).take(n - 1) {
            let mut cc = 0;
            for (c, &x) in drow.iter().enumerate().take(n) {
                if c != j {
                    row[cc] = x;
                    cc += 1;
                }
            }
        }
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        *aj = sign * det(n - 1, minor);
    }
    // Any unit normal is safe for the decision (h(u) ≥ e* for every u), so only
    // exactly dependent subsets are skipped: thin but valid hulls keep their facets.
    let na = norm(n, &a);
    if !(na > 0.0 && na.is_finite()) {
        return None;
    }
    for x in a.iter_mut().take(n) {
        *x /= na;
    }
    let b = pts.iter().take(n).map(|p| dot(n, &a, p)).sum::<f64>() / n as f64;
    Some((a, b))
}

/// Advances a k-combination of 0..m; false at the end.
fn next_comb(idx: &mut [usize], m: usize) -> bool {
    let k = idx.len();
    let mut i = k;
    while i > 0 {
        i -= 1;
        if idx[i] < m - k + i {
            idx[i] += 1;
            for j in i + 1..k {
                idx[j] = idx[j - 1] + 1;
            }
            return true;
        }
    }
    false
}

/// What the facet enumeration finds.
#[derive(Clone, Debug)]
struct Hull {
    /// e* = min over candidate normals of h(u): signed distance of 0 to the boundary.
    eps: f64,
    /// The minimizing direction.
    dir: V,
    /// Candidates that are facets (all wrenches on one side).
    facets: usize,
    /// Affinely independent n-subsets.
    candidates: usize,
    /// min over candidates of (h + res)/(h − l): an upper bound on any t*.
    tbound: f64,
}

fn hull(n: usize, pts: &[V], res: f64) -> Hull {
    let m = pts.len();
    let s = pts.iter().map(|p| norm(n, p)).fold(0.0, f64::max);
    let mut out = Hull {
        eps: f64::INFINITY,
        dir: [0.0; 6],
        facets: 0,
        candidates: 0,
        tbound: f64::INFINITY,
    };
    if m < n || n == 0 {
        out.eps = f64::NAN;
        return out;
    }
    let mut idx: Vec<usize> = (0..n).collect();
    let mut sub = [[0.0; 6]; 6];
    loop {
        for (k, &i) in idx.iter().enumerate() {
            sub[k] = pts[i];
        }
        if let Some((a, b)) = hyperplane(n, &sub[..n]) {
            let (mut hi, mut lo) = (f64::NEG_INFINITY, f64::INFINITY);
            for w in pts {
                let v = dot(n, &a, w);
                hi = hi.max(v);
                lo = lo.min(v);
            }
            out.candidates += 1;
            if hi - b <= FACET_TOL * s || b - lo <= FACET_TOL * s {
                out.facets += 1;
            }
            for (h, l, sg) in [(hi, lo, 1.0), (-lo, -hi, -1.0)] {
                if h < out.eps {
                    out.eps = h;
                    for (d, x) in out.dir.iter_mut().zip(a.iter()) {
                        *d = sg * x;
                    }
                }
                if h - l > 0.0 {
                    out.tbound = out.tbound.min((h + res) / (h - l));
                }
            }
        }
        if !next_comb(&mut idx, m) {
            break;
        }
    }
    if out.candidates == 0 {
        out.eps = f64::NAN;
    }
    out
}

/// Rank information from nalgebra's SVD.
struct RankInfo {
    /// σ_k / σ_1, sorted descending.
    ratios: Vec<f64>,
    /// Rank counting ratios > RANK_HI (the smallest plausible rank).
    r_lo: usize,
    /// Rank counting ratios > RANK_LO (the largest plausible rank).
    r_hi: usize,
    /// Left singular vectors in the same order (columns).
    u: Vec<V>,
    sigma: Vec<f64>,
}

/// One-sided (Hestenes) Jacobi SVD of G (n × m, columns `ws`): rotates the n
/// rows of G (vectors of R^m) until they are orthogonal. Returns the singular
/// values and the left singular vectors of G (the accumulated rotations), in
/// the order found. High relative accuracy, bounded sweeps.
fn jacobi_svd(n: usize, ws: &[V]) -> (Vec<f64>, Vec<V>) {
    let m = ws.len();
    // a[k] = k-th row of G, i.e. the k-th column of A = Gᵀ.
    let mut a: Vec<Vec<f64>> = (0..n).map(|k| ws.iter().map(|w| w[k]).collect()).collect();
    let mut v: Vec<V> = (0..n)
        .map(|k| {
            let mut e = [0.0; 6];
            e[k] = 1.0;
            e
        })
        .collect();
    let dotm = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    for _sweep in 0..60 {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let alpha = dotm(&a[p], &a[p]);
                let beta = dotm(&a[q], &a[q]);
                let gamma = dotm(&a[p], &a[q]);
                if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                // Rows p and q turn together: one index reads like the formula.
                #[allow(clippy::needless_range_loop)]
                for k in 0..m {
                    let (x, y) = (a[p][k], a[q][k]);
                    a[p][k] = c * x - s * y;
                    a[q][k] = s * x + c * y;
                }
                for row in v.iter_mut().take(n) {
                    let (x, y) = (row[p], row[q]);
                    row[p] = c * x - s * y;
                    row[q] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let sigma: Vec<f64> = a.iter().map(|r| dotm(r, r).sqrt()).collect();
    // column j of v is the j-th left singular vector
    let u: Vec<V> = (0..n)
        .map(|j| {
            let mut x = [0.0; 6];
            for (i, xi) in x.iter_mut().enumerate().take(n) {
                *xi = v[i][j];
            }
            x
        })
        .collect();
    (sigma, u)
}

fn rank_info(n: usize, ws: &[V]) -> RankInfo {
    let (sv, uv) = jacobi_svd(n, ws);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| sv[b].total_cmp(&sv[a]));
    let sigma: Vec<f64> = order.iter().map(|&k| sv[k]).collect();
    let s1 = sigma.first().copied().unwrap_or(0.0);
    let ratios: Vec<f64> = sigma
        .iter()
        .map(|x| if s1 > 0.0 { x / s1 } else { 0.0 })
        .collect();
    let cols: Vec<V> = order.iter().map(|&k| uv[k]).collect();
    RankInfo {
        r_lo: ratios.iter().filter(|&&x| x > RANK_HI).count(),
        r_hi: ratios.iter().filter(|&&x| x > RANK_LO).count(),
        ratios,
        u: cols,
        sigma,
    }
}

fn project(ri: &RankInfo, n: usize, r: usize, ws: &[V]) -> Vec<V> {
    ws.iter()
        .map(|w| {
            let mut y = [0.0; 6];
            for (k, yk) in y.iter_mut().enumerate().take(r) {
                *yk = dot(n, &ri.u[k], w);
            }
            y
        })
        .collect()
}

/// Barycentric coordinates of 0 for a simplex grasp (r + 1 points of R^r), by
/// nalgebra's LU, with the reciprocal condition number of the augmented matrix.
fn barycentric(r: usize, pts: &[V]) -> Option<(Vec<f64>, f64)> {
    let k = r + 1;
    if pts.len() != k {
        return None;
    }
    let a = DMatrix::from_fn(k, k, |i, j| if i < r { pts[j][i] } else { 1.0 });
    let sv = a.clone().singular_values();
    let rcond = sv.min() / sv.max();
    let mut b = DVector::zeros(k);
    b[r] = 1.0;
    let x = a.lu().solve(&b)?;
    Some((x.iter().copied().collect(), rcond))
}

// ---------------------------------------------------------------- grasps

#[derive(Clone, Debug)]
enum Case {
    Spatial(Vec<Contact3<f64>>),
    Planar(Vec<Contact2<f64>>),
    Raw(usize, Vec<V>),
}

/// The oracle's own wrenches of a case (frame c, L), for checking core's construction.
fn oracle_wrenches(case: &Case, frame: &Frame<f64>) -> (usize, Vec<V>) {
    let c = frame.reference;
    let l = frame.torque_scale;
    match case {
        Case::Spatial(cs) => (
            6,
            cs.iter()
                .map(|k| {
                    let r = [k.p[0] - c[0], k.p[1] - c[1], k.p[2] - c[2]];
                    let m = cross3(r, k.n);
                    [k.n[0], k.n[1], k.n[2], m[0] / l, m[1] / l, m[2] / l]
                })
                .collect(),
        ),
        Case::Planar(cs) => (
            3,
            cs.iter()
                .map(|k| {
                    let (rx, ry) = (k.p[0] - c[0], k.p[1] - c[1]);
                    [
                        k.n[0],
                        k.n[1],
                        (rx * k.n[1] - ry * k.n[0]) / l,
                        0.0,
                        0.0,
                        0.0,
                    ]
                })
                .collect(),
        ),
        Case::Raw(n, ws) => (*n, ws.clone()),
    }
}

fn build(case: &Case, frame: Frame<f64>) -> W64 {
    let g = match case {
        Case::Spatial(cs) => W64::from_spatial(cs, ContactModel::Frictionless, frame),
        Case::Planar(cs) => W64::from_planar(cs, ContactModel::Frictionless, frame),
        Case::Raw(n, ws) => {
            let rows: Vec<&[f64]> = ws.iter().map(|w| &w[..*n]).collect();
            W64::from_raw(&rows)
        }
    }
    .expect("valid grasp");
    // Core's wrench construction against the oracle's.
    let (n, ow) = oracle_wrenches(case, &frame);
    assert_eq!(g.dim(), n);
    assert_eq!(g.len(), ow.len());
    for (a, b) in g.columns().iter().zip(ow.iter()) {
        for k in 0..n {
            assert!(
                (a[k] - b[k]).abs() <= 1e-12 * (1.0 + b[k].abs()),
                "wrench {a:?} vs oracle {b:?}"
            );
        }
    }
    g
}

fn build32(case: &Case) -> Wrenches<f32, CAP> {
    match case {
        Case::Spatial(cs) => {
            let c32: Vec<Contact3<f32>> = cs
                .iter()
                .map(|c| Contact3 {
                    p: c.p.map(|x| x as f32),
                    n: c.n.map(|x| x as f32),
                })
                .collect();
            Wrenches::from_spatial(&c32, ContactModel::Frictionless, Frame::default())
        }
        Case::Planar(cs) => {
            let c32: Vec<Contact2<f32>> = cs
                .iter()
                .map(|c| Contact2 {
                    p: c.p.map(|x| x as f32),
                    n: c.n.map(|x| x as f32),
                })
                .collect();
            Wrenches::from_planar(&c32, ContactModel::Frictionless, Frame::default())
        }
        Case::Raw(n, ws) => {
            let rows32: Vec<Vec<f32>> = ws
                .iter()
                .map(|w| w[..*n].iter().map(|x| *x as f32).collect())
                .collect();
            let rows: Vec<&[f32]> = rows32.iter().map(|w| w.as_slice()).collect();
            Wrenches::from_raw(&rows)
        }
    }
    .expect("valid f32 grasp")
}

/// A contact on the boundary of a box with half-extents h, on face `face` (0..6), inward normal.
fn box_contact(rng: &mut ChaCha8Rng, h: [f64; 3], face: usize) -> Contact3<f64> {
    let axis = face / 2;
    let sign = if face % 2 == 0 { 1.0 } else { -1.0 };
    let mut p = [0.0; 3];
    for (k, pk) in p.iter_mut().enumerate() {
        *pk = if k == axis {
            sign * h[k]
        } else {
            rng.random_range(-h[k]..h[k])
        };
    }
    let mut n = [0.0; 3];
    n[axis] = -sign;
    Contact3 { p, n }
}

fn tilt3(rng: &mut ChaCha8Rng, n: [f64; 3], max: f64) -> [f64; 3] {
    let t = unit3(rng);
    let a = rng.random_range(0.0..max);
    normalize3([n[0] + a * t[0], n[1] + a * t[1], n[2] + a * t[2]])
}

fn gen_box3(rng: &mut ChaCha8Rng) -> Case {
    let h = [
        rng.random_range(0.5..1.5),
        rng.random_range(0.5..1.5),
        rng.random_range(0.5..1.5),
    ];
    let m = rng.random_range(7..=9);
    let cover = rng.random_bool(0.7); // first six contacts one per face: closure becomes likely
    let tilt = rng.random_bool(0.3);
    let cs = (0..m)
        .map(|i| {
            let face = if cover && i < 6 {
                i
            } else {
                rng.random_range(0..6)
            };
            let mut c = box_contact(rng, h, face);
            if tilt {
                c.n = tilt3(rng, c.n, 0.3);
            }
            c
        })
        .collect();
    Case::Spatial(cs)
}

fn gen_ellipsoid3(rng: &mut ChaCha8Rng) -> Case {
    let ax = [
        rng.random_range(0.4..1.6),
        rng.random_range(0.4..1.6),
        rng.random_range(0.4..1.6),
    ];
    let m = rng.random_range(7..=9);
    // Often the first six points scatter around the six axis directions (closure becomes likely).
    let spread = rng.random_bool(0.6);
    let cs = (0..m)
        .map(|i| {
            let u = if spread && i < 6 {
                let mut d = [0.0; 3];
                d[i / 2] = if i % 2 == 0 { 1.0 } else { -1.0 };
                let e = unit3(rng);
                normalize3([d[0] + 0.6 * e[0], d[1] + 0.6 * e[1], d[2] + 0.6 * e[2]])
            } else {
                unit3(rng)
            };
            let p = [ax[0] * u[0], ax[1] * u[1], ax[2] * u[2]];
            let n = normalize3([-u[0] / ax[0], -u[1] / ax[1], -u[2] / ax[2]]);
            Contact3 { p, n }
        })
        .collect();
    Case::Spatial(cs)
}

/// Unit sphere, inward normals through the centre: no torques, rank 3.
fn gen_sphere3(rng: &mut ChaCha8Rng) -> Case {
    let m = rng.random_range(4..=9);
    Case::Spatial(
        (0..m)
            .map(|_| {
                let u = unit3(rng);
                Contact3 {
                    p: u,
                    n: [-u[0], -u[1], -u[2]],
                }
            })
            .collect(),
    )
}

/// All normals horizontal (coplanar): contacts on the four side faces of a box, rank ≤ 5.
fn gen_coplanar3(rng: &mut ChaCha8Rng) -> Case {
    let h = [
        rng.random_range(0.5..1.5),
        rng.random_range(0.5..1.5),
        rng.random_range(0.5..1.5),
    ];
    let m = rng.random_range(7..=9);
    Case::Spatial(
        (0..m)
            .map(|i| {
                let face = if i < 4 { i } else { rng.random_range(0..4) };
                box_contact(rng, h, face)
            })
            .collect(),
    )
}

fn planar_contacts(rng: &mut ChaCha8Rng, m: usize) -> Vec<Contact2<f64>> {
    let shape = rng.random_range(0..3);
    let (a, b) = (rng.random_range(0.4..1.6), rng.random_range(0.4..1.6));
    let tilt = rng.random_bool(0.3);
    (0..m)
        .map(|i| {
            let (p, n) = match shape {
                0 => {
                    // rectangle, first four contacts one per side
                    let side = if i < 4 { i } else { rng.random_range(0..4) };
                    match side {
                        0 => ([a, rng.random_range(-b..b)], [-1.0, 0.0]),
                        1 => ([-a, rng.random_range(-b..b)], [1.0, 0.0]),
                        2 => ([rng.random_range(-a..a), b], [0.0, -1.0]),
                        _ => ([rng.random_range(-a..a), -b], [0.0, 1.0]),
                    }
                }
                1 => {
                    let t = rng.random_range(0.0..std::f64::consts::TAU);
                    let (c, s) = (t.cos(), t.sin());
                    let nn = [-c / a, -s / b];
                    let l = (nn[0] * nn[0] + nn[1] * nn[1]).sqrt();
                    ([a * c, b * s], [nn[0] / l, nn[1] / l])
                }
                _ => {
                    // regular k-gon, contacts on random edges
                    let k = 5;
                    let e = rng.random_range(0..k);
                    let t0 = std::f64::consts::TAU * e as f64 / k as f64;
                    let t1 = std::f64::consts::TAU * (e + 1) as f64 / k as f64;
                    let s = rng.random_range(0.0..1.0);
                    let p = [
                        a * ((1.0 - s) * t0.cos() + s * t1.cos()),
                        a * ((1.0 - s) * t0.sin() + s * t1.sin()),
                    ];
                    let tm = 0.5 * (t0 + t1);
                    (p, [-tm.cos(), -tm.sin()])
                }
            };
            let n = if tilt {
                let d = rng.random_range(-0.3..0.3);
                let (c, s) = (f64::cos(d), f64::sin(d));
                [c * n[0] - s * n[1], s * n[0] + c * n[1]]
            } else {
                n
            };
            Contact2 { p, n }
        })
        .collect()
}

fn gen_planar(rng: &mut ChaCha8Rng) -> Case {
    let m = rng.random_range(4..=6);
    Case::Planar(planar_contacts(rng, m))
}

/// Planar contacts embedded in 3-D (z = 0, normals in the plane): rank 3.
fn gen_planar_in_3d(rng: &mut ChaCha8Rng) -> (Case, Case) {
    let m = rng.random_range(4..=6);
    let cs = planar_contacts(rng, m);
    let c3 = cs
        .iter()
        .map(|c| Contact3 {
            p: [c.p[0], c.p[1], 0.0],
            n: [c.n[0], c.n[1], 0.0],
        })
        .collect();
    (Case::Spatial(c3), Case::Planar(cs))
}

fn rand_vec(rng: &mut ChaCha8Rng, n: usize) -> V {
    let mut v = [0.0; 6];
    for x in v.iter_mut().take(n) {
        *x = gauss(rng);
    }
    v
}

fn gen_raw(rng: &mut ChaCha8Rng) -> Case {
    let n = rng.random_range(2..=6);
    let m = rng.random_range(2..=n + 6);
    let scaled = rng.random_bool(0.3);
    let ws = (0..m)
        .map(|_| {
            let mut v = rand_vec(rng, n);
            if scaled {
                let s = 10f64.powf(rng.random_range(-1.0..1.0));
                v.iter_mut().for_each(|x| *x *= s);
            }
            v
        })
        .collect();
    Case::Raw(n, ws)
}

const PERTURB: [f64; 4] = [0.0, 1e-12, 1e-9, 1e-6];

/// Duplicated wrenches (exact, or perturbed by 1e-12, 1e-9, 1e-6).
fn gen_duplicates(rng: &mut ChaCha8Rng) -> Case {
    let delta = PERTURB[rng.random_range(0..PERTURB.len())];
    let k = rng.random_range(1..=3);
    if rng.random_bool(0.5) {
        let Case::Raw(n, mut ws) = gen_raw(rng) else {
            unreachable!()
        };
        for _ in 0..k {
            let mut w = ws[rng.random_range(0..ws.len())];
            for x in w.iter_mut().take(n) {
                *x += delta * gauss(rng);
            }
            ws.push(w);
        }
        Case::Raw(n, ws)
    } else {
        let Case::Spatial(mut cs) = gen_box3(rng) else {
            unreachable!()
        };
        for _ in 0..k {
            let mut c = cs[rng.random_range(0..cs.len())];
            for x in c.p.iter_mut() {
                *x += delta * gauss(rng);
            }
            cs.push(c);
        }
        Case::Spatial(cs)
    }
}

/// Wrenches in a random r-dimensional subspace (r < n), optionally perturbed
/// out of it by 1e-11 or 1e-7 (rank ambiguous) or 1e-4 (rank n, a thin hull).
fn gen_rank_deficient(rng: &mut ChaCha8Rng) -> Case {
    let n = rng.random_range(2..=6);
    let r = rng.random_range(1..n);
    let m = rng.random_range(r + 1..=r + 6);
    let basis: Vec<V> = (0..r).map(|_| rand_vec(rng, n)).collect();
    let delta = [0.0, 0.0, 1e-11, 1e-7, 1e-4][rng.random_range(0..5)];
    let ws = (0..m)
        .map(|_| {
            let z: Vec<f64> = (0..r).map(|_| gauss(rng)).collect();
            let mut w = [0.0; 6];
            for (b, zk) in basis.iter().zip(z.iter()) {
                for i in 0..n {
                    w[i] += b[i] * zk;
                }
            }
            for x in w.iter_mut().take(n) {
                *x += delta * gauss(rng);
            }
            w
        })
        .collect();
    Case::Raw(n, ws)
}

/// n + 1 affinely independent wrenches with the last = −Σ c_i w_i, c_1 = δ:
/// 0 exactly on the hull boundary (δ = 0), within ~1e-9 of it, or clearly inside/outside.
fn gen_simplex_boundary(rng: &mut ChaCha8Rng) -> Case {
    let n = rng.random_range(2..=6);
    let d = [
        0.0, 0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-5, -1e-5, 1e-3, -1e-3,
    ][rng.random_range(0..10)];
    let mut ws: Vec<V> = (0..n).map(|_| rand_vec(rng, n)).collect();
    let mut last = [0.0; 6];
    for (i, w) in ws.iter().enumerate() {
        let c = if i == 0 {
            d
        } else {
            rng.random_range(0.2..1.0)
        };
        for k in 0..n {
            last[k] -= c * w[k];
        }
    }
    ws.push(last);
    ws.shuffle(rng);
    Case::Raw(n, ws)
}

/// A facet through 0: n points in the hyperplane a·x = 0 around 0, the others
/// strictly behind it; then everything shifted by δ·a (0 inside for δ > 0).
fn gen_facet_boundary(rng: &mut ChaCha8Rng) -> Case {
    let n = rng.random_range(2..=6);
    let mut a = rand_vec(rng, n);
    let na = norm(n, &a);
    a.iter_mut().for_each(|x| *x /= na);
    let proj = |v: V| {
        let t = dot(n, &a, &v);
        let mut o = v;
        for k in 0..n {
            o[k] -= t * a[k];
        }
        o
    };
    let mut ws: Vec<V> = (0..n - 1).map(|_| proj(rand_vec(rng, n))).collect();
    let mut last = [0.0; 6];
    for w in &ws {
        let c = rng.random_range(0.2..1.0);
        for k in 0..n {
            last[k] -= c * w[k];
        }
    }
    ws.push(last);
    for _ in 0..rng.random_range(1..=5) {
        let v = rand_vec(rng, n);
        let t = dot(n, &a, &v);
        let depth = t.abs() + rng.random_range(0.1..1.0);
        let mut w = v;
        for k in 0..n {
            w[k] += (-depth - t) * a[k];
        }
        ws.push(w);
    }
    let d = [0.0, 0.0, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, -1e-3][rng.random_range(0..8)];
    for w in ws.iter_mut() {
        for k in 0..n {
            w[k] += d * a[k];
        }
    }
    ws.shuffle(rng);
    Case::Raw(n, ws)
}

/// Four contacts on a rectangle: left/right at heights y1, y2 = y1 + δ, bottom/top
/// at x3 ≠ x4. Form closed iff (y2 − y1)(x3 − x4) < 0; δ = 0 is critical (boundary).
fn gen_rect_critical(rng: &mut ChaCha8Rng) -> Case {
    let (a, b) = (rng.random_range(0.5..1.5), rng.random_range(0.5..1.5));
    let y1 = rng.random_range(-0.4 * b..0.4 * b);
    let d = [
        0.0, 0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, -1e-3,
    ][rng.random_range(0..10)];
    let x3 = rng.random_range(-0.9 * a..0.9 * a);
    let x4 = rng.random_range(-0.9 * a..0.9 * a);
    let mut cs = vec![
        Contact2 {
            p: [-a, y1],
            n: [1.0, 0.0],
        },
        Contact2 {
            p: [a, y1 + d],
            n: [-1.0, 0.0],
        },
        Contact2 {
            p: [x3, -b],
            n: [0.0, 1.0],
        },
        Contact2 {
            p: [x4, b],
            n: [0.0, -1.0],
        },
    ];
    cs.shuffle(rng);
    Case::Planar(cs)
}

// ---------------------------------------------------------------- comparison

#[derive(Default, Debug)]
struct Fam {
    total: usize,
    form: usize,
    relative: usize,
    not_closed: usize,
    band: usize,
    band_core_form: usize,
    rank_band: usize,
    boundary: usize,
    core_errors: usize,
    eps_compared: usize,
    simplex_exact: usize,
    max_eps_rel: f64,
    max_res: f64,
    min_cert: f64,
}

/// What one case established, for callers that cross-check further.
struct Checked {
    verdict: Option<Verdict>,
    margin: Option<f64>,
}

fn to_dual(g: &W64, t: [f64; 6]) -> V {
    let l = g.torque_scale();
    let mut d = t;
    let rot = match g.origin() {
        Origin::Planar => 2..3,
        Origin::Spatial => 3..6,
        Origin::Raw => 0..0,
    };
    for k in rot {
        d[k] *= l;
    }
    d
}

fn check(fam: &mut Fam, fails: &mut Vec<String>, label: &str, g: &W64) -> Checked {
    macro_rules! fail {
        ($($t:tt)*) => {{ if fails.len() < 40 { fails.push(format!("[{label}] {}", format!($($t)*))); } }};
    }
    fam.total += 1;
    let n = g.dim();
    let ws: Vec<V> = g.columns().to_vec();
    let m = ws.len();
    let s = ws.iter().map(|w| norm(n, w)).fold(0.0, f64::max);
    let ri = rank_info(n, &ws);
    let rank_ambiguous = ri.r_lo != ri.r_hi;

    let core = fixel_core::closure(g);
    let an = fixel_core::analyze(g, &Options::default());
    let c = match core {
        Ok(c) => c,
        Err(e) => {
            fam.core_errors += 1;
            // Allowed only where the oracle itself cannot decide.
            let r = ri.r_hi;
            let pts = if r == n {
                ws.clone()
            } else {
                project(&ri, n, r, &ws)
            };
            let h = hull(r, &pts, 0.0);
            if !(rank_ambiguous || h.eps.abs() <= EPS_BAND * s) {
                fail!(
                    "core error {e:?} on a decisive case (rank {r}, e* = {:e}): {ws:?}",
                    h.eps
                );
            }
            return Checked {
                verdict: None,
                margin: None,
            };
        }
    };
    // analyze must agree with closure exactly.
    match &an {
        Ok(a) => {
            if a.closure.verdict != c.verdict
                || a.closure.rank != c.rank
                || a.closure.margin != c.margin
            {
                fail!(
                    "analyze closure {:?} differs from closure {:?}",
                    a.closure.verdict,
                    c.verdict
                );
            }
        }
        Err(e) => fail!("analyze failed with {e:?} where closure succeeded"),
    }
    match c.verdict {
        Verdict::Form => fam.form += 1,
        Verdict::Relative { .. } => fam.relative += 1,
        Verdict::NotClosed => fam.not_closed += 1,
    }
    if c.dim != n || c.c_determinate != (c.rank == n) {
        fail!("dim/c_determinate inconsistent: {c:?}");
    }
    if let Verdict::Relative { rank } = c.verdict {
        if rank != c.rank || rank >= n {
            fail!("Relative rank {rank} vs rank {} (n = {n})", c.rank);
        }
    }
    if c.verdict == Verdict::Form && c.rank != n {
        fail!("Form with rank {} < {n}", c.rank);
    }

    // ---- rank
    if c.rank < ri.r_lo || c.rank > ri.r_hi {
        fail!(
            "core rank {} outside the oracle's [{}, {}] (σ ratios {:?})",
            c.rank,
            ri.r_lo,
            ri.r_hi,
            ri.ratios
        );
    }
    // ---- certificates (item 4)
    let mut res_norm = 0.0;
    if let Some(t) = c.margin {
        let Some(lam) = c.forces else {
            fail!("margin without forces");
            return Checked {
                verdict: Some(c.verdict),
                margin: c.margin,
            };
        };
        let lam = &lam[..m];
        let sum: f64 = lam.iter().sum();
        let mut r = [0.0; 6];
        for (l, w) in lam.iter().zip(ws.iter()) {
            for k in 0..n {
                r[k] += l * w[k];
            }
        }
        res_norm = norm(n, &r);
        fam.max_res = fam.max_res.max(res_norm / s.max(1.0));
        if (sum - 1.0).abs() > 1e-12 {
            fail!("Σλ = {sum} (verdict {:?}, t* = {t:e})", c.verdict);
        }
        if res_norm > CERT_TOL * s.max(1.0) {
            fail!("‖Σλw‖ = {res_norm:e} for verdict {:?}", c.verdict);
        }
        let lmin = lam.iter().copied().fold(f64::INFINITY, f64::min);
        if !(t >= 0.0) || lmin < t - 1e-12 {
            fail!("margin {t:e} vs min λ {lmin:e}");
        }
        if c.is_relatively_closed() && !(lmin > 0.0) {
            fail!("closed but min λ = {lmin:e}");
        }
    } else if c.is_relatively_closed() {
        fail!("closed verdict {:?} without a margin", c.verdict);
    }
    match c.verdict {
        Verdict::Form => {
            if c.escape_twist.is_some() {
                fail!("Form with an escape twist");
            }
        }
        Verdict::Relative { .. } => match c.escape_twist {
            // a twist in ker Gᵀ: no wrench does work on it
            Some(t) => {
                let d = to_dual(g, t);
                if (norm(n, &d) - 1.0).abs() > 1e-9 {
                    fail!("relative escape twist not unit: {d:?}");
                }
                for w in &ws {
                    if dot(n, w, &d).abs() > CERT_TOL * s.max(1.0) {
                        fail!(
                            "relative escape twist not in ker Gᵀ: w·d = {:e}",
                            dot(n, w, &d)
                        );
                    }
                }
            }
            None => fail!("Relative without the ker Gᵀ twist"),
        },
        Verdict::NotClosed => match c.escape_twist {
            Some(t) => {
                let d = to_dual(g, t);
                if !((norm(n, &d) - 1.0).abs() <= 1e-9) {
                    fail!("escape twist not unit: ‖d‖ = {}", norm(n, &d));
                }
                let mn = ws
                    .iter()
                    .map(|w| dot(n, w, &d))
                    .fold(f64::INFINITY, f64::min);
                fam.min_cert = fam.min_cert.min(mn / s.max(1.0));
                if mn < -CERT_TOL * s.max(1.0) {
                    fail!("escape twist violated: min w·d = {mn:e}");
                }
                let mx = ws
                    .iter()
                    .map(|w| dot(n, w, &d))
                    .fold(f64::NEG_INFINITY, f64::max);
                if c.rank > 0 && !rank_ambiguous && !(mx > 0.0) {
                    fail!("escape twist does no work on any wrench (max w·d = {mx:e})");
                }
                // Not even relatively closed: the twist lies in span G.
                if c.rank > 0 && c.rank < n && !rank_ambiguous {
                    let mut off = d;
                    for u in ri.u.iter().take(c.rank) {
                        let t = dot(n, u, &d);
                        for k in 0..n {
                            off[k] -= t * u[k];
                        }
                    }
                    if norm(n, &off) > 1e-9 {
                        fail!("escape twist leaves span G by {:e}", norm(n, &off));
                    }
                }
            }
            None => fail!("NotClosed without an escape twist"),
        },
    }

    // ---- the oracle's verdict at the rank it is sure of, or at core's rank (band)
    let r = if rank_ambiguous { c.rank } else { ri.r_lo };
    let mut in_band = rank_ambiguous;
    let mut on_boundary = false;
    let (expected, hl) = if r == 0 {
        (Verdict::NotClosed, None)
    } else {
        let pts = if r == n {
            ws.clone()
        } else {
            project(&ri, n, r, &ws)
        };
        let h = hull(r, &pts, res_norm + 1e-14 * s);
        if !h.eps.is_finite() {
            fail!("oracle found no candidate hyperplane at rank {r}");
            return Checked {
                verdict: Some(c.verdict),
                margin: c.margin,
            };
        }
        if h.eps.abs() <= BOUNDARY_TOL * s && !rank_ambiguous {
            on_boundary = true;
        } else if h.eps.abs() <= EPS_BAND * s {
            in_band = true;
        }
        let e = if h.eps > BOUNDARY_TOL * s {
            if r == n {
                Verdict::Form
            } else {
                Verdict::Relative { rank: r }
            }
        } else {
            Verdict::NotClosed
        };
        // Simplex grasps: t* is min of the barycentric coordinates.
        if m == r + 1 && !rank_ambiguous {
            if let Some((lam, rcond)) = barycentric(r, &pts) {
                if rcond > 1e-5 {
                    fam.simplex_exact += 1;
                    let tmin = lam.iter().copied().fold(f64::INFINITY, f64::min);
                    match c.margin {
                        Some(t) if tmin > -1e-9 => {
                            if (t - tmin.max(0.0)).abs() > 1e-9 {
                                fail!("simplex grasp: t* = {t:e}, barycentric min λ = {tmin:e}");
                            }
                        }
                        None if tmin < 1e-9 => {}
                        _ => fail!(
                            "simplex grasp: margin {:?} but barycentric min λ = {tmin:e}",
                            c.margin
                        ),
                    }
                }
            }
        }
        (e, Some(h))
    };
    if let (Some(t), Some(h)) = (c.margin, &hl) {
        if t > h.tbound + 1e-12 {
            fail!("margin {t:e} above the facet bound {:e}", h.tbound);
        }
    }
    if in_band {
        if rank_ambiguous {
            fam.rank_band += 1;
        }
        fam.band += 1;
        if c.verdict == Verdict::Form {
            fam.band_core_form += 1;
        }
        return Checked {
            verdict: Some(c.verdict),
            margin: c.margin,
        };
    }
    if on_boundary {
        fam.boundary += 1;
    }
    if c.rank != r {
        fail!("rank: core {} oracle {r}", c.rank);
    }
    if c.verdict != expected {
        fail!(
            "verdict: core {:?} (margin {:?}) oracle {expected:?} (e* = {:e}, s = {s}) wrenches {ws:?}",
            c.verdict,
            c.margin,
            hl.as_ref().map_or(0.0, |h| h.eps)
        );
    }
    // ---- epsilon (Form only; zero otherwise)
    let e1 = fixel_core::epsilon(g, DEFAULT_EPSILON_BUDGET);
    let e2 = an.ok().and_then(|a| a.epsilon);
    match (e1, e2) {
        (Ok(e1), Some(Ok(e2))) => {
            if e1.value != e2.value {
                fail!("epsilon() {} vs analyze() {}", e1.value, e2.value);
            }
            if c.verdict == Verdict::Form {
                let h = hl.as_ref().expect("hull at full rank");
                let rel = (e1.value - h.eps).abs() / h.eps;
                fam.eps_compared += 1;
                fam.max_eps_rel = fam.max_eps_rel.max(rel);
                if !(rel <= 1e-6) {
                    fail!(
                        "epsilon: core {:e} oracle {:e} (rel {rel:e})",
                        e1.value,
                        h.eps
                    );
                }
                // The reported direction's support value is the epsilon.
                let du = norm(n, &e1.direction);
                let hd = ws
                    .iter()
                    .map(|w| dot(n, w, &e1.direction))
                    .fold(f64::NEG_INFINITY, f64::max);
                if (du - 1.0).abs() > 1e-9 || (hd - e1.value).abs() > 1e-6 * e1.value {
                    fail!(
                        "epsilon direction: ‖u‖ = {du}, h(u) = {hd:e}, ε = {:e}",
                        e1.value
                    );
                }
            } else if e1.value != 0.0 {
                fail!("epsilon {} for a grasp that is not form closed", e1.value);
            }
        }
        (a, b) => fail!("epsilon failed: {a:?} / {b:?}"),
    }
    // ---- singular values against the oracle's Jacobi SVD
    if let Ok(sv) = fixel_core::singular_values(g) {
        let smax = ri.sigma[0];
        if (sv.max - smax).abs() > 1e-9 * smax {
            fail!("σ_max core {} oracle {smax} for {ws:?}", sv.max);
        }
        if r == n && ri.ratios[n - 1] > 1e-4 {
            let smin = ri.sigma[n - 1];
            if (sv.min - smin).abs() > 1e-6 * smin {
                fail!("σ_min core {} oracle {smin}", sv.min);
            }
        }
    } else {
        fail!("singular_values failed");
    }
    Checked {
        verdict: Some(c.verdict),
        margin: c.margin,
    }
}

// ---------------------------------------------------------------- tests

/// The oracle itself on hand-computed cases (so that it can be trusted).
#[test]
fn oracle_hand_cases() {
    // Cross-polytope ±e_i in R^n: ε = 1/√n, every facet at that distance.
    for n in 1..=6 {
        let mut ws = Vec::new();
        for i in 0..n {
            for sg in [1.0, -1.0] {
                let mut v = [0.0; 6];
                v[i] = sg;
                ws.push(v);
            }
        }
        let h = hull(n, &ws, 0.0);
        assert!(
            (h.eps - 1.0 / (n as f64).sqrt()).abs() < 1e-14,
            "n = {n}: {}",
            h.eps
        );
        assert_eq!(h.facets, 1 << n, "2^n facets of the cross-polytope");
        let ri = rank_info(n, &ws);
        assert_eq!((ri.r_lo, ri.r_hi), (n, n));
    }
    // Xiong's planar P1..P4: simplex grasp, λ = 1/4 each.
    let p = vec![
        [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [-1.0, -2.0, -1.0, 0.0, 0.0, 0.0],
    ];
    let (lam, _) = barycentric(3, &p).unwrap();
    for l in &lam {
        assert!((l - 0.25).abs() < 1e-14);
    }
    assert!(hull(3, &p, 0.0).eps > 0.0);
    // Its first three (0 outside): negative.
    assert!(hull(3, &p[..3], 0.0).eps < 0.0);
    // The unit simplex e_1..e_n, −(1,…,1)/n·k: 0 on the boundary when one weight is zero.
    let b = vec![
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, -1.0, 0.0, 0.0, 0.0, 0.0],
    ];
    assert!(hull(2, &b, 0.0).eps.abs() < 1e-15);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // The Jacobi SVD against nalgebra's values-only SVD, on full-rank and rank-deficient G.
    for trial in 0..200 {
        let n = 1 + trial % 6;
        let m = rng.random_range(1..=12);
        let r = if trial % 3 == 0 {
            rng.random_range(1..=n)
        } else {
            n
        };
        let basis: Vec<V> = (0..r).map(|_| rand_vec(&mut rng, n)).collect();
        let ws: Vec<V> = (0..m)
            .map(|_| {
                let mut w = [0.0; 6];
                for b in &basis {
                    let z = gauss(&mut rng);
                    for i in 0..n {
                        w[i] += z * b[i];
                    }
                }
                w
            })
            .collect();
        let ri = rank_info(n, &ws);
        let g = DMatrix::from_fn(n, m, |i, j| ws[j][i]);
        let mut nsv: Vec<f64> = g
            .svd(false, false)
            .singular_values
            .iter()
            .copied()
            .collect();
        nsv.sort_by(|a, b| b.total_cmp(a));
        for (k, x) in nsv.iter().enumerate() {
            assert!(
                (ri.sigma[k] - x).abs() <= 1e-12 * ri.sigma[0],
                "σ_{k}: {} vs {x}",
                ri.sigma[k]
            );
        }
        // U orthonormal, and ‖Gᵀu_k‖ = σ_k.
        for a in 0..n {
            for b in 0..n {
                let e = if a == b { 1.0 } else { 0.0 };
                assert!((dot(n, &ri.u[a], &ri.u[b]) - e).abs() < 1e-12);
            }
            let gu: f64 = ws
                .iter()
                .map(|w| dot(n, w, &ri.u[a]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!((gu - ri.sigma[a]).abs() <= 1e-12 * ri.sigma[0]);
        }
        assert_eq!(ri.r_lo, r.min(m), "rank of a random rank-{r} G ({n} × {m})");
    }
    // Determinants against nalgebra's.
    for k in 1..=6 {
        for _ in 0..20 {
            let mut a = [[0.0; 6]; 6];
            for row in a.iter_mut().take(k) {
                for x in row.iter_mut().take(k) {
                    *x = gauss(&mut rng);
                }
            }
            let na = DMatrix::from_fn(k, k, |i, j| a[i][j]).determinant();
            assert!((det(k, a) - na).abs() <= 1e-12 * (1.0 + na.abs()));
        }
    }
    // The margin bound is tight for a symmetric simplex: t* = 1/(n+1) ≤ (h + 0)/(h − l).
    let reg = vec![
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [-0.5, 0.75f64.sqrt(), 0.0, 0.0, 0.0, 0.0],
        [-0.5, -(0.75f64.sqrt()), 0.0, 0.0, 0.0, 0.0],
    ];
    let h = hull(2, &reg, 0.0);
    assert!((h.tbound - 1.0 / 3.0).abs() < 1e-12, "{}", h.tbound);
    assert!((h.eps - 0.5).abs() < 1e-12);
}

#[test]
fn oracle_agrees_with_core_on_random_and_degenerate_grasps() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0001);
    let mut stats: BTreeMap<&'static str, Fam> = BTreeMap::new();
    let mut fails = Vec::new();
    type Gen = fn(&mut ChaCha8Rng) -> Case;
    let families: [(&'static str, Gen, usize); 11] = [
        ("box3", gen_box3, 2000),
        ("ellipsoid3", gen_ellipsoid3, 1500),
        ("sphere3", gen_sphere3, 500),
        ("coplanar3", gen_coplanar3, 700),
        ("planar", gen_planar, 2000),
        ("raw", gen_raw, 2000),
        ("duplicates", gen_duplicates, 800),
        ("rank_deficient", gen_rank_deficient, 800),
        ("simplex_boundary", gen_simplex_boundary, 600),
        ("facet_boundary", gen_facet_boundary, 600),
        ("rect_critical", gen_rect_critical, 400),
    ];
    for (name, gen_fn, count) in families {
        let fam = stats.entry(name).or_default();
        fam.min_cert = 0.0;
        for i in 0..count {
            let case = gen_fn(&mut rng);
            let g = build(&case, Frame::default());
            check(fam, &mut fails, &format!("{name} #{i}"), &g);
        }
    }
    // Planar contacts embedded in 3-D: Relative{3} exactly when the planar grasp is Form, same t*.
    {
        let fam = stats.entry("planar_in_3d").or_default();
        let mut pf = Fam::default();
        for i in 0..500 {
            let (c3, c2) = gen_planar_in_3d(&mut rng);
            let a = check(
                fam,
                &mut fails,
                &format!("planar_in_3d #{i}"),
                &build(&c3, Frame::default()),
            );
            let b = check(
                &mut pf,
                &mut fails,
                &format!("planar_in_3d/2d #{i}"),
                &build(&c2, Frame::default()),
            );
            let same = matches!(
                (a.verdict, b.verdict),
                (Some(Verdict::Relative { rank: 3 }), Some(Verdict::Form))
                    | (Some(Verdict::NotClosed), Some(Verdict::NotClosed))
                    | (Some(Verdict::NotClosed), Some(Verdict::Relative { .. }))
            );
            let close = match (a.margin, b.margin) {
                (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * x.max(y) + 1e-14,
                (None, None) => true,
                _ => false,
            };
            if !(same && close) {
                fails.push(format!(
                    "planar_in_3d #{i}: 3-D {:?}/{:?} vs planar {:?}/{:?}",
                    a.verdict, a.margin, b.verdict, b.margin
                ));
            }
        }
    }
    let mut total = Fam::default();
    eprintln!(
        "family            total   form    rel    not  bound   band (rank) b:form  err  eps-cmp simplex  max-eps-rel  max-res  min-w·d"
    );
    for (name, f) in &stats {
        eprintln!(
            "{name:<16} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>4} {:>8} {:>7}  {:>10.2e} {:>8.1e} {:>8.1e}",
            f.total,
            f.form,
            f.relative,
            f.not_closed,
            f.boundary,
            f.band,
            f.rank_band,
            f.band_core_form,
            f.core_errors,
            f.eps_compared,
            f.simplex_exact,
            f.max_eps_rel,
            f.max_res,
            f.min_cert
        );
        total.total += f.total;
        total.band += f.band;
        total.boundary += f.boundary;
        total.form += f.form;
    }
    eprintln!(
        "all: {} grasps, {} form closed, {} exactly on the boundary (decided), {} in the band",
        total.total, total.form, total.boundary, total.band
    );
    assert!(
        fails.is_empty(),
        "{} failures:\n{}",
        fails.len(),
        fails.join("\n")
    );
    assert!(total.total >= 10_000);
    // The band catches no generic random grasp, and a small fraction overall
    // (the boundary families are built to put 0 within 1e-9 of the boundary).
    for name in [
        "box3",
        "ellipsoid3",
        "planar",
        "raw",
        "coplanar3",
        "sphere3",
        "planar_in_3d",
    ] {
        assert_eq!(stats[name].band, 0, "{name}: generic grasps in the band");
    }
    assert!(
        total.band * 10 < total.total,
        "band: {} of {}",
        total.band,
        total.total
    );
    // Both verdicts are well represented where they should be.
    for name in ["box3", "ellipsoid3", "planar", "raw"] {
        let f = &stats[name];
        assert!(
            f.form * 20 > f.total && f.not_closed * 20 > f.total,
            "{name}: {f:?}"
        );
    }
    assert!(stats["sphere3"].relative * 10 > stats["sphere3"].total);
    assert!(
        stats["coplanar3"].relative + stats["coplanar3"].not_closed == stats["coplanar3"].total
    );
}

// ---------------------------------------------------------------- regressions

// Grasps on which fixel-core's LP failed before the fix in core/src/lp.rs
// (Harris ratio test, no immediate re-entry of the column that just left):
// near-duplicate wrenches (contacts 1e-9 apart) made it pivot on a 3.6e-9
// element and then cycle (IterationLimit) or return a garbage basis
// (Numerical), and a thin rank-3 set got an infeasible "optimal" basis.
// They are all clearly not closed (e* ≤ −1.4e-7·s) and need a certificate.
// box_near_duplicates_iteration_limit_a: n = 6, m = 11
#[rustfmt::skip]
const BOX_NEAR_DUPLICATES_ITERATION_LIMIT_A: &[[f64; 6]] = &[
    [-1.0, 0.0, 0.0, 0.0, -0.5249162883236518, 0.4142634221548309],
    [1.0, 0.0, 0.0, 0.0, -0.6572257604349725, 1.105604052680789],
    [0.0, -1.0, 0.0, 0.05131795669212025, 0.0, 0.6653982188045942],
    [0.0, 1.0, 0.0, 0.6673750000301797, 0.0, -0.3787742909112878],
    [0.0, 0.0, -1.0, 1.1810511643426895, 0.452405430595197, 0.0],
    [0.0, 0.0, 1.0, -0.16003620633264726, 0.10813137712565513, 0.0],
    [0.0, 1.0, 0.0, 0.576433303754209, 0.0, 0.10508736436574784],
    [0.0, 1.0, 0.0, -0.2935932611476736, 0.0, -0.2875134091950014],
    [1.0, 0.0, 0.0, 0.0, -0.6572257595704697, 1.1056040534403777],
    [0.0, 0.0, 1.0, -0.1600362060849573, 0.108131376750706, 0.0],
    [-1.0, 0.0, 0.0, 0.0, -0.524916287027156, 0.41426342238777475],
];
// box_near_duplicates_iteration_limit_b: n = 6, m = 10
#[rustfmt::skip]
const BOX_NEAR_DUPLICATES_ITERATION_LIMIT_B: &[[f64; 6]] = &[
    [-1.0, 0.0, 0.0, 0.0, -0.46135390238208895, 0.2181107086001588],
    [1.0, 0.0, 0.0, 0.0, -0.32478272146480397, 0.000538165200555274],
    [0.0, -1.0, 0.0, 0.710472973599021, 0.0, -0.506429759848805],
    [0.0, 1.0, 0.0, 0.12156976857527779, 0.0, 0.37610359441186714],
    [0.0, 0.0, -1.0, 0.7441113618651006, -0.5918692951989238, 0.0],
    [0.0, 0.0, 1.0, -0.13652183096398196, 0.6467970222699341, 0.0],
    [0.0, 0.0, 1.0, -0.6831874597580875, 0.5073238792259847, 0.0],
    [0.0, 0.0, 1.0, -0.1365218331312663, 0.6467970206917044, 0.0],
    [0.0, 1.0, 0.0, 0.12156976959726963, 0.0, 0.3761035934979006],
    [1.0, 0.0, 0.0, 0.0, -0.3247827213023787, 0.0005381666936922582],
];
// raw5_near_duplicates_numerical: n = 5, m = 9
#[rustfmt::skip]
const RAW5_NEAR_DUPLICATES_NUMERICAL: &[[f64; 5]] = &[
    [-0.5103930600567673, 1.7251379144921377, 0.46693782678422424, -1.0889043283283142, -0.6205282145244239],
    [-0.3931176508116501, 0.7639466426346783, -2.1501536400889294, -0.3384298566211275, -0.2674852403912933],
    [-1.142612779653704, -0.8017120123898779, 0.6540687505567213, -1.4574952957609613, 0.1651949638511053],
    [0.20395386799441287, -1.3219371769498167, 1.0197677288741287, -0.2878440123617013, 1.5922405711896588],
    [-0.3796724738276528, 1.2330919509904703, 2.0786235317871107, -1.124602586046501, -0.774366824828439],
    [-1.399647255277089, -0.31329691283181943, -0.2658911773121744, 0.07117891898889883, 0.1233978567301404],
    [0.2039538693390583, -1.321937176200756, 1.019767728347576, -0.2878440111666804, 1.5922405708298328],
    [-0.510393060796409, 1.7251379138210694, 0.466937828439941, -1.08890433062421, -0.6205282143927882],
    [-0.5103930602382314, 1.7251379139382812, 0.46693782726265776, -1.08890432762849, -0.6205282165130264],
];
// thin_rank3_numerical: n = 5, m = 3
#[rustfmt::skip]
const THIN_RANK3_NUMERICAL: &[[f64; 5]] = &[
    [-1.121156700961024, -1.2315205973078012, 0.11188843477001569, -0.4854919888157356, 3.4957849262066745],
    [-0.3805781851642928, -0.41804154898642787, 0.037980915967511006, -0.16480143213995604, 1.1866489180478292],
    [0.5647491826424748, 0.6203429243729065, -0.05636191415845572, 0.2445521578468543, -1.7608946070699458],
];
// A simplex grasp (6 wrenches in R^5) with two wrenches 1e-9 apart: G̃ is
// nearly singular, and the closed-form simplex path of core/src/closure.rs
// returned Numerical (its escape twist failed the check) instead of letting
// the LP decide.
#[rustfmt::skip]
const RAW5_SIMPLEX_NEAR_DUPLICATES: &[[f64; 5]] = &[
    [0.22883452358023107, 0.7431239565816015, 1.8352923084550357, -1.1073593863228475, -0.5595850160771503],
    [-1.0571086686587219, 1.4011460468421284, -0.39175067542620245, -1.3823924877638591, -0.59304918074782],
    [-0.4262637284147858, -0.6594481894725811, 0.8581081193963609, -0.7715971371221487, 0.22692429721016985],
    [-2.218107385622408, 1.5422888084618154, -1.1971754431368993, -1.0450842131331293, 0.0640422099235517],
    [-1.0959618499058235, 1.3428687741896093, 0.15721867275314708, -0.2101869222502758, 0.347962461450742],
    [-0.4262637289334314, -0.6594481893285131, 0.8581081197073449, -0.7715971360085401, 0.22692429801528446],
];
// 0 at the hull boundary (simplex of 7 wrenches in R^6, one barycentric weight ~0):
// t* ≈ −1e-10 is clamped to 0, and Σλ was 1 + 1.7e-9 (LP path) or 1 + 2.4e-10
// (closed-form simplex path, λ clamped at 0) before the forces were
// renormalized in core/src/closure.rs.
#[rustfmt::skip]
const SIMPLEX_ON_BOUNDARY: &[[f64; 6]] = &[
    [2.047642521945114, 0.03900994475427072, 2.4640753323886972, 1.2913714712810127, -2.246499664441452, 2.6154214722266875],
    [-0.4680202561088013, -0.3095096281760763, -1.068259511551471, -0.5943144101233986, 1.0229600822048641, -0.6652660219858497],
    [-0.9312045273776816, -0.5087255653173857, 0.2292296358997691, 0.9864205439041592, 1.6821174271748192, -1.6619650406882005],
    [-1.176766152231456, 1.0678706949697832, -1.948262558223363, -1.530253380619415, 2.0571139291854394, -0.6438168341153302],
    [-0.8590714025875347, -0.9650180793091309, -0.5094212878192753, -0.5451630608854152, 1.1622442388630152, 1.4083402712083344],
    [0.1336547278444162, -2.1038452106777976, -0.27829992694751965, -1.4950116076355442, -0.43701234583563253, -0.27830186621974184],
    [-0.9108403750531615, 1.483950187212351, -0.5400222935939057, 0.796940592476456, -0.3660281222501671, -1.1415101954032278],
];

fn raw_case<const N: usize>(rows: &[[f64; N]]) -> (W64, Vec<V>) {
    let slices: Vec<&[f64]> = rows.iter().map(|r| &r[..]).collect();
    let g = W64::from_raw(&slices).unwrap();
    let ws = g.columns().to_vec();
    (g, ws)
}

#[test]
fn lp_regressions_near_duplicates_thin_and_boundary() {
    // `r`: the rank the oracle checks at (for the thin set, whose σ ratios of
    // 3e-7 are in the rank band, core's rank 3: three points of R^3 never close).
    fn not_closed_with_certificate(name: &str, n: usize, r: usize, g: &W64, ws: &[V]) {
        let s = ws.iter().map(|w| norm(n, w)).fold(0.0, f64::max);
        let ri = rank_info(n, ws);
        assert!(ri.r_lo <= r && r <= ri.r_hi, "{name}: rank {r} plausible");
        let pts = if r == n {
            ws.to_vec()
        } else {
            project(&ri, n, r, ws)
        };
        let e = hull(r, &pts, 0.0).eps;
        assert!(
            e < -EPS_BAND * s,
            "{name}: the oracle says clearly not closed ({e:e})"
        );
        let c = fixel_core::closure(g).unwrap_or_else(|err| panic!("{name}: {err:?}"));
        assert_eq!(c.verdict, Verdict::NotClosed, "{name}");
        assert_eq!(c.rank, r, "{name}");
        let d = c.escape_twist.expect("escape twist");
        assert!((norm(n, &d) - 1.0).abs() < 1e-12, "{name}");
        for w in ws {
            assert!(
                dot(n, w, &d) >= -CERT_TOL * s.max(1.0),
                "{name}: w·d = {:e}",
                dot(n, w, &d)
            );
        }
    }
    let (g, ws) = raw_case(BOX_NEAR_DUPLICATES_ITERATION_LIMIT_A);
    not_closed_with_certificate("near duplicates A", 6, 6, &g, &ws);
    let (g, ws) = raw_case(BOX_NEAR_DUPLICATES_ITERATION_LIMIT_B);
    not_closed_with_certificate("near duplicates B", 6, 6, &g, &ws);
    let (g, ws) = raw_case(RAW5_NEAR_DUPLICATES_NUMERICAL);
    not_closed_with_certificate("raw near duplicates", 5, 5, &g, &ws);
    let (g, ws) = raw_case(THIN_RANK3_NUMERICAL);
    not_closed_with_certificate("thin rank 3", 5, 3, &g, &ws);
    let (g, ws) = raw_case(RAW5_SIMPLEX_NEAR_DUPLICATES);
    not_closed_with_certificate("simplex near duplicates", 5, 5, &g, &ws);

    let (g, ws) = raw_case(SIMPLEX_ON_BOUNDARY);
    let (lam, _) = barycentric(6, &ws).unwrap();
    assert!(
        lam.iter().copied().fold(f64::INFINITY, f64::min).abs() < 1e-9,
        "{lam:?}"
    );
    let c = fixel_core::closure(&g).unwrap();
    assert_eq!(c.verdict, Verdict::NotClosed);
    assert_eq!(c.margin, Some(0.0));
    let f = c.forces.unwrap();
    let sum: f64 = f[..ws.len()].iter().sum();
    assert!((sum - 1.0).abs() < 1e-12, "Σλ = {sum}");
}

fn rotation3(rng: &mut ChaCha8Rng) -> [[f64; 3]; 3] {
    let q = loop {
        let q = [gauss(rng), gauss(rng), gauss(rng), gauss(rng)];
        let l = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        if l > 1e-3 {
            break q.map(|x| x / l);
        }
    };
    let [w, x, y, z] = q;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn mul3(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

#[test]
fn invariance_under_rigid_motions_relabelling_scale_and_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0002);
    let mut fails: Vec<String> = Vec::new();
    let mut compared = 0usize;
    let mut eps_compared = 0usize;
    let same = |a: &fixel_core::Closure<f64, CAP>, b: &fixel_core::Closure<f64, CAP>| -> bool {
        let mg = match (a.margin, b.margin) {
            (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * x.abs().max(y.abs()) + 1e-14,
            (None, None) => true,
            _ => false,
        };
        a.verdict == b.verdict && a.rank == b.rank && mg
    };
    let eps_of = |g: &W64| {
        fixel_core::epsilon(g, DEFAULT_EPSILON_BUDGET)
            .expect("epsilon")
            .value
    };
    for i in 0..2400 {
        let spatial = i % 2 == 0;
        let case = if spatial {
            match i % 6 {
                0 => gen_box3(&mut rng),
                2 => gen_ellipsoid3(&mut rng),
                _ => {
                    if rng.random_bool(0.3) {
                        gen_sphere3(&mut rng)
                    } else {
                        gen_box3(&mut rng)
                    }
                }
            }
        } else {
            gen_planar(&mut rng)
        };
        let base_frame = Frame {
            reference: [gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)],
            torque_scale: 1.0,
        };
        let g0 = build(&case, base_frame);
        let c0 = fixel_core::closure(&g0).expect("closure");
        let e0 = eps_of(&g0);
        let tr = [gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)];
        let mut perm: Vec<usize> = (0..g0.len()).collect();
        perm.shuffle(&mut rng);
        let lscale = 10f64.powf(rng.random_range(-1.0..1.0));
        let new_ref = [gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)];
        let (rotated, rot_ref, translated, permuted) = match &case {
            Case::Spatial(cs) => {
                let r = rotation3(&mut rng);
                let rc = cs
                    .iter()
                    .map(|c| Contact3 {
                        p: mul3(&r, c.p),
                        n: mul3(&r, c.n),
                    })
                    .collect();
                let tc = cs
                    .iter()
                    .map(|c| Contact3 {
                        p: [c.p[0] + tr[0], c.p[1] + tr[1], c.p[2] + tr[2]],
                        n: c.n,
                    })
                    .collect();
                let pc = perm.iter().map(|&k| cs[k]).collect();
                (
                    Case::Spatial(rc),
                    mul3(&r, base_frame.reference),
                    Case::Spatial(tc),
                    Case::Spatial(pc),
                )
            }
            Case::Planar(cs) => {
                let t = rng.random_range(0.0..std::f64::consts::TAU);
                let (co, si) = (t.cos(), t.sin());
                let rot = |v: [f64; 2]| [co * v[0] - si * v[1], si * v[0] + co * v[1]];
                let rc = cs
                    .iter()
                    .map(|c| Contact2 {
                        p: rot(c.p),
                        n: rot(c.n),
                    })
                    .collect();
                let tc = cs
                    .iter()
                    .map(|c| Contact2 {
                        p: [c.p[0] + tr[0], c.p[1] + tr[1]],
                        n: c.n,
                    })
                    .collect();
                let pc = perm.iter().map(|&k| cs[k]).collect();
                let rr = rot([base_frame.reference[0], base_frame.reference[1]]);
                (
                    Case::Planar(rc),
                    [rr[0], rr[1], 0.0],
                    Case::Planar(tc),
                    Case::Planar(pc),
                )
            }
            Case::Raw(..) => unreachable!(),
        };
        let variants: [(&str, Case, Frame<f64>, bool); 5] = [
            (
                "rotation",
                rotated,
                Frame {
                    reference: rot_ref,
                    ..base_frame
                },
                true,
            ),
            ("translation", translated, base_frame, false),
            ("relabel", permuted, base_frame, true),
            (
                "torque scale",
                case.clone(),
                Frame {
                    torque_scale: lscale,
                    ..base_frame
                },
                false,
            ),
            (
                "reference",
                case.clone(),
                Frame {
                    reference: new_ref,
                    ..base_frame
                },
                false,
            ),
        ];
        for (what, cs, fr, eps_inv) in variants {
            let g = build(&cs, fr);
            let c = fixel_core::closure(&g).expect("closure");
            compared += 1;
            if !same(&c0, &c) {
                fails.push(format!(
                    "#{i} {what}: {:?} r{} {:?} vs {:?} r{} {:?}",
                    c0.verdict, c0.rank, c0.margin, c.verdict, c.rank, c.margin
                ));
            }
            if eps_inv {
                let e = eps_of(&g);
                eps_compared += 1;
                if (e - e0).abs() > 1e-9 * e0.max(e) {
                    fails.push(format!("#{i} {what}: epsilon {e0:e} vs {e:e}"));
                }
            }
        }
    }
    eprintln!("invariance: {compared} comparisons, {eps_compared} epsilon comparisons");
    assert!(
        fails.is_empty(),
        "{} failures:\n{}",
        fails.len(),
        fails[..fails.len().min(30)].join("\n")
    );
}

#[test]
fn f32_agrees_with_f64_on_well_conditioned_grasps() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0003);
    let mut fails: Vec<String> = Vec::new();
    let (mut verdicts, mut margins, mut max_dm) = (0usize, 0usize, 0.0f64);
    for i in 0..3000 {
        let case = match i % 5 {
            0 => gen_box3(&mut rng),
            1 => gen_ellipsoid3(&mut rng),
            2 => gen_sphere3(&mut rng),
            3 => gen_planar(&mut rng),
            _ => gen_raw(&mut rng),
        };
        let g64 = build(&case, Frame::default());
        let g32 = build32(&case);
        let c64 = fixel_core::closure(&g64).expect("f64 closure");
        let c32 = match fixel_core::closure(&g32) {
            Ok(c) => c,
            Err(e) => {
                fails.push(format!("#{i}: f32 closure failed: {e:?}"));
                continue;
            }
        };
        let n = g64.dim();
        let ws: Vec<V> = g64.columns().to_vec();
        let ri = rank_info(n, &ws);
        // well-conditioned: every singular value either clearly zero or clearly not
        let well = ri
            .ratios
            .iter()
            .all(|&x| x.is_finite() && !(1e-9..=1e-2).contains(&x))
            && ri.ratios.len() >= ri.r_lo;
        if !well {
            continue;
        }
        if c64.rank != c32.rank {
            fails.push(format!("#{i}: rank f64 {} f32 {}", c64.rank, c32.rank));
        }
        if c64.margin.is_some_and(|t| t > 1e-3) {
            verdicts += 1;
            if c64.verdict != c32.verdict {
                fails.push(format!(
                    "#{i}: verdict f64 {:?} f32 {:?} (t* = {:?})",
                    c64.verdict, c32.verdict, c64.margin
                ));
            }
        }
        if let (Some(a), Some(b)) = (c64.margin, c32.margin) {
            margins += 1;
            let dm = (a - f64::from(b)).abs();
            max_dm = max_dm.max(dm);
            if dm > 1e-4 {
                fails.push(format!("#{i}: margin f64 {a:e} f32 {b:e}"));
            }
        }
    }
    eprintln!(
        "f32 vs f64: {verdicts} verdicts compared (t* > 1e-3), {margins} margins, max |Δt*| = {max_dm:e}"
    );
    assert!(verdicts > 500 && margins > 500);
    assert!(
        fails.is_empty(),
        "{} failures:\n{}",
        fails.len(),
        fails[..fails.len().min(30)].join("\n")
    );
}

#[test]
fn coulomb_antipodal_pinch() {
    let pinch = [
        Contact2 {
            p: [-1.0, 0.0],
            n: [1.0, 0.0],
        },
        Contact2 {
            p: [1.0, 0.0],
            n: [-1.0, 0.0],
        },
    ];
    // Planar, mu = 0.5: the two friction cones (edges n ± 0.5 t) positively span the plane's wrench space.
    let g = W64::from_planar(
        &pinch,
        ContactModel::Coulomb { mu: 0.5, edges: 4 },
        Frame::default(),
    )
    .unwrap();
    assert_eq!(g.len(), 4);
    let c = fixel_core::closure(&g).unwrap();
    assert_eq!(c.verdict, Verdict::Form);
    assert_eq!(c.rank, 3);
    // The four edges sum to zero and form a simplex: λ = 1/4 each, t* = 1/4.
    assert!((c.margin.unwrap() - 0.25).abs() < 1e-12, "{:?}", c.margin);
    let ws: Vec<V> = g.columns().to_vec();
    let h = hull(3, &ws, 0.0);
    assert!(h.eps > 0.1, "oracle: {}", h.eps);
    let e = fixel_core::epsilon(&g, DEFAULT_EPSILON_BUDGET)
        .unwrap()
        .value;
    assert!((e - h.eps).abs() < 1e-12 * h.eps);
    // mu = 0: two opposing normals, a rank-1 relative closure only.
    let g0 = W64::from_planar(
        &pinch,
        ContactModel::Coulomb { mu: 0.0, edges: 4 },
        Frame::default(),
    )
    .unwrap();
    let c0 = fixel_core::closure(&g0).unwrap();
    assert_eq!(c0.verdict, Verdict::Relative { rank: 1 });
    assert!(!c0.is_form_closed());
    // Any mu > 0 closes the planar pinch; a tiny one gives a tiny margin.
    let gs = W64::from_planar(
        &pinch,
        ContactModel::Coulomb { mu: 1e-3, edges: 4 },
        Frame::default(),
    )
    .unwrap();
    assert_eq!(fixel_core::closure(&gs).unwrap().verdict, Verdict::Form);
    // In 3-D the Coulomb pinch cannot resist torsion about the finger axis: rank 5,
    // relatively closed; a soft finger's torsional friction completes form closure.
    let pinch3 = [
        Contact3 {
            p: [-1.0, 0.0, 0.0],
            n: [1.0, 0.0, 0.0],
        },
        Contact3 {
            p: [1.0, 0.0, 0.0],
            n: [-1.0, 0.0, 0.0],
        },
    ];
    let g3 = W64::from_spatial(
        &pinch3,
        ContactModel::Coulomb { mu: 0.5, edges: 6 },
        Frame::default(),
    )
    .unwrap();
    let c3 = fixel_core::closure(&g3).unwrap();
    assert_eq!(c3.verdict, Verdict::Relative { rank: 5 });
    let ws3: Vec<V> = g3.columns().to_vec();
    let ri = rank_info(6, &ws3);
    assert_eq!((ri.r_lo, ri.r_hi), (5, 5));
    assert!(hull(5, &project(&ri, 6, 5, &ws3), 0.0).eps > 0.0);
    let gsf = W64::from_spatial(
        &pinch3,
        ContactModel::SoftFinger {
            mu: 0.5,
            edges: 6,
            torsion: 0.1,
        },
        Frame::default(),
    )
    .unwrap();
    let csf = fixel_core::closure(&gsf).unwrap();
    assert_eq!(csf.verdict, Verdict::Form);
    let wsf: Vec<V> = gsf.columns().to_vec();
    assert!(hull(6, &wsf, 0.0).eps > 0.0);
}
