//! Certified independent regions (ALGORITHMS.md §8.3): a proof that every
//! grasp in a 4-D box U_h × U_k × U_i × U_j of curve parameters is form
//! closed, and the largest such boxes.
//!
//! With raw inward normals N (positive multiples of the unit ones, so only
//! signs matter) and torques τ = (B − c) × N, the kernel of the 3 × 4 wrench
//! matrix is spanned by its signed cofactors λ_m = (−1)^m det(w without m);
//! a grasp is form closed iff all four are non-zero with one sign (the
//! labelling-free form of the β/Γ test of fixel-core: det[w_h, w_k, w_ρ] =
//! −D·Γ_ρ). Each cofactor involves three contacts, so each sign is proved over
//! a 3-D sub-box. The condition is necessary and sufficient pointwise: the
//! only conservatism is interval overestimation, which subdivision removes
//! (unlike the paper's sufficient "i between u_l and u_c" surfaces).
//!
//! Each sign is proved by interval arithmetic ([`crate::geom::interval`]:
//! enclosures of B and N over parameter intervals, mean-value tightened) and
//! branch and bound: a box whose enclosure has the right sign is done;
//! otherwise its centre is tested (a wrong sign there is a grasp of the box
//! that is not form closed) and it is split along its widest side, up to a
//! budget of boxes. No grid sampling: a `certified`
//! answer holds for every point of the box, up to the outward-rounding model
//! of the interval module.

use super::{Boxes, Construction, fixed_boxes};
use crate::geom::interval::{I, IVec};
use crate::part::curve::Boundary;
use std::cell::RefCell;
use std::collections::HashMap;

/// The outcome of [`certify`].
#[derive(Clone, Debug, PartialEq)]
pub struct Certificate {
    /// Every grasp in the box is form closed (proved).
    pub certified: bool,
    /// Boxes examined by the branch and bound.
    pub boxes: usize,
    /// A parameter point (h, k, i, j; unused entries at the box centre) where a
    /// sufficient condition fails, if one was found.
    pub counterexample: Option<[f64; 4]>,
    /// Which condition could not be proved ("" when certified).
    pub reason: String,
}

struct Enc<'a> {
    bd: &'a Boundary,
    cache: RefCell<HashMap<(u64, u64), (IVec, IVec)>>,
}

impl Enc<'_> {
    fn get(&self, r: [f64; 2]) -> (IVec, IVec) {
        let key = (r[0].to_bits(), r[1].to_bits());
        if let Some(v) = self.cache.borrow().get(&key) {
            return *v;
        }
        let v = self.bd.enclose(r[0], r[1]);
        let mut c = self.cache.borrow_mut();
        if c.len() > 200_000 {
            c.clear();
        }
        c.insert(key, v);
        v
    }
}

enum Proof<const D: usize> {
    Proved,
    Counter([f64; D]),
    Unknown,
}

/// Branch and bound: proves `fi(box).lo > 0` over `root`.
fn prove<const D: usize>(
    root: [[f64; 2]; D],
    fi: &dyn Fn(&[[f64; 2]; D]) -> I,
    fp: &dyn Fn(&[f64; D]) -> f64,
    budget: usize,
    used: &mut usize,
) -> Proof<D> {
    let mut stack = vec![root];
    while let Some(b) = stack.pop() {
        *used += 1;
        let iv = fi(&b);
        if iv.lo > 0.0 {
            continue;
        }
        let c: [f64; D] = std::array::from_fn(|d| 0.5 * (b[d][0] + b[d][1]));
        if !(fp(&c) > 0.0) {
            return Proof::Counter(c);
        }
        if *used >= budget {
            return Proof::Unknown;
        }
        let (mut wd, mut w) = (0, -1.0);
        for (d, r) in b.iter().enumerate() {
            if r[1] - r[0] > w {
                w = r[1] - r[0];
                wd = d;
            }
        }
        if w < 1e-13 {
            return Proof::Unknown;
        }
        let m = 0.5 * (b[wd][0] + b[wd][1]);
        let (mut l, mut r) = (b, b);
        l[wd][1] = m;
        r[wd][0] = m;
        stack.push(l);
        stack.push(r);
    }
    Proof::Proved
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// The torque reference of a cofactor: where the normal lines of the
/// contacts at parameters `a` and `b` meet (their torques are then small),
/// or their midpoint when the lines are parallel or meet far away.
fn torque_reference(bd: &Boundary, a: f64, b: f64) -> [f64; 2] {
    let (pa, pb) = (bd.point(a), bd.point(b));
    let (fa, fb) = (bd.normal_raw(a), bd.normal_raw(b));
    let d = cross(fa, fb);
    let centroid = [0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1])];
    if d.abs() > 1e-9 * (fa[0].hypot(fa[1]) * fb[0].hypot(fb[1])) {
        let s = cross([pb[0] - pa[0], pb[1] - pa[1]], fb) / d;
        let q = [pa[0] + s * fa[0], pa[1] + s * fa[1]];
        if q[0].hypot(q[1]) < 1e3 * bd.size.max(1e-300) {
            return q;
        }
    }
    centroid
}

/// Proves that every grasp in `boxes` (order h, k, i, j) is form closed.
/// `budget` bounds the boxes examined per condition.
pub fn certify(bd: &Boundary, boxes: &Boxes, budget: usize) -> Certificate {
    let enc = Enc {
        bd,
        cache: RefCell::new(HashMap::new()),
    };
    let mid = boxes.map(|r| 0.5 * (r[0] + r[1]));
    let fail = |reason: &str, used: usize, ce: Option<[f64; 4]>| Certificate {
        certified: false,
        boxes: used,
        counterexample: ce,
        reason: reason.to_string(),
    };
    if boxes
        .iter()
        .any(|r| !(r[0] <= r[1]) || r[1] - r[0] >= std::f64::consts::PI)
    {
        return fail("a region is empty or wider than π", 0, None);
    }
    let nr = |u: f64| bd.normal_raw(u);
    let mut used = 0usize;
    // Cofactor m of the 3 × 4 wrench matrix: (−1)^m det of the other three columns.
    const TRIPLES: [[usize; 3]; 4] = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];
    let names = ["h", "k", "i", "j"];
    let mut first_sign = 0.0;
    for (m, t) in TRIPLES.iter().enumerate() {
        let alt = if m % 2 == 0 { 1.0 } else { -1.0 };
        let c = torque_reference(bd, mid[t[0]], mid[t[1]]);
        let det_point = |x: &[f64; 3]| {
            let w = x.map(|u| {
                let (p, n) = (bd.point(u), nr(u));
                (n, cross([p[0] - c[0], p[1] - c[1]], n))
            });
            alt * (w[0].1 * cross(w[1].0, w[2].0) - w[1].1 * cross(w[0].0, w[2].0)
                + w[2].1 * cross(w[0].0, w[1].0))
        };
        let det_int = |b: &[[f64; 2]; 3]| {
            let cc = IVec::point(c);
            let w = b.map(|r| {
                let (p, n) = enc.get(r);
                (n, p.minus(cc).cross(n))
            });
            (w[0].1 * w[1].0.cross(w[2].0) - w[1].1 * w[0].0.cross(w[2].0)
                + w[2].1 * w[0].0.cross(w[1].0))
            .scale(alt)
        };
        let s = det_point(&[mid[t[0]], mid[t[1]], mid[t[2]]]).signum();
        if s == 0.0 || (m > 0 && s != first_sign) {
            return fail(
                &format!(
                    "the centre grasp is not form closed (cofactor without {})",
                    names[m]
                ),
                used,
                Some(mid),
            );
        }
        first_sign = s;
        let fi = |b: &[[f64; 2]; 3]| det_int(b).scale(s);
        let fp = |x: &[f64; 3]| s * det_point(x);
        let mut u = 0;
        let what = format!("sign of the cofactor without contact {}", names[m]);
        match prove(
            [boxes[t[0]], boxes[t[1]], boxes[t[2]]],
            &fi,
            &fp,
            budget,
            &mut u,
        ) {
            Proof::Proved => {}
            Proof::Counter(cx) => {
                let mut p = mid;
                for (k, idx) in t.iter().enumerate() {
                    p[*idx] = cx[k];
                }
                return fail(&what, used + u, Some(p));
            }
            Proof::Unknown => return fail(&format!("{what} (budget)"), used + u, None),
        }
        used += u;
    }
    Certificate {
        certified: true,
        boxes: used,
        counterexample: None,
        reason: String::new(),
    }
}

/// What [`maximize`] found.
#[derive(Clone, Debug)]
pub struct Maximal {
    /// The regions (order h, k, i, j).
    pub boxes: Boxes,
    /// The certificate of the final boxes.
    pub certificate: Certificate,
    /// The largest common half-width δ* (phase 1: maximizes the smallest region).
    pub common_half_width: f64,
    /// Certification calls made.
    pub calls: usize,
}

/// The largest certified boxes around the start grasp of `c`:
///
/// 1. the largest common half-width δ* (bisection on certified boxes
///    start ± δ; this maximizes the smallest region's parameter width); when
///    `floor` (e.g. the paper's fixed half-width) certifies, δ* ≥ floor;
/// 2. then each of the eight ends is pushed outward in turn (step doubling and
///    halving) while the boxes stay certified, so no region shrinks.
///
/// Returns `None` when not even a tiny box around the start certifies.
pub fn maximize(
    bd: &Boundary,
    c: &Construction,
    floor: Option<f64>,
    budget: usize,
) -> Option<Maximal> {
    let mut calls = 0usize;
    let mut ok = |b: &Boxes| {
        calls += 1;
        certify(bd, b, budget).certified
    };
    let tiny = 1e-4;
    if !ok(&fixed_boxes(c, tiny)) {
        return None;
    }
    let mut lo = tiny;
    if let Some(w) = floor.filter(|w| *w > tiny) {
        if ok(&fixed_boxes(c, w)) {
            lo = w;
        }
    }
    let mut hi = (lo * 1.6).max(0.02);
    while hi < 1.5 && ok(&fixed_boxes(c, hi)) {
        lo = hi;
        hi *= 1.6;
    }
    for _ in 0..16 {
        if hi - lo < 1e-4 * hi {
            break;
        }
        let m = 0.5 * (lo + hi);
        if ok(&fixed_boxes(c, m)) {
            lo = m;
        } else {
            hi = m;
        }
    }
    let delta = lo;
    let mut boxes = fixed_boxes(c, delta);
    // Phase 2: push each end outward.
    let mut step = [[delta * 0.5; 2]; 4];
    for _round in 0..6 {
        let mut moved = false;
        for ax in 0..4 {
            for side in 0..2 {
                let st = step[ax][side];
                if st < 1e-3 * delta.max(1e-3) {
                    continue;
                }
                let mut trial = boxes;
                if side == 0 {
                    trial[ax][0] -= st;
                } else {
                    trial[ax][1] += st;
                }
                if ok(&trial) {
                    boxes = trial;
                    step[ax][side] = st * 1.5;
                    moved = true;
                } else {
                    step[ax][side] = st * 0.4;
                }
            }
        }
        if !moved && step.iter().flatten().all(|s| *s < 1e-3 * delta.max(1e-3)) {
            break;
        }
    }
    let certificate = certify(bd, &boxes, budget);
    calls += 1;
    Some(Maximal {
        boxes,
        certificate,
        common_half_width: delta,
        calls,
    })
}
