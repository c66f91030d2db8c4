//! Convex polytopes {x ∈ R^k : a_i·x ≤ b_i} in k ≤ 6 dimensions: vertex
//! enumeration, facets, volume, 2-D polygons and their area.
//!
//! * **Vertices** by brute-force basis enumeration: every k-subset of the
//!   constraints whose hyperplanes meet in one point (solved by
//!   [`fixel_core::linalg::solve`]) that satisfies all constraints, merged
//!   when equal to a relative tolerance. C(m, k) systems of size k: fine
//!   for the m ≤ ~30 constraints of a fixture (a cap refuses more than
//!   [`MAX_BASES`]). Degenerate (non-simple) vertices are handled: a
//!   vertex records every constraint tight at it.
//! * **Boundedness**: the polytope is bounded iff the normals a_i positively
//!   span R^k, i.e. the raw "wrenches" a_i are form closed — tested with
//!   [`fixel_core::closure()`].
//! * **Volume** by the pyramid (cone) decomposition from an interior point,
//!   recursively over faces: vol_k(F) = Σ_facets f of F dist(c_F, aff f) ·
//!   vol_{k−1}(f) / k, with c_F the vertex centroid of F, down to edges
//!   (length) — exact for any convex polytope, independent of simplicity.
//! * **Polygons** (k = 2): vertices sorted counter-clockwise, area by the
//!   shoelace formula, each edge labelled by the constraint that bounds it.

use fixel_core::combination::next_combination;
use fixel_core::linalg::{MAX_SQ, solve};
use fixel_core::{Wrenches, closure};

/// Largest number of k-subsets vertex enumeration will try.
pub const MAX_BASES: u64 = 5_000_000;

/// Why a polytope could not be computed.
#[derive(Clone, Debug, PartialEq)]
pub enum PolyError {
    /// Dimension outside 1..=6 or inconsistent row lengths.
    Dimension(usize),
    /// The constraints do not bound a polytope (a direction escapes to infinity).
    Unbounded,
    /// No point satisfies all constraints with a nonempty vertex set.
    Empty,
    /// More than [`MAX_BASES`] subsets would be enumerated.
    TooLarge(u64),
}

impl std::fmt::Display for PolyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PolyError::Dimension(k) => write!(f, "polytope dimension {k} is outside 1..=6"),
            PolyError::Unbounded => write!(f, "the set is unbounded"),
            PolyError::Empty => write!(f, "the set has no vertex (empty)"),
            PolyError::TooLarge(n) => write!(
                f,
                "vertex enumeration would solve {n} systems (limit {MAX_BASES})"
            ),
        }
    }
}

/// A facet: the constraint whose hyperplane carries it and its vertex indices.
#[derive(Clone, Debug, PartialEq)]
pub struct Facet {
    /// Index of the constraint (row of a, b).
    pub constraint: usize,
    /// Indices into [`Polytope::vertices`].
    pub vertices: Vec<usize>,
}

/// A bounded convex polytope with its vertex–constraint incidences.
#[derive(Clone, Debug, PartialEq)]
pub struct Polytope {
    /// Dimension k.
    pub dim: usize,
    /// The vertices (k coordinates each).
    pub vertices: Vec<Vec<f64>>,
    /// For each vertex, the constraints tight at it (sorted).
    pub tight: Vec<Vec<usize>>,
    /// The facets (one per distinct supporting hyperplane of dimension k − 1).
    pub facets: Vec<Facet>,
}

fn binom(n: usize, k: usize) -> u64 {
    let mut r: u64 = 1;
    for i in 0..k as u64 {
        r = r.saturating_mul(n as u64 - i) / (i + 1);
    }
    r
}

fn dotv(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// True when the rows `a` (each of length k) positively span R^k.
pub fn positively_spanning(a: &[Vec<f64>], k: usize) -> bool {
    if a.is_empty() {
        return false;
    }
    let refs: Vec<&[f64]> = a.iter().map(|r| &r[..k]).collect();
    let Ok(g) = Wrenches::<f64, 128>::from_raw(&refs) else {
        // Beyond the capacity: fall back on bounded enumeration failing later.
        return true;
    };
    closure(&g).is_ok_and(|c| c.is_form_closed())
}

impl Polytope {
    /// The polytope {x : a_i·x ≤ b_i} (rows of `a` of length `k`).
    pub fn from_halfspaces(a: &[Vec<f64>], b: &[f64], k: usize) -> Result<Polytope, PolyError> {
        if !(1..=6).contains(&k) || a.iter().any(|r| r.len() != k) || a.len() != b.len() {
            return Err(PolyError::Dimension(k));
        }
        // Drop zero rows (0 ≤ b: either always true or infeasible).
        let norms: Vec<f64> = a.iter().map(|r| dotv(r, r).sqrt()).collect();
        let amax = norms.iter().fold(0.0f64, |m, x| m.max(*x));
        for (i, nrm) in norms.iter().enumerate() {
            if *nrm <= 1e-14 * amax && b[i] < 0.0 {
                return Err(PolyError::Empty);
            }
        }
        let rows: Vec<usize> = (0..a.len()).filter(|&i| norms[i] > 1e-14 * amax).collect();
        if rows.len() < k + 1
            || !positively_spanning(&rows.iter().map(|&i| a[i].clone()).collect::<Vec<_>>(), k)
        {
            return Err(PolyError::Unbounded);
        }
        let bases = binom(rows.len(), k);
        if bases > MAX_BASES {
            return Err(PolyError::TooLarge(bases));
        }
        let bscale = b
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        let mut verts: Vec<Vec<f64>> = Vec::new();
        let mut comb: Vec<usize> = (0..k).collect();
        loop {
            let mut sq = [[0.0; MAX_SQ]; MAX_SQ];
            let mut rhs = [0.0; MAX_SQ];
            for (r, &ci) in comb.iter().enumerate() {
                let row = rows[ci];
                // Normalize rows: the pivot tolerance is then relative to unit normals.
                for c in 0..k {
                    sq[r][c] = a[row][c] / norms[row];
                }
                rhs[r] = b[row] / norms[row];
            }
            if let Some((x, _)) = solve(k, sq, rhs, 1e-10) {
                let x = x[..k].to_vec();
                let xn = dotv(&x, &x).sqrt();
                let feasible = rows.iter().all(|&i| {
                    dotv(&a[i], &x) - b[i] <= 1e-9 * (b[i].abs() + norms[i] * xn + bscale * 1e-3)
                });
                if feasible {
                    let tol = 1e-8 * (1.0 + xn);
                    let dup = verts
                        .iter()
                        .any(|v| v.iter().zip(&x).all(|(p, q)| (p - q).abs() <= tol));
                    if !dup {
                        verts.push(x);
                    }
                }
            }
            if !next_combination(&mut comb, rows.len()) {
                break;
            }
        }
        if verts.is_empty() {
            return Err(PolyError::Empty);
        }
        let tight: Vec<Vec<usize>> = verts
            .iter()
            .map(|x| {
                let xn = dotv(x, x).sqrt();
                rows.iter()
                    .copied()
                    .filter(|&i| {
                        (dotv(&a[i], x) - b[i]).abs()
                            <= 1e-8 * (b[i].abs() + norms[i] * xn + bscale * 1e-3)
                    })
                    .collect()
            })
            .collect();
        let mut p = Polytope {
            dim: k,
            vertices: verts,
            tight,
            facets: Vec::new(),
        };
        let all: Vec<usize> = (0..p.vertices.len()).collect();
        let mut seen: Vec<Vec<usize>> = Vec::new();
        for &j in &rows {
            let sub: Vec<usize> = all
                .iter()
                .copied()
                .filter(|&v| p.tight[v].contains(&j))
                .collect();
            if sub.len() >= k && p.affine_dim(&sub) == k - 1 && !seen.contains(&sub) {
                seen.push(sub.clone());
                p.facets.push(Facet {
                    constraint: j,
                    vertices: sub,
                });
            }
        }
        Ok(p)
    }

    /// Affine dimension of the vertex subset `idx`, and an orthonormal basis
    /// of its direction space.
    fn affine_basis(&self, idx: &[usize]) -> Vec<Vec<f64>> {
        let mut basis: Vec<Vec<f64>> = Vec::new();
        let Some(&first) = idx.first() else {
            return basis;
        };
        let v0 = &self.vertices[first];
        let diam = idx
            .iter()
            .map(|&i| {
                let d: Vec<f64> = self.vertices[i]
                    .iter()
                    .zip(v0)
                    .map(|(a, b)| a - b)
                    .collect();
                dotv(&d, &d).sqrt()
            })
            .fold(0.0f64, f64::max);
        for &i in idx.iter().skip(1) {
            let mut d: Vec<f64> = self.vertices[i]
                .iter()
                .zip(v0)
                .map(|(a, b)| a - b)
                .collect();
            for _ in 0..2 {
                for q in &basis {
                    let s = dotv(&d, q);
                    d.iter_mut().zip(q).for_each(|(x, y)| *x -= s * y);
                }
            }
            let l = dotv(&d, &d).sqrt();
            if l > 1e-9 * diam.max(f64::MIN_POSITIVE) {
                basis.push(d.iter().map(|x| x / l).collect());
            }
        }
        basis
    }

    fn affine_dim(&self, idx: &[usize]) -> usize {
        self.affine_basis(idx).len()
    }

    /// The k-dimensional volume.
    pub fn volume(&self) -> f64 {
        let all: Vec<usize> = (0..self.vertices.len()).collect();
        self.face_volume(&all, self.dim)
    }

    fn face_volume(&self, idx: &[usize], k: usize) -> f64 {
        if k == 0 {
            return 1.0;
        }
        if k == 1 {
            // The two extreme points of a segment: the farthest pair.
            let mut best = 0.0f64;
            for &i in idx {
                for &j in idx {
                    let d: Vec<f64> = self.vertices[i]
                        .iter()
                        .zip(&self.vertices[j])
                        .map(|(a, b)| a - b)
                        .collect();
                    best = best.max(dotv(&d, &d).sqrt());
                }
            }
            return best;
        }
        let c: Vec<f64> = (0..self.dim)
            .map(|t| idx.iter().map(|&i| self.vertices[i][t]).sum::<f64>() / idx.len() as f64)
            .collect();
        let mut constraints: Vec<usize> = idx
            .iter()
            .flat_map(|&i| self.tight[i].iter().copied())
            .collect();
        constraints.sort_unstable();
        constraints.dedup();
        let mut seen: Vec<Vec<usize>> = Vec::new();
        let mut vol = 0.0;
        for j in constraints {
            let sub: Vec<usize> = idx
                .iter()
                .copied()
                .filter(|&v| self.tight[v].contains(&j))
                .collect();
            if sub.len() == idx.len() || sub.len() < k || seen.contains(&sub) {
                continue;
            }
            let basis = self.affine_basis(&sub);
            if basis.len() != k - 1 {
                continue;
            }
            seen.push(sub.clone());
            let mut d: Vec<f64> = c
                .iter()
                .zip(&self.vertices[sub[0]])
                .map(|(a, b)| a - b)
                .collect();
            for q in &basis {
                let s = dotv(&d, q);
                d.iter_mut().zip(q).for_each(|(x, y)| *x -= s * y);
            }
            let h = dotv(&d, &d).sqrt();
            vol += h * self.face_volume(&sub, k - 1) / k as f64;
        }
        vol
    }

    /// For k = 2: the vertex indices in counter-clockwise order.
    pub fn ccw_order(&self) -> Vec<usize> {
        let n = self.vertices.len() as f64;
        let cx = self.vertices.iter().map(|v| v[0]).sum::<f64>() / n;
        let cy = self.vertices.iter().map(|v| v[1]).sum::<f64>() / n;
        let mut idx: Vec<usize> = (0..self.vertices.len()).collect();
        idx.sort_by(|&i, &j| {
            let ai = (self.vertices[i][1] - cy).atan2(self.vertices[i][0] - cx);
            let aj = (self.vertices[j][1] - cy).atan2(self.vertices[j][0] - cx);
            ai.total_cmp(&aj)
        });
        idx
    }

    /// For k = 2: the polygon's edges in counter-clockwise order, each as
    /// (from vertex, to vertex, the constraints tight on both).
    pub fn edges(&self) -> Vec<(usize, usize, Vec<usize>)> {
        let o = self.ccw_order();
        (0..o.len())
            .map(|t| {
                let (i, j) = (o[t], o[(t + 1) % o.len()]);
                let common: Vec<usize> = self.tight[i]
                    .iter()
                    .copied()
                    .filter(|c| self.tight[j].contains(c))
                    .collect();
                (i, j, common)
            })
            .collect()
    }
}

/// Area of a simple polygon by the shoelace formula (either orientation).
pub fn shoelace(pts: &[[f64; 2]]) -> f64 {
    let n = pts.len();
    let mut s = 0.0;
    for i in 0..n {
        let (p, q) = (pts[i], pts[(i + 1) % n]);
        s += p[0] * q[1] - q[0] * p[1];
    }
    (0.5 * s).abs()
}

/// Clips a convex polygon by the half-plane a·x ≤ b (Sutherland–Hodgman).
pub fn clip(poly: &[[f64; 2]], a: [f64; 2], b: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    let n = poly.len();
    let f = |p: [f64; 2]| a[0] * p[0] + a[1] * p[1] - b;
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (fp, fq) = (f(p), f(q));
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
            let t = fp / (fp - fq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}
