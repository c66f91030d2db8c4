//! Linear plane-stress FEM with constant-strain triangles (CST).
//!
//! The stiffness K (2N × 2N, DOF 2i = x of node i, 2i+1 = y) is singular with
//! the three rigid modes of the plane. [`Fem::factor`] grounds three DOFs (x, y
//! of one node and one DOF of a far node), assembles the reduced matrix K_ff as
//! a sparse matrix and factors it once by sparse Cholesky (faer, AMD ordering);
//! every later load case is a forward/back substitution against that factor.
//! [`Fem::factor_with_tail`] eliminates chosen DOFs last so that the trailing
//! dense block of the factor is the Cholesky factor of their Schur complement
//! (how [`crate::deform`] gets the perimeter compliance without 2p solves).
//! For self-equilibrated loads (zero net force and moment) the resulting
//! displacement differs from K⁺f only by a rigid motion, so strains, stresses,
//! energies and compliances bᵀK⁺b are independent of the grounding.

pub mod mesh;
pub mod plate;

/// The default memory limit of a FEM model (4 GiB; `--max-memory`): a model
/// estimated to need more is refused with the figure before it is built.
pub const MEMORY_LIMIT: u64 = 4 << 30;

/// Bytes as GB with three decimals, the unit of `--max-memory`.
pub fn gigabytes(b: u64) -> String {
    format!("{:.3} GB", b as f64 / 1e9)
}

use crate::fem::mesh::Mesh;
use crate::geom::{P2, cross3};
use crate::part::Material;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Mat, MatMut, Par, Side};

/// Element data of one CST: strain-displacement matrix B (3 × 6) and area.
#[derive(Debug, Clone, Copy)]
pub struct Element {
    /// Node indices (counter-clockwise).
    pub nodes: [usize; 3],
    /// Area.
    pub area: f64,
    /// The strain-displacement matrix B, row-major 3 × 6: ε = (εxx, εyy, γxy) = B u_e.
    pub strain_displacement: [[f64; 6]; 3],
}

/// The CST model of a mesh.
#[derive(Debug, Clone)]
pub struct Fem {
    /// Node coordinates.
    pub nodes: Vec<P2>,
    /// Elements.
    pub elements: Vec<Element>,
    /// Plane-stress elasticity matrix D (3 × 3).
    pub elasticity: [[f64; 3]; 3],
    /// Thickness.
    pub thickness: f64,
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
                    strain_displacement: b,
                }
            })
            .collect();
        Fem {
            nodes: mesh.nodes.clone(),
            elements,
            elasticity: plane_stress(mat.youngs_modulus, mat.poisson_ratio),
            thickness: mat.thickness(),
        }
    }

    /// Number of DOFs (2N).
    pub fn ndof(&self) -> usize {
        2 * self.nodes.len()
    }

    /// The 6 × 6 element stiffness t·A·BᵀDB.
    pub fn element_stiffness(&self, e: &Element) -> [[f64; 6]; 6] {
        let db: [[f64; 6]; 3] = std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                (0..3)
                    .map(|k| self.elasticity[r][k] * e.strain_displacement[k][c])
                    .sum()
            })
        });
        let s = self.thickness * e.area;
        std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                s * (0..3)
                    .map(|q| e.strain_displacement[q][r] * db[q][c])
                    .sum::<f64>()
            })
        })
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
            *sr = (0..6).map(|c| e.strain_displacement[r][c] * u[d[c]]).sum();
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
                    *or = (0..3).map(|k| self.elasticity[r][k] * s[k]).sum();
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

    /// Assembles the grounded K_ff (lower triangle) and factors it once
    /// (fill-reducing AMD ordering).
    pub fn factor(&self, grounded: [usize; 3]) -> Result<Factor, FemError> {
        self.factor_with_tail(grounded, &[])
    }

    /// As [`Fem::factor`], with the DOFs of `tail` (full DOF ids, grounded ones
    /// skipped) eliminated last in the given order, so that
    /// [`Factor::tail_factor`] gives the Cholesky factor of their Schur
    /// complement.
    pub fn factor_with_tail(
        &self,
        grounded: [usize; 3],
        tail: &[usize],
    ) -> Result<Factor, FemError> {
        let elements = self
            .elements
            .iter()
            .map(|e| Ok((Self::element_dofs(e), self.element_stiffness(e))));
        Factor::assemble(self.ndof(), &grounded, elements, tail).map_err(|e| match e {
            FemError::NotPositive { detail, .. } => FemError::NotPositive {
                model: Model::PlaneStress,
                detail,
            },
            e => e,
        })
    }
}

/// Which finite-element model a [`FemError`] comes from (its message says
/// what a singular stiffness means for that model).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// The CST plane-stress model of a part ([`Fem`]).
    PlaneStress,
    /// The Morley plate model of a sheet ([`plate::Plate`]).
    Plate,
}

/// Why a stiffness could not be assembled or factored.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FemError {
    /// The reduced matrix is not numerically positive definite (a rigid mode or
    /// mechanism is left, or a material constant is invalid).
    NotPositive {
        /// The model whose stiffness it is.
        model: Model,
        /// faer's report.
        detail: String,
    },
    /// Assembly, ordering or memory failure (what failed, and faer's report).
    Assembly(String),
    /// Triangle `t` of the mesh is degenerate: its element matrix cannot be formed.
    DegenerateTriangle(usize),
}

impl std::fmt::Display for FemError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FemError::NotPositive {
                model: Model::PlaneStress,
                detail,
            } => write!(
                f,
                "Cholesky failed ({detail}): the stiffness is singular — is the mesh connected and the material valid?"
            ),
            FemError::NotPositive {
                model: Model::Plate,
                detail,
            } => write!(
                f,
                "plate Cholesky failed ({detail}): the supports do not hold the sheet (rigid-body motion left)"
            ),
            FemError::Assembly(m) => f.write_str(m),
            FemError::DegenerateTriangle(t) => write!(f, "plate: degenerate triangle {t}"),
        }
    }
}

impl std::error::Error for FemError {}

/// A symmetric positive definite stiffness assembled from element matrices
/// with some DOFs removed (grounded or clamped), factored once by sparse
/// Cholesky (faer, supernodal where it pays); every load case is then a
/// forward/back substitution. Shared by the CST model and the Morley plate.
///
/// Optionally a set of DOFs (the "tail") is eliminated last: with
/// K = L Lᵀ, L = [L11 0; L21 L22], the trailing block satisfies
/// L22 L22ᵀ = S = K_TT − K_TI K_II⁻¹ K_IT (the Schur complement on the tail), so
/// (K⁻¹)_TT = L22⁻ᵀ L22⁻¹ comes from a dense t × t block without any sparse
/// solve. The interior keeps AMD's relative order.
pub struct Factor {
    /// full DOF → reduced index (usize::MAX for removed DOFs).
    pub map: Vec<usize>,
    /// Number of free DOFs.
    pub nfree: usize,
    /// The tail as full DOF ids, in elimination order (removed DOFs skipped).
    pub tail: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
}

fn assembly_error(what: &str, e: &dyn std::fmt::Debug) -> FemError {
    FemError::Assembly(format!("{what} failed: {e:?}"))
}

/// The reduced index of every DOF (`usize::MAX` for the removed ones) and
/// the number of free DOFs.
fn free_map(ndof: usize, removed: &[usize]) -> (Vec<usize>, usize) {
    let mut map = vec![0usize; ndof];
    for &d in removed {
        if d < ndof {
            map[d] = usize::MAX;
        }
    }
    let mut nfree = 0;
    for m in map.iter_mut() {
        if *m != usize::MAX {
            *m = nfree;
            nfree += 1;
        }
    }
    (map, nfree)
}

/// The lower triangle of the free-DOF stiffness, summed from the element matrices.
fn lower_triangle<const N: usize>(
    map: &[usize],
    nfree: usize,
    elements: impl Iterator<Item = Result<([usize; N], [[f64; N]; N]), FemError>>,
) -> Result<SparseColMat<usize, f64>, FemError> {
    let mut trips = Vec::new();
    for el in elements {
        let (d, k) = el?;
        for r in 0..N {
            let rr = map[d[r]];
            if rr == usize::MAX {
                continue;
            }
            for c in 0..N {
                let cc = map[d[c]];
                if cc == usize::MAX || rr < cc {
                    continue;
                }
                trips.push(Triplet::new(rr, cc, k[r][c]));
            }
        }
    }
    SparseColMat::<usize, f64>::try_new_from_triplets(nfree, nfree, &trips)
        .map_err(|e| assembly_error("sparse assembly", &e))
}

/// The symbolic Cholesky factor: AMD order, with the `tail` DOFs (reduced
/// ids) moved to the end so that their block can be read from the supernodes.
fn symbolic_with_tail(
    kff: &SparseColMat<usize, f64>,
    in_tail: &[bool],
    tail_red: &[usize],
) -> Result<SymbolicCholesky<usize>, FemError> {
    let nfree = kff.nrows();
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: if tail_red.is_empty() {
            SupernodalThreshold::AUTO
        } else {
            SupernodalThreshold::FORCE_SUPERNODAL
        },
        ..Default::default()
    };
    if tail_red.is_empty() {
        return factorize_symbolic_cholesky(
            kff.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            params,
        )
        .map_err(|e| assembly_error("symbolic Cholesky", &e));
    }
    let nnz = kff.compute_nnz();
    let mut fwd = vec![0usize; nfree];
    let mut inv = vec![0usize; nfree];
    let mut buf = MemBuffer::try_new(amd::order_maybe_unsorted_scratch::<usize>(nfree, nnz))
        .map_err(|e| assembly_error("ordering workspace", &e))?;
    amd::order_maybe_unsorted(
        &mut fwd,
        &mut inv,
        kff.symbolic(),
        amd::Control::default(),
        MemStack::new(&mut buf),
    )
    .map_err(|e| assembly_error("AMD ordering", &e))?;
    let mut order: Vec<usize> = fwd.iter().copied().filter(|&r| !in_tail[r]).collect();
    order.extend_from_slice(tail_red);
    for (k, &r) in order.iter().enumerate() {
        inv[r] = k;
    }
    let perm = PermRef::new_checked(&order, &inv, nfree);
    factorize_symbolic_cholesky(
        kff.symbolic(),
        Side::Lower,
        SymmetricOrdering::Custom(perm),
        params,
    )
    .map_err(|e| assembly_error("symbolic Cholesky", &e))
}

/// The numeric LLᵀ values of `kff` on its symbolic factor (an error when
/// the matrix is not positive definite: an unconstrained or bad mesh).
fn numeric_llt(
    symbolic: &SymbolicCholesky<usize>,
    kff: &SparseColMat<usize, f64>,
) -> Result<Vec<f64>, FemError> {
    let mut values = vec![0.0; symbolic.len_val()];
    let par = Par::Seq;
    let mut buf =
        MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()))
            .map_err(|e| assembly_error("factorization workspace", &e))?;
    symbolic
        .factorize_numeric_llt(
            &mut values,
            kff.as_ref(),
            Side::Lower,
            Default::default(),
            par,
            MemStack::new(&mut buf),
            Default::default(),
        )
        .map_err(|e| FemError::NotPositive {
            model: Model::PlaneStress,
            detail: format!("{e:?}"),
        })?;
    Ok(values)
}

impl Factor {
    /// Assembles Σ_e K_e over the DOFs not in `removed` (lower triangle; `N`
    /// DOFs per element) and factors it, with `tail` (full DOF ids) last.
    pub fn assemble<const N: usize>(
        ndof: usize,
        removed: &[usize],
        elements: impl Iterator<Item = Result<([usize; N], [[f64; N]; N]), FemError>>,
        tail: &[usize],
    ) -> Result<Factor, FemError> {
        let (map, nfree) = free_map(ndof, removed);
        let kff = lower_triangle(&map, nfree, elements)?;
        // tail: reduced ids in order, each once
        let mut in_tail = vec![false; nfree];
        let mut tail_red = Vec::with_capacity(tail.len());
        let mut tail_full = Vec::with_capacity(tail.len());
        for &d in tail {
            if let Some(&r) = map.get(d)
                && r != usize::MAX
                && !in_tail[r]
            {
                in_tail[r] = true;
                tail_red.push(r);
                tail_full.push(d);
            }
        }
        let symbolic = symbolic_with_tail(&kff, &in_tail, &tail_red)?;
        let values = numeric_llt(&symbolic, &kff)?;
        Ok(Factor {
            map,
            nfree,
            tail: tail_full,
            symbolic,
            values,
        })
    }

    /// Solves for one full-length load vector; returns the full displacement
    /// (zero at removed DOFs).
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
        if m == 0 || self.nfree == 0 {
            return;
        }
        let par = Par::Seq;
        let mat = MatMut::from_column_major_slice_mut(rhs, self.nfree, m);
        let mut buf = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(m, par));
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            mat,
            par,
            MemStack::new(&mut buf),
        );
    }

    /// The trailing t × t block L22 of the Cholesky factor (t = `tail.len()`,
    /// rows and columns in `tail` order; lower triangular): L22 L22ᵀ is the
    /// Schur complement of K_ff on the tail DOFs.
    pub fn tail_factor(&self) -> Mat<f64> {
        let t = self.tail.len();
        let mut l = Mat::<f64>::zeros(t, t);
        let SymbolicCholeskyRaw::Supernodal(sym) = self.symbolic.raw() else {
            // only an empty tail is factored simplicially
            return l;
        };
        let n0 = self.nfree - t;
        let llt = SupernodalLltRef::new(sym, &self.values);
        for s in 0..sym.n_supernodes() {
            let sn = llt.supernode(s);
            let (start, val) = (sn.start(), sn.val());
            let w = val.ncols();
            if start + w <= n0 {
                continue;
            }
            for jj in 0..w {
                let j = start + jj;
                if j < n0 {
                    continue;
                }
                for ii in jj..w {
                    l[(start + ii - n0, j - n0)] = val[(ii, jj)];
                }
                for (pi, &r) in sn.pattern().iter().enumerate() {
                    l[(r - n0, j - n0)] = val[(w + pi, jj)];
                }
            }
        }
        l
    }
}

/// Largest absolute principal strain of (εxx, εyy, γxy).
pub fn max_abs_principal(s: [f64; 3]) -> f64 {
    let c = 0.5 * (s[0] + s[1]);
    let r = (0.25 * (s[0] - s[1]).powi(2) + 0.25 * s[2] * s[2]).sqrt();
    c.abs() + r
}
