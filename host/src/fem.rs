//! Linear plane-stress FEM with constant-strain triangles (CST).
//!
//! The stiffness K (2N × 2N, DOF 2i = x of node i, 2i+1 = y) is singular with
//! the three rigid modes of the plane. [`Fem::factor`] grounds three DOFs (x, y
//! of one node and one DOF of a far node), assembles the reduced matrix K_ff as
//! a sparse matrix and factors it once by sparse Cholesky (faer, AMD ordering);
//! every later load case is a forward/back substitution against that factor.
//! For self-equilibrated loads (zero net force and moment) the resulting
//! displacement differs from K⁺f only by a rigid motion, so strains, stresses,
//! energies and compliances bᵀK⁺b are independent of the grounding.

use crate::error::CliError;
use crate::mesh::{Mesh, P2, cross3};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMat, Triplet};
use faer::{MatMut, Side};

pub use crate::mesh::Material;

/// Element data of one CST: strain-displacement matrix B (3 × 6) and area.
#[derive(Debug, Clone, Copy)]
pub struct Element {
    /// Node indices (counter-clockwise).
    pub nodes: [usize; 3],
    /// Area.
    pub area: f64,
    /// B, row-major 3 × 6: ε = (εxx, εyy, γxy) = B u_e.
    pub b: [[f64; 6]; 3],
}

/// The CST model of a mesh.
#[derive(Debug, Clone)]
pub struct Fem {
    /// Node coordinates.
    pub nodes: Vec<P2>,
    /// Elements.
    pub elements: Vec<Element>,
    /// Plane-stress elasticity matrix D (3 × 3).
    pub d: [[f64; 3]; 3],
    /// Thickness.
    pub thickness: f64,
}

/// The grounded, factored stiffness.
pub struct Factor {
    /// full DOF → reduced index (usize::MAX for grounded DOFs).
    pub map: Vec<usize>,
    /// The grounded DOFs.
    pub grounded: [usize; 3],
    /// Number of free DOFs.
    pub nfree: usize,
    llt: Llt<usize, f64>,
}

/// Plane-stress D matrix.
pub fn plane_stress(e: f64, nu: f64) -> [[f64; 3]; 3] {
    let c = e / (1.0 - nu * nu);
    [
        [c, c * nu, 0.0],
        [c * nu, c, 0.0],
        [0.0, 0.0, c * (1.0 - nu) / 2.0],
    ]
}

impl Fem {
    /// Builds the elements of a validated mesh.
    pub fn new(mesh: &Mesh, mat: &Material) -> Fem {
        let elements = mesh
            .tris
            .iter()
            .map(|&t| {
                let p = [mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]]];
                let a2 = cross3(p[0], p[1], p[2]);
                let mut b = [[0.0; 6]; 3];
                for i in 0..3 {
                    let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                    let bi = (p[j][1] - p[k][1]) / a2;
                    let ci = (p[k][0] - p[j][0]) / a2;
                    b[0][2 * i] = bi;
                    b[1][2 * i + 1] = ci;
                    b[2][2 * i] = ci;
                    b[2][2 * i + 1] = bi;
                }
                Element {
                    nodes: t,
                    area: 0.5 * a2,
                    b,
                }
            })
            .collect();
        Fem {
            nodes: mesh.nodes.clone(),
            elements,
            d: plane_stress(mat.youngs_modulus, mat.poisson_ratio),
            thickness: mat.thickness,
        }
    }

    /// Number of DOFs (2N).
    pub fn ndof(&self) -> usize {
        2 * self.nodes.len()
    }

    /// The 6 × 6 element stiffness t·A·BᵀDB.
    pub fn element_stiffness(&self, e: &Element) -> [[f64; 6]; 6] {
        let mut db = [[0.0; 6]; 3];
        for r in 0..3 {
            for c in 0..6 {
                db[r][c] = (0..3).map(|k| self.d[r][k] * e.b[k][c]).sum();
            }
        }
        let s = self.thickness * e.area;
        let mut k = [[0.0; 6]; 6];
        for r in 0..6 {
            for c in 0..6 {
                k[r][c] = s * (0..3).map(|q| e.b[q][r] * db[q][c]).sum::<f64>();
            }
        }
        k
    }

    /// The element DOF indices.
    pub fn element_dofs(e: &Element) -> [usize; 6] {
        let n = e.nodes;
        [
            2 * n[0],
            2 * n[0] + 1,
            2 * n[1],
            2 * n[1] + 1,
            2 * n[2],
            2 * n[2] + 1,
        ]
    }

    /// K u (matrix-free), for checks and energies.
    pub fn apply(&self, u: &[f64]) -> Vec<f64> {
        let mut f = vec![0.0; self.ndof()];
        for e in &self.elements {
            let k = self.element_stiffness(e);
            let d = Self::element_dofs(e);
            for r in 0..6 {
                f[d[r]] += (0..6).map(|c| k[r][c] * u[d[c]]).sum::<f64>();
            }
        }
        f
    }

    /// Strain energy ½ uᵀ K u.
    pub fn energy(&self, u: &[f64]) -> f64 {
        let f = self.apply(u);
        0.5 * f.iter().zip(u).map(|(a, b)| a * b).sum::<f64>()
    }

    /// Strain (εxx, εyy, γxy) of element `e` under displacement `u`.
    pub fn strain(&self, e: &Element, u: &[f64]) -> [f64; 3] {
        let d = Self::element_dofs(e);
        let mut s = [0.0; 3];
        for (r, sr) in s.iter_mut().enumerate() {
            *sr = (0..6).map(|c| e.b[r][c] * u[d[c]]).sum();
        }
        s
    }

    /// Element strains.
    pub fn strains(&self, u: &[f64]) -> Vec<[f64; 3]> {
        self.elements.iter().map(|e| self.strain(e, u)).collect()
    }

    /// Element stresses σ = D ε.
    pub fn stresses(&self, u: &[f64]) -> Vec<[f64; 3]> {
        self.strains(u)
            .iter()
            .map(|s| {
                let mut o = [0.0; 3];
                for (r, or) in o.iter_mut().enumerate() {
                    *or = (0..3).map(|k| self.d[r][k] * s[k]).sum();
                }
                o
            })
            .collect()
    }

    /// The three grounded DOFs: x, y of `anchor` and, at the node farthest from
    /// it, the DOF across the line joining them.
    pub fn grounding(&self, anchor: usize) -> [usize; 3] {
        let a = self.nodes[anchor];
        let (far, _) = self
            .nodes
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (p[0] - a[0]).hypot(p[1] - a[1])))
            .fold((anchor, -1.0), |b, c| if c.1 > b.1 { c } else { b });
        let p = self.nodes[far];
        let dof = if (p[0] - a[0]).abs() >= (p[1] - a[1]).abs() {
            2 * far + 1
        } else {
            2 * far
        };
        [2 * anchor, 2 * anchor + 1, dof]
    }

    /// Assembles the grounded K_ff (lower triangle) and factors it once.
    pub fn factor(&self, grounded: [usize; 3]) -> Result<Factor, CliError> {
        let ndof = self.ndof();
        let mut map = vec![0usize; ndof];
        let mut nfree = 0;
        for (d, m) in map.iter_mut().enumerate() {
            if grounded.contains(&d) {
                *m = usize::MAX;
            } else {
                *m = nfree;
                nfree += 1;
            }
        }
        let mut trips = Vec::with_capacity(self.elements.len() * 21);
        for e in &self.elements {
            let k = self.element_stiffness(e);
            let d = Self::element_dofs(e);
            for r in 0..6 {
                let rr = map[d[r]];
                if rr == usize::MAX {
                    continue;
                }
                for c in 0..6 {
                    let cc = map[d[c]];
                    if cc == usize::MAX || rr < cc {
                        continue;
                    }
                    trips.push(Triplet::new(rr, cc, k[r][c]));
                }
            }
        }
        let kff = SparseColMat::<usize, f64>::try_new_from_triplets(nfree, nfree, &trips)
            .map_err(|e| CliError::Internal(format!("sparse assembly failed: {e:?}")))?;
        let sym = SymbolicLlt::try_new(kff.symbolic(), Side::Lower)
            .map_err(|e| CliError::Internal(format!("symbolic Cholesky failed: {e:?}")))?;
        let llt = Llt::try_new_with_symbolic(sym, kff.as_ref(), Side::Lower).map_err(|e| {
            CliError::Internal(format!(
                "Cholesky failed ({e:?}): the stiffness is singular — is the mesh connected and the material valid?"
            ))
        })?;
        Ok(Factor {
            map,
            grounded,
            nfree,
            llt,
        })
    }
}

impl Factor {
    /// Solves K_ff u_f = f_f for one full-length load vector; returns the full
    /// displacement (zero at grounded DOFs).
    pub fn solve(&self, f: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.map.len()];
        self.solve_many(f, 1, &mut out);
        out
    }

    /// Solves for `m` full-length load vectors stored column-major in `f`
    /// (len = ndof · m) as one block; writes full displacements into `out`.
    pub fn solve_many(&self, f: &[f64], m: usize, out: &mut [f64]) {
        let ndof = self.map.len();
        let mut rhs = vec![0.0; self.nfree * m];
        for c in 0..m {
            for d in 0..ndof {
                let r = self.map[d];
                if r != usize::MAX {
                    rhs[c * self.nfree + r] = f[c * ndof + d];
                }
            }
        }
        self.solve_reduced(&mut rhs, m);
        for c in 0..m {
            for d in 0..ndof {
                let r = self.map[d];
                out[c * ndof + d] = if r == usize::MAX {
                    0.0
                } else {
                    rhs[c * self.nfree + r]
                };
            }
        }
    }

    /// Solves in place for `m` reduced right-hand sides (column-major, nfree · m).
    pub fn solve_reduced(&self, rhs: &mut [f64], m: usize) {
        if m == 0 {
            return;
        }
        let mat = MatMut::from_column_major_slice_mut(rhs, self.nfree, m);
        self.llt.solve_in_place(mat);
    }
}

/// Largest absolute principal strain of (εxx, εyy, γxy).
pub fn max_abs_principal(s: [f64; 3]) -> f64 {
    let c = 0.5 * (s[0] + s[1]);
    let r = (0.25 * (s[0] - s[1]).powi(2) + 0.25 * s[2] * s[2]).sqrt();
    c.abs() + r
}
