//! Independent contact regions for four frictionless contacts on a smooth
//! closed curve (Cornellà & Suárez; ALGORITHMS.md §7.3–7.4 and §8.3), and on
//! polygons ([`polygon`], the torque-box LP of §7.6).
//!
//! * [`opposite_points`]: all v with f(v) = −f(u) (every branch on
//!   non-convex curves), by scanning and Brent's method.
//! * [`gamma`]: Γ(u, v) = f(u) × (B(v) − B(u)); its zeros are the
//!   antipodal points ([`antipodal_points`], Prop. 1).
//! * [`hk_cells`]: the hk-space partition at the antipodal parameters (and, on
//!   non-convex curves, at inflections and their opposite points) with its
//!   FC cells by the sufficient condition (9).
//! * [`construct`]: the paper's six steps from a start (u_h0, u_k0): limit
//!   points u_l, u_u, critical points u_c, mid-points u_i0, u_j0, the FC
//!   check, and boxes of a given half-width with the paper's surface check.
//! * [`mod@certify`]: a proof (interval arithmetic + branch and bound) that
//!   every grasp in a 4-D box is form closed, and [`maximize`]: the largest
//!   such boxes.
//!
//! Parameters are radians of the curve's own parameterization. Values may
//! be unwrapped past 2π (as the paper's u_u = 7.025) so that every region
//! is an ordinary interval `[lo, hi]`.

#![allow(clippy::needless_range_loop)]

pub mod certify;
pub mod polygon;
pub mod report;
pub mod svg;

use crate::part::curve::Boundary;
use fixel_core::planar4::{Planar4, planar4};
use fixel_core::{Contact2, ContactModel, Frame, Verdict, Wrenches, closure};
use std::f64::consts::{PI, TAU};

pub use certify::{Certificate, certify, maximize};

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Brent's method on a bracket with f(a)·f(b) ≤ 0.
pub fn brent(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let mut fa = f(a);
    let mut fb = f(b);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    if fa.abs() < fb.abs() {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut fa, &mut fb);
    }
    let (mut c, mut fc) = (a, fa);
    let mut mflag = true;
    let mut d = 0.0;
    for _ in 0..200 {
        if fb == 0.0 || (b - a).abs() < tol {
            return b;
        }
        let mut s = if fa != fc && fb != fc {
            a * fb * fc / ((fa - fb) * (fa - fc))
                + b * fa * fc / ((fb - fa) * (fb - fc))
                + c * fa * fb / ((fc - fa) * (fc - fb))
        } else {
            b - fb * (b - a) / (fb - fa)
        };
        let q = (3.0 * a + b) / 4.0;
        let out = !((s > q.min(b)) && (s < q.max(b)));
        if out
            || (mflag && (s - b).abs() >= (b - c).abs() / 2.0)
            || (!mflag && (s - b).abs() >= (c - d).abs() / 2.0)
            || (mflag && (b - c).abs() < tol)
            || (!mflag && (c - d).abs() < tol)
        {
            s = 0.5 * (a + b);
            mflag = true;
        } else {
            mflag = false;
        }
        let fs = f(s);
        d = c;
        c = b;
        fc = fb;
        if fa * fs < 0.0 {
            b = s;
            fb = fs;
        } else {
            a = s;
            fa = fs;
        }
        if fa.abs() < fb.abs() {
            std::mem::swap(&mut a, &mut b);
            std::mem::swap(&mut fa, &mut fb);
        }
    }
    b
}

/// All roots of `f` on [lo, hi] found by scanning `n` samples for sign
/// changes (accepted where `keep(root)`), refined by Brent.
pub fn roots(
    f: impl Fn(f64) -> f64,
    lo: f64,
    hi: f64,
    n: usize,
    keep: impl Fn(f64) -> bool,
) -> Vec<f64> {
    let mut out = Vec::new();
    let mut a = lo;
    let mut fa = f(a);
    for m in 1..=n {
        let b = lo + (hi - lo) * m as f64 / n as f64;
        let fb = f(b);
        if fa == 0.0 {
            if keep(a) {
                out.push(a);
            }
        } else if fa * fb < 0.0 {
            let r = brent(&f, a, b, 1e-14 * (1.0 + b.abs()));
            if keep(r) {
                out.push(r);
            }
        }
        a = b;
        fa = fb;
    }
    out
}

/// Scan density of the root searches around the curve.
pub const SCAN: usize = 720;
/// An irrational offset of the scan grids, so that symmetric roots (0, π/2 …)
/// never fall on a sample.
const OFFSET: f64 = 0.001_234_567_89;
/// The offset of the scans for opposite points: different from [`OFFSET`]
/// (and from OFFSET + π), so that v = u + π never falls on a sample either.
const OFFSET_V: f64 = 0.000_577_215_66;

/// The opposite points of u: every v ∈ [0, 2π) with f(v) = −f(u).
pub fn opposite_points(bd: &Boundary, u: f64) -> Vec<f64> {
    let nu = bd.normal_raw(u);
    let g = |v: f64| cross(nu, bd.normal_raw(v));
    roots(g, OFFSET_V, OFFSET_V + TAU, SCAN, |v| {
        dot(nu, bd.normal_raw(v)) < 0.0
    })
    .into_iter()
    .map(crate::part::curve::wrap)
    .collect()
}

/// The opposite point of u nearest to the guess `near`, searched on
/// `near ± width` (the branch-tracking step).
pub fn opposite_near(bd: &Boundary, u: f64, near: f64, width: f64) -> Option<f64> {
    let nu = bd.normal_raw(u);
    let g = |v: f64| cross(nu, bd.normal_raw(v));
    roots(g, near - width, near + width, 24, |v| {
        dot(nu, bd.normal_raw(v)) < 0.0
    })
    .into_iter()
    .min_by(|a, b| (a - near).abs().total_cmp(&(b - near).abs()))
}

/// Γ(u, v) = f(u) × (B(v) − B(u)) with f the unit inward normal: the signed
/// distance of B(v) from the normal line at u.
pub fn gamma(bd: &Boundary, u: f64, v: f64) -> f64 {
    let (p, q) = (bd.point(u), bd.point(v));
    cross(bd.normal(u), [q[0] - p[0], q[1] - p[1]])
}

/// Circular distance.
pub fn cdist(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

/// Antipodal parameters: every u with Γ(u, v) = 0 for an opposite point v of
/// u, on every branch (sorted, in [0, 2π)).
pub fn antipodal_points(bd: &Boundary) -> Vec<f64> {
    let n = SCAN;
    let us: Vec<f64> = (0..=n)
        .map(|m| OFFSET + TAU * m as f64 / n as f64)
        .collect();
    let opp: Vec<Vec<f64>> = us.iter().map(|&u| opposite_points(bd, u)).collect();
    let scale = bd.size.max(1e-300);
    let mut out: Vec<f64> = Vec::new();
    for m in 0..n {
        let (ua, ub) = (us[m], us[m + 1]);
        for &va in &opp[m] {
            // The branch continues to the nearest opposite point of ub.
            let Some(&vb) = opp[m + 1]
                .iter()
                .min_by(|x, y| cdist(**x, va).total_cmp(&cdist(**y, va)))
            else {
                continue;
            };
            if cdist(va, vb) > 0.35 {
                continue;
            }
            let (ga, gb) = (gamma(bd, ua, va), gamma(bd, ub, vb));
            if ga.abs() < 1e-13 * scale && gb.abs() < 1e-13 * scale {
                continue; // Γ ≡ 0 here (a circular arc): no isolated antipodal point
            }
            if ga * gb < 0.0 {
                // Bisection in u, tracking v along the branch.
                let vb_un = va + (vb - va + PI).rem_euclid(TAU) - PI;
                let (mut lo, mut hi, mut glo) = (ua, ub, ga);
                let (mut vlo, mut vhi) = (va, vb_un);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    let guess = 0.5 * (vlo + vhi);
                    let w = (vhi - vlo).abs() * 2.0 + 1e-6;
                    let Some(vm) = opposite_near(bd, mid, guess, w) else {
                        break;
                    };
                    let gm = gamma(bd, mid, vm);
                    if gm == 0.0 {
                        lo = mid;
                        hi = mid;
                        break;
                    }
                    if gm * glo < 0.0 {
                        hi = mid;
                        vhi = vm;
                    } else {
                        lo = mid;
                        vlo = vm;
                        glo = gm;
                    }
                    if hi - lo < 1e-13 {
                        break;
                    }
                }
                let w = crate::part::curve::wrap(0.5 * (lo + hi));
                out.push(if TAU - w < 1e-9 { 0.0 } else { w });
            }
        }
    }
    out.sort_by(f64::total_cmp);
    let mut dedup: Vec<f64> = Vec::new();
    for u in out {
        if dedup.last().is_none_or(|l| cdist(*l, u) > 1e-7) {
            dedup.push(u);
        }
    }
    if dedup.len() > 1 && cdist(dedup[0], *dedup.last().unwrap_or(&0.0)) <= 1e-7 {
        dedup.pop();
    }
    dedup
}

/// Inflection points (zeros of the curvature), sorted in [0, 2π).
pub fn inflections(bd: &Boundary) -> Vec<f64> {
    if bd.curvature(0.0).is_none() {
        return Vec::new();
    }
    let k = |u: f64| bd.curvature(u).unwrap_or(1.0);
    roots(k, OFFSET, OFFSET + TAU, 2048, |_| true)
        .into_iter()
        .map(crate::part::curve::wrap)
        .collect()
}

/// One cell of the hk-space partition: `[h_lo, h_hi] × [k_lo, k_hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// u_h range.
    pub h: [f64; 2],
    /// u_k range.
    pub k: [f64; 2],
    /// Condition (9) holds: {h, k, o(h), o(k)} is form closed throughout.
    pub fc: bool,
}

/// The hk-space partition: breakpoints (antipodal parameters; on non-convex
/// curves also inflections and their opposite points) and its cells.
#[derive(Clone, Debug)]
pub struct HkSpace {
    /// The antipodal parameters.
    pub antipodal: Vec<f64>,
    /// All breakpoints of the grid (sorted in [0, 2π)).
    pub breaks: Vec<f64>,
    /// Every cell (both orders of h and k: the hk-space is the torus).
    pub cells: Vec<Cell>,
    /// The boundary is convex (one opposite point per u).
    pub convex: bool,
}

impl HkSpace {
    /// The FC cells only.
    pub fn fc_cells(&self) -> impl Iterator<Item = &Cell> {
        self.cells.iter().filter(|c| c.fc)
    }
}

/// Condition (9) at one (u_h, u_k): some choice of opposite points gives
/// Γ_h Γ_k < 0 (with f_h ∦ f_k). Returns the chosen opposite points.
pub fn condition9(bd: &Boundary, uh: f64, uk: f64) -> Option<(f64, f64)> {
    let (nh, nk) = (bd.normal(uh), bd.normal(uk));
    if cross(nh, nk).abs() < 1e-12 {
        return None;
    }
    let oh = opposite_points(bd, uh);
    let ok = opposite_points(bd, uk);
    let mut best: Option<(f64, f64, f64)> = None;
    for &vh in &oh {
        for &vk in &ok {
            let p = gamma(bd, uh, vh) * gamma(bd, uk, vk);
            if p < 0.0 && best.is_none_or(|b| p < b.2) {
                best = Some((vh, vk, p));
            }
        }
    }
    best.map(|b| (b.0, b.1))
}

/// Builds the hk-space partition and classifies its cells by condition (9)
/// at each cell's centre (Γ keeps its sign inside a cell, so one sample decides).
pub fn hk_cells(bd: &Boundary) -> HkSpace {
    let antipodal = antipodal_points(bd);
    let convex = bd.is_convex();
    let mut breaks = antipodal.clone();
    if !convex {
        for v in inflections(bd) {
            breaks.push(v);
            breaks.extend(opposite_points(bd, v));
        }
    }
    breaks.sort_by(f64::total_cmp);
    breaks.dedup_by(|a, b| cdist(*a, *b) < 1e-7);
    let n = breaks.len();
    let mut cells = Vec::new();
    if n >= 2 {
        let iv = |m: usize| -> [f64; 2] {
            let lo = breaks[m];
            let hi = if m + 1 < n {
                breaks[m + 1]
            } else {
                breaks[0] + TAU
            };
            [lo, hi]
        };
        for a in 0..n {
            for b in 0..n {
                let (h, k) = (iv(a), iv(b));
                let fc =
                    a != b && condition9(bd, 0.5 * (h[0] + h[1]), 0.5 * (k[0] + k[1])).is_some();
                cells.push(Cell { h, k, fc });
            }
        }
    }
    HkSpace {
        antipodal,
        breaks,
        cells,
        convex,
    }
}

/// A grasp of four contacts on the curve, at parameters (h, k, i, j).
pub fn contacts(bd: &Boundary, u: [f64; 4]) -> [Contact2<f64>; 4] {
    u.map(|x| Contact2 {
        p: bd.point(x),
        n: bd.normal(x),
    })
}

/// The O(1) test of fixel-core on the grasp at parameters u.
pub fn core_test(bd: &Boundary, u: [f64; 4]) -> Option<Planar4<f64>> {
    planar4(&contacts(bd, u)).ok()
}

/// The LP test of fixel-core (`closure` on the wrenches) on the grasp at u.
pub fn lp_form_closed(bd: &Boundary, u: [f64; 4]) -> bool {
    let cs = contacts(bd, u);
    Wrenches::<f64, 8>::from_planar(&cs, ContactModel::Frictionless, Frame::default())
        .ok()
        .and_then(|g| closure(&g).ok())
        .is_some_and(|c| c.verdict == Verdict::Form)
}

/// The result of the paper's construction from a start (u_h0, u_k0).
#[derive(Clone, Debug)]
pub struct Construction {
    /// u_h0, u_k0 (labelled so that 0 < θ_k − θ_h < π), u_i0, u_j0.
    pub start: [f64; 4],
    /// u_l: the opposite point of h (θ = θ_h + π).
    pub lower: f64,
    /// u_u: the opposite point of k (θ = θ_k + π), unwrapped along the arc from u_l.
    pub upper: f64,
    /// Critical points on the arc (u_l, u_u), in arc order.
    pub critical: Vec<f64>,
    /// The intersection p_hk of the lines of action of f_h and f_k.
    pub p_hk: [f64; 2],
    /// Direction of the arc from u_l to u_u in parameter order (+1 or −1).
    pub dir: f64,
    /// Step 4: the start grasp is form closed (core test and LP agree).
    pub fc: bool,
    /// The core test's margin on the start grasp.
    pub margin: f64,
    /// h and k were swapped to obtain 0 < θ_k − θ_h < π.
    pub swapped: bool,
}

/// Intersection of the lines p + s f and q + t g.
fn intersect(p: [f64; 2], f: [f64; 2], q: [f64; 2], g: [f64; 2]) -> Option<[f64; 2]> {
    let d = cross(f, g);
    if d.abs() < 1e-14 {
        return None;
    }
    let s = cross([q[0] - p[0], q[1] - p[1]], g) / d;
    Some([p[0] + s * f[0], p[1] + s * f[1]])
}

/// Limit points, critical points and p_hk for a given (u_h, u_k), along the
/// arc that starts at an opposite point of h near `near_l` (or the one chosen
/// by condition (9) when `None`).
pub struct Limits {
    /// u_l.
    pub lower: f64,
    /// u_u (unwrapped so that the arc runs from u_l in direction `dir`).
    pub upper: f64,
    /// +1 when the arc runs in increasing u.
    pub dir: f64,
    /// Critical points on the arc, in arc order.
    pub critical: Vec<f64>,
    /// p_hk.
    pub p_hk: [f64; 2],
}

/// Step 2 for one (u_h, u_k) given the chosen opposite points (vh, vk).
pub fn limits(bd: &Boundary, uh: f64, uk: f64, vh: f64, vk: f64) -> Option<Limits> {
    let (fh, fk) = (bd.normal(uh), bd.normal(uk));
    let p_hk = intersect(bd.point(uh), fh, bd.point(uk), fk)?;
    // The two arcs between vh and vk: take the one whose interior normals lie
    // in the cone opposite f_h, f_k (both β ≤ 0).
    let fwd = (vk - vh).rem_euclid(TAU);
    let in_cone = |u: f64| {
        let f = bd.normal(u);
        cross(f, fk) < 0.0 && cross(fh, f) < 0.0
    };
    let (dir, len) = if in_cone(vh + 0.5 * fwd) {
        (1.0, fwd)
    } else if in_cone(vh - 0.5 * (TAU - fwd)) {
        (-1.0, TAU - fwd)
    } else {
        return None;
    };
    let lower = vh;
    let upper = vh + dir * len;
    let c = |u: f64| {
        cross(
            bd.normal_raw(u),
            [bd.point(u)[0] - p_hk[0], bd.point(u)[1] - p_hk[1]],
        )
    };
    let (a, b) = if dir > 0.0 {
        (lower, upper)
    } else {
        (upper, lower)
    };
    let span = b - a;
    let n = ((span / TAU * 1024.0).ceil() as usize).max(64);
    let eps = span * 1e-9;
    let mut critical = roots(c, a + eps, b - eps, n, |_| true);
    if dir < 0.0 {
        critical.reverse();
    }
    Some(Limits {
        lower,
        upper,
        dir,
        critical,
        p_hk,
    })
}

/// Steps 1–4 of the paper from a start (u_h0, u_k0).
pub fn construct(bd: &Boundary, uh0: f64, uk0: f64) -> Result<Construction, String> {
    let (mut uh, mut uk) = (uh0, uk0);
    let mut swapped = false;
    let d = cross(bd.normal(uh), bd.normal(uk));
    if d.abs() < 1e-9 {
        return Err(format!(
            "the normals at u_h0 = {uh0} and u_k0 = {uk0} are parallel: pick another start"
        ));
    }
    if d < 0.0 {
        std::mem::swap(&mut uh, &mut uk);
        swapped = true;
    }
    if condition9(bd, uh, uk).is_none() {
        return Err(format!(
            "(u_h0, u_k0) = ({uh0}, {uk0}) is not in an FC cell (condition (9) fails)"
        ));
    }
    // On non-convex curves several opposite points qualify: take the pair
    // satisfying (9) whose arc between the limit points is longest.
    let mut lim: Option<Limits> = None;
    for vh in opposite_points(bd, uh) {
        for vk in opposite_points(bd, uk) {
            if !(gamma(bd, uh, vh) * gamma(bd, uk, vk) < 0.0) {
                continue;
            }
            if let Some(l) = limits(bd, uh, uk, vh, vk) {
                if lim
                    .as_ref()
                    .is_none_or(|b| (l.upper - l.lower).abs() > (b.upper - b.lower).abs())
                {
                    lim = Some(l);
                }
            }
        }
    }
    let lim = lim.ok_or_else(|| {
        "no arc between the limit points lies in the cone opposite f_h, f_k".to_string()
    })?;
    // Step 3: mid-points of consecutive entries of (u_l, u_c1, ..., u_u); take
    // the adjacent pair with the widest intervals (one critical point between).
    let mut seq = vec![lim.lower];
    seq.extend(lim.critical.iter().copied());
    seq.push(lim.upper);
    if seq.len() < 3 {
        return Err(
            "no critical point between the limit points (Lemma 2 expects an odd number)".into(),
        );
    }
    let mut best = (f64::NEG_INFINITY, 0);
    for a in 0..seq.len() - 2 {
        let w = (seq[a + 1] - seq[a])
            .abs()
            .min((seq[a + 2] - seq[a + 1]).abs());
        if w > best.0 {
            best = (w, a);
        }
    }
    let a = best.1;
    let ui = 0.5 * (seq[a] + seq[a + 1]);
    let uj = 0.5 * (seq[a + 1] + seq[a + 2]);
    let start = [uh, uk, ui, uj];
    // Step 4.
    let core = core_test(bd, start);
    let lp = lp_form_closed(bd, start);
    let fc = core.is_some_and(|r| r.form_closed) && lp;
    Ok(Construction {
        start,
        lower: lim.lower,
        upper: lim.upper,
        critical: lim.critical,
        p_hk: lim.p_hk,
        dir: lim.dir,
        fc,
        margin: core.map_or(0.0, |r| r.margin),
        swapped,
    })
}

/// The mid-point rule of step 3 on given numbers: (u_l + u_c)/2, (u_c + u_u)/2
/// for the first critical point (the paper's single-critical-point case).
pub fn midpoints(lower: f64, critical: f64, upper: f64) -> (f64, f64) {
    (0.5 * (lower + critical), 0.5 * (critical + upper))
}

/// Four regions `[lo, hi]` in the order h, k, i, j.
pub type Boxes = [[f64; 2]; 4];

/// Steps 5–6 with a fixed half-width: the boxes centred on the start grasp.
pub fn fixed_boxes(c: &Construction, half_width: f64) -> Boxes {
    c.start.map(|x| [x - half_width, x + half_width])
}

/// The paper's surface check of step 5 on a g × g grid of (u_h, u_k) in the
/// box: at every grid point the i-range lies strictly between u_l(·) and the
/// critical point u_c(·) that separates i from j, and the j-range strictly
/// between u_c(·) and u_u(·) (no critical or limit point inside either range).
/// A grid check, as in the paper: not a proof (see [`mod@certify`]).
pub fn paper_check(bd: &Boundary, c: &Construction, boxes: &Boxes, g: usize) -> bool {
    let g = g.max(2);
    for a in 0..g {
        for b in 0..g {
            let uh = boxes[0][0] + (boxes[0][1] - boxes[0][0]) * a as f64 / (g - 1) as f64;
            let uk = boxes[1][0] + (boxes[1][1] - boxes[1][0]) * b as f64 / (g - 1) as f64;
            let (vh0, vk0) = (
                crate::part::curve::wrap(c.lower),
                crate::part::curve::wrap(c.upper),
            );
            let (Some(vh), Some(vk)) = (
                opposite_near(bd, uh, vh0, 0.6),
                opposite_near(bd, uk, vk0, 0.6),
            ) else {
                return false;
            };
            let Some(l) = limits(bd, uh, uk, vh, vk) else {
                return false;
            };
            // Bring the i and j ranges to the unwrapping of this arc.
            let (lo, hi) = if l.dir > 0.0 {
                (l.lower, l.upper)
            } else {
                (l.upper, l.lower)
            };
            let shift = |r: [f64; 2]| -> [f64; 2] {
                let m = 0.5 * (r[0] + r[1]);
                let k = ((lo - m) / TAU).ceil();
                [r[0] + k * TAU, r[1] + k * TAU]
            };
            let (ri, rj) = (shift(boxes[2]), shift(boxes[3]));
            let inside = |r: [f64; 2]| r[0] > lo && r[1] < hi;
            if !inside(ri) || !inside(rj) {
                return false;
            }
            let crit_in = |r: [f64; 2]| l.critical.iter().any(|x| *x >= r[0] && *x <= r[1]);
            if crit_in(ri) || crit_in(rj) {
                return false;
            }
            // An odd number of critical points between the two ranges.
            let (p, q) = if ri[1] < rj[0] {
                (ri[1], rj[0])
            } else {
                (rj[1], ri[0])
            };
            let between = l.critical.iter().filter(|x| **x > p && **x < q).count();
            if between % 2 == 0 {
                return false;
            }
        }
    }
    true
}

/// Arc lengths of the four regions.
pub fn arc_lengths(bd: &Boundary, boxes: &Boxes) -> [f64; 4] {
    boxes.map(|r| bd.arc_length(r[0], r[1]))
}
