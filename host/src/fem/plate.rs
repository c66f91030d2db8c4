//! Kirchhoff plate bending on triangles: the Morley element (out-of-plane
//! deflection of a thin sheet under weld and clamp forces, ALGORITHMS.md §4.3).
//!
//! The Morley triangle is the simplest convergent Kirchhoff plate element:
//! w is quadratic on each triangle, its degrees of freedom are the deflection
//! at the three vertices and the normal slope ∂w/∂n at the three edge
//! midpoints. Curvatures are constant per element, so the element stiffness
//! is exact: `K_e = A Bᵀ D B` with `D = D₀ [[1, ν, 0], [ν, 1, 0], [0, 0, (1−ν)/2]]`,
//! `D₀ = E t³ / (12 (1 − ν²))`, acting on `κ = (w_xx, w_yy, 2 w_xy)`. It is
//! non-conforming (the slope is continuous only at midpoints) but passes the
//! patch test; deflections converge as O(h²) (checked in the tests against
//! Navier's series for a simply supported plate).
//!
//! Supports and jaws are point constraints w = 0 at mesh vertices; edges can
//! be clamped (w = 0 and ∂w/∂n = 0) or simply supported (w = 0). One sparse
//! Cholesky factorization (faer) serves any number of load cases
//! ([`PlateFactor::solve_many`]), which is what the support what-ifs of
//! [`crate::sheet`] build on.
//!
//! DOF numbering: vertex i has DOF i (its deflection); mesh edge k has DOF
//! `n_nodes + k` (the slope along the edge's global normal, which is the
//! left normal of the edge directed from its lower to its higher node index).

use crate::fem::mesh::Mesh;
use crate::fem::{Factor, FemError, Model};
use crate::geom::P2;
use std::collections::HashMap;

/// A plate model: mesh, edges and element data.
pub struct Plate {
    /// The mesh.
    pub mesh: Mesh,
    /// Mesh edges (lower node, higher node).
    pub edges: Vec<[usize; 2]>,
    /// Per triangle: its three edge indices (edge k opposite vertex k).
    pub tri_edges: Vec<[usize; 3]>,
    /// Flexural rigidity D₀ = E t³ / (12 (1 − ν²)).
    pub rigidity: f64,
    /// Poisson ratio ν.
    pub poisson_ratio: f64,
    /// Edges on the boundary (used by exactly one triangle).
    pub boundary_edge: Vec<bool>,
}

/// Solves `M x = e_k` for all k (6 × 6, partial pivoting): returns M⁻¹.
fn inverse6(m: [[f64; 6]; 6]) -> Option<[[f64; 6]; 6]> {
    let mut a = m;
    let mut inv = [[0.0; 6]; 6];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for c in 0..6 {
        let p = (c..6).max_by(|x, y| a[*x][c].abs().total_cmp(&a[*y][c].abs()))?;
        if a[p][c].abs() < 1e-14 {
            return None;
        }
        a.swap(c, p);
        inv.swap(c, p);
        let d = a[c][c];
        for j in 0..6 {
            a[c][j] /= d;
            inv[c][j] /= d;
        }
        for r in 0..6 {
            if r != c {
                let f = a[r][c];
                if f != 0.0 {
                    for j in 0..6 {
                        a[r][j] -= f * a[c][j];
                        inv[r][j] -= f * inv[c][j];
                    }
                }
            }
        }
    }
    Some(inv)
}

/// The element's local data: basis coefficients (columns of M⁻¹ in scaled
/// local coordinates), the centroid and scale, the area.
struct Local {
    coef: [[f64; 6]; 6],
    o: P2,
    h: f64,
    area: f64,
}

impl Plate {
    /// Builds the plate on a mesh (triangles counter-clockwise) with
    /// Young's modulus `e`, Poisson ratio `nu`, thickness `t`.
    pub fn new(mesh: &Mesh, e: f64, nu: f64, t: f64) -> Plate {
        let mut map: HashMap<[usize; 2], usize> = HashMap::new();
        let mut edges = Vec::new();
        let mut count = Vec::new();
        let mut tri_edges = Vec::with_capacity(mesh.tris.len());
        for tri in &mesh.tris {
            let mut te = [0usize; 3];
            for (k, slot) in te.iter_mut().enumerate() {
                let (a, b) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                let key = [a.min(b), a.max(b)];
                let id = *map.entry(key).or_insert_with(|| {
                    edges.push(key);
                    count.push(0u8);
                    edges.len() - 1
                });
                count[id] += 1;
                *slot = id;
            }
            tri_edges.push(te);
        }
        Plate {
            mesh: mesh.clone(),
            edges,
            tri_edges,
            rigidity: e * t * t * t / (12.0 * (1.0 - nu * nu)),
            poisson_ratio: nu,
            boundary_edge: count.iter().map(|c| *c == 1).collect(),
        }
    }

    /// Number of DOFs: nodes + edges.
    pub fn ndof(&self) -> usize {
        self.mesh.nodes.len() + self.edges.len()
    }

    /// Global normal of edge k (unit): left normal of lower → higher node.
    fn edge_normal(&self, k: usize) -> P2 {
        let [a, b] = self.edges[k];
        let (pa, pb) = (self.mesh.nodes[a], self.mesh.nodes[b]);
        let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
        let l = dx.hypot(dy);
        [-dy / l, dx / l]
    }

    fn local(&self, t: usize) -> Option<Local> {
        let tri = self.mesh.tris[t];
        let p = tri.map(|i| self.mesh.nodes[i]);
        let o = [
            (p[0][0] + p[1][0] + p[2][0]) / 3.0,
            (p[0][1] + p[1][1] + p[2][1]) / 3.0,
        ];
        let h = (0..3)
            .map(|k| (p[k][0] - o[0]).hypot(p[k][1] - o[1]))
            .fold(0.0, f64::max);
        let q = p.map(|x| [(x[0] - o[0]) / h, (x[1] - o[1]) / h]);
        let area = 0.5
            * ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]));
        let mut m = [[0.0; 6]; 6];
        for k in 0..3 {
            let [x, y] = q[k];
            m[k] = [1.0, x, y, x * x, x * y, y * y];
        }
        for k in 0..3 {
            let (a, b) = (q[(k + 1) % 3], q[(k + 2) % 3]);
            let [x, y] = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
            let n = self.edge_normal(self.tri_edges[t][k]);
            // ∂w/∂n in physical units = (1/h) ∇_q w · n.
            m[3 + k] = [
                0.0,
                n[0] / h,
                n[1] / h,
                2.0 * x * n[0] / h,
                (y * n[0] + x * n[1]) / h,
                2.0 * y * n[1] / h,
            ];
        }
        Some(Local {
            coef: inverse6(m)?,
            o,
            h,
            area,
        })
    }

    /// Global DOFs of triangle t: 3 vertex deflections, 3 edge slopes.
    pub fn tri_dofs(&self, t: usize) -> [usize; 6] {
        let n = self.mesh.nodes.len();
        let tri = self.mesh.tris[t];
        let te = self.tri_edges[t];
        [tri[0], tri[1], tri[2], n + te[0], n + te[1], n + te[2]]
    }

    /// Element stiffness of triangle t.
    pub fn element_stiffness(&self, t: usize) -> Result<[[f64; 6]; 6], FemError> {
        let l = self.local(t).ok_or(FemError::DegenerateTriangle(t))?;
        // κ = (w_xx, w_yy, 2 w_xy) of basis j: coefficients c3, c4, c5 of
        // column j in q = (x − o)/h, so w_xx = 2 c3 / h² etc.
        let h2 = l.h * l.h;
        let b: [[f64; 6]; 3] = [3, 5, 4].map(|q| std::array::from_fn(|j| 2.0 * l.coef[q][j] / h2));
        let d0 = self.rigidity;
        let nu = self.poisson_ratio;
        let d = [
            [d0, d0 * nu, 0.0],
            [d0 * nu, d0, 0.0],
            [0.0, 0.0, d0 * (1.0 - nu) / 2.0],
        ];
        let mut k = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                let mut s = 0.0;
                for r in 0..3 {
                    for c in 0..3 {
                        s += b[r][i] * d[r][c] * b[c][j];
                    }
                }
                k[i][j] = l.area * s;
            }
        }
        let _ = l.o;
        Ok(k)
    }

    /// Consistent nodal load of a uniform pressure q (exact: 3-point midpoint rule).
    pub fn uniform_load(&self, q: f64) -> Result<Vec<f64>, FemError> {
        let mut f = vec![0.0; self.ndof()];
        for t in 0..self.mesh.tris.len() {
            let l = self.local(t).ok_or(FemError::DegenerateTriangle(t))?;
            let tri = self.mesh.tris[t];
            let p = tri.map(|i| self.mesh.nodes[i]);
            let dofs = self.tri_dofs(t);
            for k in 0..3 {
                let (a, b) = (p[(k + 1) % 3], p[(k + 2) % 3]);
                let x = ((a[0] + b[0]) / 2.0 - l.o[0]) / l.h;
                let y = ((a[1] + b[1]) / 2.0 - l.o[1]) / l.h;
                let mono = [1.0, x, y, x * x, x * y, y * y];
                for j in 0..6 {
                    let nj: f64 = (0..6).map(|r| mono[r] * l.coef[r][j]).sum();
                    f[dofs[j]] += q * l.area / 3.0 * nj;
                }
            }
        }
        Ok(f)
    }

    /// The DOFs of a simply supported boundary (w = 0 at boundary vertices).
    pub fn boundary_nodes(&self) -> Vec<usize> {
        let mut on = vec![false; self.mesh.nodes.len()];
        for (k, e) in self.edges.iter().enumerate() {
            if self.boundary_edge[k] {
                on[e[0]] = true;
                on[e[1]] = true;
            }
        }
        (0..on.len()).filter(|i| on[*i]).collect()
    }

    /// The slope DOFs of the boundary edges (for clamping).
    pub fn boundary_slope_dofs(&self) -> Vec<usize> {
        let n = self.mesh.nodes.len();
        (0..self.edges.len())
            .filter(|k| self.boundary_edge[*k])
            .map(|k| n + k)
            .collect()
    }

    /// Assembles K with the DOFs in `fixed` removed and factors it (the shared
    /// sparse assembly and Cholesky of [`crate::fem::Factor`]).
    pub fn factor(&self, fixed: &[usize]) -> Result<PlateFactor, FemError> {
        let elements =
            (0..self.mesh.tris.len()).map(|t| Ok((self.tri_dofs(t), self.element_stiffness(t)?)));
        Factor::assemble(self.ndof(), fixed, elements, &[]).map_err(|e| match e {
            FemError::NotPositive { detail, .. } => FemError::NotPositive {
                model: Model::Plate,
                detail,
            },
            FemError::Assembly(m) => FemError::Assembly(format!("plate {m}")),
            e => e,
        })
    }
}

/// A factored constrained plate stiffness: `solve` and `solve_many` take and
/// return full-length vectors (constrained DOFs give 0).
pub type PlateFactor = Factor;

/// Navier's series for the centre deflection of a simply supported a × b
/// plate under uniform pressure q (terms m, n odd up to `terms`).
pub fn navier_uniform_centre(a: f64, b: f64, q: f64, d: f64, terms: usize) -> f64 {
    let pi = std::f64::consts::PI;
    let mut s = 0.0;
    let mut m = 1;
    while m <= terms {
        let mut n = 1;
        while n <= terms {
            let (mf, nf) = (m as f64, n as f64);
            let sign = (mf * pi / 2.0).sin() * (nf * pi / 2.0).sin();
            let den = mf * nf * (mf * mf / (a * a) + nf * nf / (b * b)).powi(2);
            s += sign / den;
            n += 2;
        }
        m += 2;
    }
    16.0 * q / (pi.powi(6) * d) * s
}

/// Navier's series for the deflection at (x, y) of a simply supported a × b
/// plate under a point load P at (ξ, η).
pub fn navier_point(a: f64, b: f64, p: f64, d: f64, at: P2, load: P2, terms: usize) -> f64 {
    let pi = std::f64::consts::PI;
    let mut s = 0.0;
    for m in 1..=terms {
        for n in 1..=terms {
            let (mf, nf) = (m as f64, n as f64);
            let num = (mf * pi * load[0] / a).sin()
                * (nf * pi * load[1] / b).sin()
                * (mf * pi * at[0] / a).sin()
                * (nf * pi * at[1] / b).sin();
            s += num / (mf * mf / (a * a) + nf * nf / (b * b)).powi(2);
        }
    }
    4.0 * p / (pi.powi(4) * d * a * b) * s
}
