//! Maximal independent regions on polygon edges: the torque-box LP of
//! ALGORITHMS.md §7.6, solved with fixel-core's LP.
//!
//! On an edge (CCW outline, inward normal n = rot90(t)) the contact force is
//! constant and the torque about any point is affine in the arc-length
//! coordinate s with slope t × n = 1: τ(s) = τ(0) + s. Γ_i and Γ_j are linear
//! in the torques with coefficients β ≤ 0 on τ_h, τ_k and −1 on τ_ρ, so over a
//! box of contact positions
//!
//! * min Γ_i is at the upper ends of h, k, i, and
//! * max Γ_j is at the lower ends of h, k, j.
//!
//! With lo_ν = x_ν, hi_ν = L_ν − y_ν (x, y ≥ 0), the conditions
//! Γ_i ≥ ε and Γ_j ≤ −ε on the whole box, plus widths ≥ w, are six linear
//! rows; the LP maximizes w (the smallest region), then, with w fixed, the
//! total width. Solved for both sign assignments (Γ_i > 0 > Γ_j and the
//! reverse). The answer is exact, hence certified.

use crate::geom::{Edge, Polygon};
use fixel_core::lp::{Columns, MAX_ROWS, Outcome, minimize};
use fixel_core::planar4::planar4_forces;

/// Regions on four edges.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeRegions {
    /// Edge indices (into [`Polygon::edges`]) in the order h, k, i, j.
    pub edges: [usize; 4],
    /// Per edge, the arc-length interval [lo, hi] from the edge's start vertex.
    pub s: [[f64; 2]; 4],
    /// Per edge, the end points of the region.
    pub points: [[[f64; 2]; 2]; 4],
    /// The smallest width (the LP optimum w*).
    pub min_width: f64,
    /// Sum of the widths.
    pub total_width: f64,
}

struct Dense {
    rows: usize,
    a: Vec<[f64; MAX_ROWS]>,
    c: Vec<f64>,
}

impl Columns<f64> for Dense {
    fn rows(&self) -> usize {
        self.rows
    }
    fn cols(&self) -> usize {
        self.a.len()
    }
    fn column(&self, j: usize, out: &mut [f64; MAX_ROWS]) {
        if let Some(c) = self.a.get(j) {
            *out = *c;
        }
    }
    fn cost(&self, j: usize) -> f64 {
        self.c.get(j).copied().unwrap_or(0.0)
    }
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Torque about the origin at s on edge e.
fn tau0(e: &Edge) -> f64 {
    cross(e.a, e.n)
}

/// Solves the torque-box LP for edges in the order (h, k, i, j) where Γ_i > 0 > Γ_j
/// is wanted. `eps` is the strictness margin (a length).
fn solve_order(es: [&Edge; 4], eps: f64) -> Option<([[f64; 2]; 4], f64)> {
    let [eh, ek, ei, ej] = es;
    let d = cross(eh.n, ek.n);
    if !(d > 0.0) {
        return None;
    }
    let beta = |e: &Edge| [cross(e.n, ek.n) / d, cross(eh.n, e.n) / d];
    let (bi, bj) = (beta(ei), beta(ej));
    if bi.iter().chain(bj.iter()).any(|b| *b > 1e-12) {
        return None;
    }
    let lens = [eh.len, ek.len, ei.len, ej.len];
    let t0 = [tau0(eh), tau0(ek), tau0(ei), tau0(ej)];
    // Γ at all-upper ends (for i) and all-lower ends (for j).
    let ci = bi[0] * (t0[0] + lens[0]) + bi[1] * (t0[1] + lens[1]) - (t0[2] + lens[2]);
    let cj = bj[0] * t0[0] + bj[1] * t0[1] - t0[3];
    // Columns: x0..x3 (0..4), y0..y3 (4..8), w (8), width slacks (9..13), s_i (13), s_j (14).
    let rows = 6;
    let mut a = vec![[0.0; MAX_ROWS]; 15];
    for nu in 0..4 {
        a[nu][nu] = 1.0;
        a[4 + nu][nu] = 1.0;
        a[8][nu] = 1.0;
        a[9 + nu][nu] = 1.0;
    }
    // Row 4: −β_{i,hk} y_h − β_{i,kh} y_k + y_i − s_i = ε − c_i.
    a[4][4] = -bi[0];
    a[5][4] = -bi[1];
    a[6][4] = 1.0;
    a[13][4] = -1.0;
    // Row 5: −β_{j,hk} x_h − β_{j,kh} x_k + x_j − s_j = ε + c_j.
    a[0][5] = -bj[0];
    a[1][5] = -bj[1];
    a[3][5] = 1.0;
    a[14][5] = -1.0;
    let mut b = [lens[0], lens[1], lens[2], lens[3], eps - ci, eps + cj];
    let mut cost = vec![0.0; 15];
    cost[8] = -1.0;
    let lp = Dense {
        rows,
        a: a.clone(),
        c: cost,
    };
    let w = match minimize(&lp, &b).ok()? {
        Outcome::Optimal { basis, .. } => basis.value(8),
        _ => return None,
    };
    if !(w > 0.0) {
        return None;
    }
    // Phase 2: w fixed (slightly below w* for feasibility), maximize Σ widths = min Σ (x + y).
    let wf = w * (1.0 - 1e-9);
    for rhs in b.iter_mut().take(4) {
        *rhs -= wf;
    }
    let mut a2 = a;
    for row in 0..4 {
        a2[8][row] = 0.0;
    }
    let mut cost2 = vec![0.0; 15];
    for c in cost2.iter_mut().take(8) {
        *c = 1.0;
    }
    let lp2 = Dense {
        rows,
        a: a2,
        c: cost2,
    };
    let (x, y) = match minimize(&lp2, &b).ok()? {
        Outcome::Optimal { basis, .. } => (
            [0, 1, 2, 3].map(|k| basis.value(k)),
            [4, 5, 6, 7].map(|k| basis.value(k)),
        ),
        _ => return None,
    };
    let s: [[f64; 2]; 4] = std::array::from_fn(|k| [x[k], lens[k] - y[k]]);
    Some((s, w))
}

/// Checks a box of edge positions exactly, for edges in the order h, k, i, j:
/// Γ is affine in the torques and the normals are constant, so the box is
/// form closed iff fixel-core's test says form closed at all 16 corners with
/// one sign pattern of (Γ_i, Γ_j). Used to re-verify the LP's answer.
pub fn box_form_closed(es: [&Edge; 4], s: &[[f64; 2]; 4]) -> bool {
    let f = es.map(|e| e.n);
    let mut sign = 0.0;
    for m in 0..16usize {
        let tau: [f64; 4] = std::array::from_fn(|k| tau0(es[k]) + s[k][(m >> k) & 1]);
        let Ok(r) = planar4_forces(f, tau) else {
            return false;
        };
        if !r.form_closed {
            return false;
        }
        // The gamma of contact 2 (edge i), whichever row the labelling put it in.
        let gi = if r.labels.i == 2 {
            r.gamma[0]
        } else {
            r.gamma[1]
        };
        if sign == 0.0 {
            sign = gi.signum();
        } else if gi.signum() != sign {
            return false;
        }
    }
    true
}

/// Maximal regions on the given four edges (any order: the labelling comes
/// from the normals), or `None` when no box of these edges is form closed.
pub fn edge_regions(poly: &Polygon, edges: [usize; 4]) -> Option<EdgeRegions> {
    let all = poly.edges();
    let es: [&Edge; 4] = [
        all.get(edges[0])?,
        all.get(edges[1])?,
        all.get(edges[2])?,
        all.get(edges[3])?,
    ];
    // Labelling from the core test on the edge mid-points.
    let f = es.map(|e| e.n);
    let tau = es.map(|e| tau0(e) + 0.5 * e.len);
    let r = planar4_forces(f, tau).ok()?;
    if !r.spanning {
        return None;
    }
    let l = r.labels;
    let scale = poly
        .outer
        .iter()
        .map(|p| p[0].hypot(p[1]))
        .fold(1.0, f64::max);
    let eps = 1e-9 * scale;
    let mut best: Option<EdgeRegions> = None;
    for (i, j) in [(l.i, l.j), (l.j, l.i)] {
        let order = [l.h, l.k, i, j];
        let oe = order.map(|k| es[k]);
        if let Some((s, w)) = solve_order(oe, eps) {
            if !box_form_closed(oe, &s) {
                continue;
            }
            let points = std::array::from_fn(|k| {
                let e = oe[k];
                let t = [(e.b[0] - e.a[0]) / e.len, (e.b[1] - e.a[1]) / e.len];
                [
                    [e.a[0] + s[k][0] * t[0], e.a[1] + s[k][0] * t[1]],
                    [e.a[0] + s[k][1] * t[0], e.a[1] + s[k][1] * t[1]],
                ]
            });
            let cand = EdgeRegions {
                edges: order.map(|k| edges[k]),
                s,
                points,
                min_width: w,
                total_width: s.iter().map(|r| r[1] - r[0]).sum(),
            };
            if best.as_ref().is_none_or(|b| cand.min_width > b.min_width) {
                best = Some(cand);
            }
        }
    }
    best
}

/// The best four edges (largest smallest region) over all 4-subsets of edges
/// (at most `limit` edges are considered, the longest ones).
pub fn best_edges(poly: &Polygon, limit: usize) -> Option<EdgeRegions> {
    let all = poly.edges();
    let mut idx: Vec<usize> = (0..all.len()).collect();
    idx.sort_by(|a, b| all[*b].len.total_cmp(&all[*a].len));
    idx.truncate(limit);
    idx.sort();
    let n = idx.len();
    let mut best: Option<EdgeRegions> = None;
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                for d in c + 1..n {
                    if let Some(r) = edge_regions(poly, [idx[a], idx[b], idx[c], idx[d]]) {
                        if best.as_ref().is_none_or(|x| r.min_width > x.min_width) {
                            best = Some(r);
                        }
                    }
                }
            }
        }
    }
    best
}
