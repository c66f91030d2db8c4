//! Two-jaw deform closure (Gopalakrishnan & Goldberg; ALGORITHMS.md §6, §8.1).
//!
//! * One sparse Cholesky factorization of the grounded stiffness, with the
//!   perimeter and its neighbouring nodes eliminated last, gives the perimeter
//!   compliance C_pp from the dense trailing block (their Schur complement);
//!   every pair's effective stiffness is then k_ij = 1 / (b_ijᵀ C_pp b_ij) in
//!   O(1) (O(pad²) with pads).
//! * The contact graph has a vertex per ordered pair of perimeter nodes and an
//!   edge where either jaw or both move to an adjacent perimeter node
//!   ([`Graph::Eight`], the default: a real pair of jaws can slide together
//!   along the boundary), or only one jaw at a time ([`Graph::Four`], the
//!   paper's graph, whose barriers along parallel faces are artefacts of the
//!   mesh that shrink like h²). Vertex energy U(v, σ) = ½ k_v (σ0_v − σ)₊² (contracting)
//!   or ½ k_v (σ − σ0_v)₊² (expanding); release vertices have U = 0.
//! * U_A by bottleneck (minimax) Dijkstra: from the super-source of all release
//!   vertices one pass gives B(v) for every start pair; a single-source variant
//!   with lexicographic keys drives the exact kinetic sweep over σ.
//! * U_L from the largest absolute principal strain per unit compression.
//!
//! Internally an expanding grasp at separation σ is a contracting one in the
//! variable t = −σ with σ0' = −σ0: U = ½k(σ − σ0)² = ½k(σ0' − t)². All sweeps run
//! in t; [`Model::to_sigma`] converts back.

pub mod dspace;
mod escape;
pub mod grasp;
mod optimum;
mod pair;
pub mod report;

use crate::fem::mesh::{Mesh, MeshError};
use crate::fem::{Factor, Fem, FemError, max_abs_principal};
use crate::geom::{P2, point_in_polygon, segments_intersect};
use crate::part::{Material, PartError};
use faer::linalg::triangular_inverse::invert_lower_triangular;
use faer::linalg::triangular_solve::solve_upper_triangular_in_place;
use faer::{Mat, Par};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Contracting (jaws squeeze) or expanding (jaws push apart) grasps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Jaws close on the part from outside.
    Contracting,
    /// Jaws open inside a hole or slot.
    Expanding,
}

/// The moves between jaw pairs that the contact graph allows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Graph {
    /// Either jaw or both move to a neighbouring perimeter node: the motions
    /// a real pair of jaws can make, sliding together along the boundary
    /// included (8-neighbourhood).
    #[default]
    Eight,
    /// One jaw moves at a time (4-neighbourhood), as in the paper; kept for
    /// reproducing its figures. Between parallel faces it finds a barrier
    /// that is a property of the mesh, not of the part.
    Four,
}

/// Options of the deform-closure model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Grasp kind.
    pub kind: Kind,
    /// Jaw pad width (arc length along the boundary); None = point jaws.
    pub pad: Option<f64>,
    /// The contact graph's moves.
    pub graph: Graph,
    /// Exclude pairs whose jaw line leaves the part (contracting) or passes
    /// through material (expanding).
    pub check_line: bool,
    /// Evaluate the elastic limit on strain averaged (area-weighted) over the
    /// elements whose centroids lie within this radius of each element's
    /// centroid (None: element strain). Makes s_max mesh-independent where the
    /// strain is singular (point loads, re-entrant corners).
    pub strain_radius: Option<f64>,
    /// The most memory (bytes) the model may take: its dense perimeter
    /// blocks grow with the square of the perimeter, so a fine mesh of a
    /// large part is refused with the figure before anything is allocated.
    pub memory_limit: u64,
}

/// The default [`Options::memory_limit`]: the FEM models' 4 GiB.
pub use crate::fem::MEMORY_LIMIT;
use crate::fem::gigabytes;

impl Default for Options {
    fn default() -> Self {
        Options {
            kind: Kind::Contracting,
            pad: None,
            graph: Graph::Eight,
            check_line: true,
            strain_radius: None,
            memory_limit: MEMORY_LIMIT,
        }
    }
}

/// The mesh, its factored stiffness, and the perimeter compliance.
pub struct Model {
    /// The mesh.
    pub mesh: Mesh,
    /// The FEM model.
    pub fem: Fem,
    /// The material.
    pub material: Material,
    /// Its elastic-limit strain e_L (which the material must give).
    pub elastic_limit: f64,
    /// The one factorization.
    pub factor: Factor,
    /// Options.
    pub opts: Options,
    /// Perimeter nodes (mesh node ids), the loops concatenated (outer first).
    pub perim: Vec<usize>,
    /// Next perimeter index along the same loop (part on the left).
    pub next: Vec<usize>,
    /// Previous perimeter index along the same loop.
    pub prev: Vec<usize>,
    /// Loop number of each perimeter index (0 = outer).
    pub loop_of: Vec<usize>,
    /// Boundary loops as perimeter-index lists.
    pub loops: Vec<Vec<usize>>,
    /// Pad load weights of each perimeter index: (perimeter index, weight), Σ = 1.
    pub pads: Vec<Vec<(usize, f64)>>,
    /// Perimeter compliance C_pp (2p × 2p, row-major; DOF 2a + c of perimeter index a).
    pub compliance: Vec<f64>,
    /// Pair table: undeformed distance σ0 of ordered pair v = i·p + j.
    pub rest_separation: Vec<f64>,
    /// Pair table: effective stiffness k_v (0 where invalid).
    pub stiffness: Vec<f64>,
    /// Pair table: admissible pairs.
    pub valid: Vec<bool>,
    /// Strain (per unit load) of the elements touching the perimeter, for each
    /// of the 2p perimeter unit loads: index `re · 2p + col`.
    pub ring_strain: Vec<[f64; 3]>,
    /// Ring elements (indices into `ring_strain` rows) touching each perimeter
    /// index's pad nodes.
    pub pad_elems: Vec<Vec<usize>>,
}

/// Timings of the set-up stages, seconds: wall clock and process CPU time
/// (the latter is what to compare on a shared machine).
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct SetupTimes {
    /// Assembly + factorization.
    pub factor: f64,
    /// Perimeter compliance and ring strains from the factor's trailing block.
    pub compliance: f64,
    /// All-pairs stiffness and admissibility.
    pub pairs: f64,
    /// CPU time of `factor`.
    pub factor_cpu: f64,
    /// CPU time of `compliance`.
    pub compliance_cpu: f64,
    /// CPU time of `pairs`.
    pub pairs_cpu: f64,
}

/// CPU time consumed by this process so far (all threads), seconds; NaN
/// where the clock is unavailable.
pub fn cpu_seconds() -> f64 {
    cpu_time::ProcessTime::try_now().map_or(f64::NAN, |t| t.as_duration().as_secs_f64())
}

/// Per-pair analysis data (a start pair v0).
#[derive(Debug, Clone)]
pub struct PairData {
    /// The pair's vertex index v0 = i·p + j.
    pub pair: usize,
    /// Undeformed distance σ0.
    pub rest_separation: f64,
    /// Effective stiffness k.
    pub stiffness: f64,
    /// Largest absolute principal strain per unit compression, s_max.
    pub strain_per_compression: f64,
    /// Compression at the elastic limit c_L = e_L / s_max.
    pub limit_compression: f64,
    /// Full displacement per unit compression (at σ: (σ0 − σ)·u for contracting,
    /// (σ − σ0)·u for expanding).
    pub u_unit: Vec<f64>,
    /// Element of the largest strain.
    pub s_max_element: usize,
}

/// Values at one separation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AtSigma {
    /// Separation σ.
    pub sigma: f64,
    /// The escape energy U_A(σ): the least work that frees the part.
    #[serde(rename = "u_a")]
    pub escape_energy: f64,
    /// The energy margin to the elastic limit, U_L(σ).
    #[serde(rename = "u_l")]
    pub limit_energy: f64,
    /// The quality Q(σ) = min(U_A, U_L).
    #[serde(rename = "q")]
    pub quality: f64,
}

/// An optimum over σ.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Optimum {
    /// σ*.
    pub sigma: f64,
    /// Q(σ*).
    pub quality: f64,
    /// The escape energy U_A(σ*).
    #[serde(rename = "u_a")]
    pub escape_energy: f64,
    /// The energy margin to the elastic limit, U_L(σ*).
    #[serde(rename = "u_l")]
    pub limit_energy: f64,
    /// Number of pieces (exact sweep) or samples.
    pub evaluations: usize,
}

#[inline]
fn fkey(x: f64) -> u64 {
    // order-preserving key for non-negative floats
    x.max(0.0).to_bits()
}

/// Why a deform-closure model cannot be built or asked.
#[derive(Debug, Clone, PartialEq)]
pub enum DeformError {
    /// The material is missing a constant deform closure needs, or one is out of range.
    Material(PartError),
    /// The mesh is unusable (its boundary, say).
    Mesh(MeshError),
    /// The stiffness could not be assembled or factored.
    Fem(FemError),
    /// The jaw pad width is not a positive number (bad input).
    PadWidth(f64),
    /// The strain-averaging radius is not a positive number (bad input).
    StrainRadius(f64),
    /// The jaw pad is longer than the boundary loop it lies on (bad input).
    PadLongerThanBoundary {
        /// The pad width.
        width: f64,
        /// The loop's length.
        boundary: f64,
    },
    /// The pair of perimeter indices is not an admissible jaw pair (bad input).
    NotAdmissible(usize, usize),
    /// The all-pairs search found no admissible pair with positive quality.
    NoPositivePair,
    /// The model would need more memory than [`Options::memory_limit`].
    TooLarge {
        /// Its estimated size (bytes).
        need: u64,
        /// The limit (bytes).
        limit: u64,
        /// Perimeter nodes.
        perimeter: usize,
        /// Whether it is the mesh of half the element size that the
        /// refinement check ([`grasp::grasp_checked`]) would build.
        refining: bool,
    },
    /// The mesh-convergence study's finest mesh would need more memory
    /// than [`Options::memory_limit`] (refused before any work).
    ConvergeTooLarge {
        /// Levels asked for.
        levels: usize,
        /// Perimeter nodes of the finest mesh (estimated).
        perimeter: usize,
        /// Its estimated size (bytes).
        need: u64,
        /// The limit (bytes).
        limit: u64,
    },
    /// The mesh-convergence study needs an element size to halve, and the
    /// part gives none (a mesh given as nodes and triangles or a file).
    NoMeshSize,
    /// A jaw point given for the pair is not on the part's boundary (bad
    /// input: it is not snapped to the nearest node silently).
    OffBoundary {
        /// The point as given.
        point: P2,
        /// The nearest boundary node.
        nearest: P2,
        /// Their distance.
        distance: f64,
    },
}

impl std::fmt::Display for DeformError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DeformError::Material(e) => write!(f, "{e}"),
            DeformError::Mesh(e) => write!(f, "{e}"),
            DeformError::Fem(e) => write!(f, "{e}"),
            DeformError::PadWidth(w) => {
                write!(f, "--pad: the width must be a positive number, got {w}")
            }
            DeformError::StrainRadius(r) => write!(
                f,
                "--strain-radius: the radius must be a positive number, got {r}"
            ),
            DeformError::PadLongerThanBoundary { width, boundary } => write!(
                f,
                "--pad: width {width} exceeds the boundary length {boundary}"
            ),
            DeformError::NotAdmissible(i, j) => write!(
                f,
                "pair ({i}, {j}) is not an admissible grasp (jaw directions or line)"
            ),
            DeformError::NoPositivePair => {
                f.write_str("no admissible jaw pair with positive quality was found")
            }
            DeformError::TooLarge {
                need,
                limit,
                perimeter,
                refining,
            } => write!(
                f,
                "{}this mesh ({perimeter} perimeter nodes) needs about {} for the perimeter compliance and the pair table; the limit is {}, set by --max-memory (or coarsen the mesh with --size{})",
                if *refining {
                    "the refinement check on a mesh of half the element size: "
                } else {
                    ""
                },
                gigabytes(*need),
                gigabytes(*limit),
                if *refining {
                    ", or skip the check with --no-refine"
                } else {
                    ""
                }
            ),
            DeformError::ConvergeTooLarge {
                levels,
                perimeter,
                need,
                limit,
            } => write!(
                f,
                "--converge {levels}: its finest mesh ({perimeter} perimeter nodes) needs about {:.3} GB; \
                 the limit is {:.3} GB, set by --max-memory (or ask for fewer levels)",
                *need as f64 / 1e9,
                *limit as f64 / 1e9
            ),
            DeformError::NoMeshSize => {
                f.write_str("--converge needs a mesh size (part file `mesh.size` or --size)")
            }
            DeformError::OffBoundary {
                point,
                nearest,
                distance,
            } => write!(
                f,
                "--pair: ({}, {}) is not on the boundary: the nearest boundary node, ({}, {}), is {distance:.3e} away",
                point[0], point[1], nearest[0], nearest[1]
            ),
        }
    }
}

impl std::error::Error for DeformError {}

impl From<PartError> for DeformError {
    fn from(e: PartError) -> Self {
        DeformError::Material(e)
    }
}

impl From<MeshError> for DeformError {
    fn from(e: MeshError) -> Self {
        DeformError::Mesh(e)
    }
}

impl From<FemError> for DeformError {
    fn from(e: FemError) -> Self {
        DeformError::Fem(e)
    }
}

impl Model {
    /// Builds the model: factorization, perimeter compliance, pair table.
    pub fn new(
        mesh: Mesh,
        material: Material,
        opts: Options,
    ) -> Result<(Model, SetupTimes), DeformError> {
        material.validate()?;
        let elastic_limit = material.elastic_limit()?;
        let mut times = SetupTimes::default();
        let t0 = std::time::Instant::now();
        let c0 = cpu_seconds();
        let loops_nodes = mesh.boundary_loops()?;
        let fem = Fem::new(&mesh, &material);
        let mut perim = Vec::new();
        let (mut next, mut prev, mut loop_of, mut loops) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (li, l) in loops_nodes.iter().enumerate() {
            let base = perim.len();
            let n = l.len();
            let mut ids = Vec::with_capacity(n);
            for (k, &node) in l.iter().enumerate() {
                perim.push(node);
                next.push(base + (k + 1) % n);
                prev.push(base + (k + n - 1) % n);
                loop_of.push(li);
                ids.push(base + k);
            }
            loops.push(ids);
        }
        // the ring nodes (perimeter and their element neighbours) are eliminated
        // last: their Schur complement gives the compliance and ring strains
        let tail = ring_tail(&fem, &perim, mesh.nodes.len());
        let need = model_bytes(perim.len(), tail.len());
        if need > opts.memory_limit {
            return Err(DeformError::TooLarge {
                need,
                limit: opts.memory_limit,
                perimeter: perim.len(),
                refining: false,
            });
        }
        let anchor = loops_nodes[0][0];
        let factor = fem.factor_with_tail(fem.grounding(anchor), &tail)?;
        times.factor = t0.elapsed().as_secs_f64();
        times.factor_cpu = cpu_seconds() - c0;
        let mut m = Model {
            mesh,
            fem,
            material,
            elastic_limit,
            factor,
            opts,
            perim,
            next,
            prev,
            loop_of,
            loops,
            pads: Vec::new(),
            compliance: Vec::new(),
            rest_separation: Vec::new(),
            stiffness: Vec::new(),
            valid: Vec::new(),
            ring_strain: Vec::new(),
            pad_elems: Vec::new(),
        };
        m.pads = m.make_pads(opts.pad)?;
        if let Some(r) = opts.strain_radius.filter(|r| !(r.is_finite() && *r > 0.0)) {
            return Err(DeformError::StrainRadius(r));
        }
        let t1 = std::time::Instant::now();
        let c1 = cpu_seconds();
        let (comp, ring_strain, pad_elems) = m.perimeter_compliance();
        m.compliance = comp;
        m.ring_strain = ring_strain;
        m.pad_elems = pad_elems;
        times.compliance = t1.elapsed().as_secs_f64();
        times.compliance_cpu = cpu_seconds() - c1;
        let (t2, c2) = (std::time::Instant::now(), cpu_seconds());
        m.build_pairs();
        times.pairs = t2.elapsed().as_secs_f64();
        times.pairs_cpu = cpu_seconds() - c2;
        Ok((m, times))
    }

    /// Number of perimeter nodes p.
    pub fn p(&self) -> usize {
        self.perim.len()
    }

    /// Position of perimeter index a.
    pub fn pos(&self, a: usize) -> P2 {
        self.mesh.nodes[self.perim[a]]
    }

    /// The straight run of boundary each perimeter node lies on: runs end
    /// at corners (a turn of more than 1e-6 rad); on a curve, drawn as
    /// chords, every node is a corner and its own run. Two jaws on the same
    /// pair of runs can slide together along them.
    pub fn runs(&self) -> Vec<usize> {
        let p = self.p();
        let corner = |i: usize| {
            let (a, b, c) = (self.pos(self.prev[i]), self.pos(i), self.pos(self.next[i]));
            let (u, w) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
            let cross = u[0] * w[1] - u[1] * w[0];
            let dot = u[0] * w[0] + u[1] * w[1];
            !(cross.abs() <= 1e-6 * dot.max(0.0))
        };
        let mut run = vec![usize::MAX; p];
        let mut next_id = 0;
        for l in &self.loops {
            // start at a corner, so that a run is not split at the loop's start
            let start = l.iter().position(|&i| corner(i)).unwrap_or(0);
            for k in 0..l.len() {
                let i = l[(start + k) % l.len()];
                if k == 0 || corner(i) {
                    next_id += 1;
                }
                run[i] = next_id;
            }
        }
        run
    }

    fn make_pads(&self, pad: Option<f64>) -> Result<Vec<Vec<(usize, f64)>>, DeformError> {
        let p = self.p();
        let Some(w) = pad else {
            return Ok((0..p).map(|a| vec![(a, 1.0)]).collect());
        };
        if !(w.is_finite() && w > 0.0) {
            return Err(DeformError::PadWidth(w));
        }
        let len = |a: usize, b: usize| {
            let (x, y) = (self.pos(a), self.pos(b));
            (x[0] - y[0]).hypot(x[1] - y[1])
        };
        let mut out = Vec::with_capacity(p);
        for c in 0..p {
            let lp: f64 = self.loops[self.loop_of[c]]
                .iter()
                .map(|&a| len(a, self.next[a]))
                .sum();
            if w >= lp {
                return Err(DeformError::PadLongerThanBoundary {
                    width: w,
                    boundary: lp,
                });
            }
            let h = 0.5 * w;
            let mut acc: Vec<(usize, f64)> = Vec::new();
            let mut add = |a: usize, x: f64| {
                if let Some(e) = acc.iter_mut().find(|e| e.0 == a) {
                    e.1 += x;
                } else {
                    acc.push((a, x));
                }
            };
            // walk forward and backward; edge (a, b) spans arc [s_a, s_b] relative to c
            for dir in [true, false] {
                let mut a = c;
                let mut s = 0.0;
                while s < h {
                    let b = if dir { self.next[a] } else { self.prev[a] };
                    let l = len(a, b);
                    let (lo, hi) = (s, (s + l).min(h));
                    // consistent loads of a unit pressure on [lo, hi] for the hats of a (at s) and b (at s + l)
                    let (xa0, xa1) = ((lo - s) / l, (hi - s) / l);
                    let int_b = 0.5 * (xa1 * xa1 - xa0 * xa0) * l;
                    let int_a = (hi - lo) - int_b;
                    add(a, int_a);
                    add(b, int_b);
                    s += l;
                    a = b;
                }
            }
            let tot: f64 = acc.iter().map(|e| e.1).sum();
            for e in &mut acc {
                e.1 /= tot;
            }
            out.push(acc);
        }
        Ok(out)
    }

    /// C_pp = E_pᵀ K_ff⁻¹ E_p and the strains of the elements touching the
    /// perimeter under each of the 2p perimeter unit loads, from the dense
    /// trailing block of the factor (no sparse solve). With the ring DOFs R =
    /// Q ∪ P eliminated last (perimeter P last of all), L22 L22ᵀ = S_RR and
    /// (K⁻¹)_{R,P} = L22⁻ᵀ [0; L_PP⁻¹]: one triangular inverse and one
    /// triangular solve.
    #[allow(clippy::type_complexity)]
    fn perimeter_compliance(&self) -> (Vec<f64>, Vec<[f64; 3]>, Vec<Vec<usize>>) {
        let p = self.p();
        let np = 2 * p;
        let nn = self.mesh.nodes.len();
        let dof = |a: usize, c: usize| 2 * self.perim[a] + c;
        let mut pidx = vec![usize::MAX; nn];
        for (a, &n) in self.perim.iter().enumerate() {
            pidx[n] = a;
        }
        // ring elements and, per perimeter index, those touching its pad nodes
        let mut ring = Vec::new();
        let mut node_elems: Vec<Vec<usize>> = vec![Vec::new(); p];
        for (e, el) in self.fem.elements.iter().enumerate() {
            if el.nodes.iter().any(|&n| pidx[n] != usize::MAX) {
                let r = ring.len();
                ring.push(e);
                for &n in &el.nodes {
                    if pidx[n] != usize::MAX {
                        node_elems[pidx[n]].push(r);
                    }
                }
            }
        }
        let pad_elems: Vec<Vec<usize>> = (0..p)
            .map(|a| {
                let mut v: Vec<usize> = self.pads[a]
                    .iter()
                    .flat_map(|&(b, _)| node_elems[b].iter().copied())
                    .collect();
                v.sort_unstable();
                v.dedup();
                v
            })
            .collect();
        // tail position of each full DOF; the free perimeter DOFs are the last npf
        let mut tpos = vec![usize::MAX; self.fem.ndof()];
        for (k, &d) in self.factor.tail.iter().enumerate() {
            tpos[d] = k;
        }
        let t = self.factor.tail.len();
        let npf = (0..np)
            .filter(|&g| tpos[dof(g / 2, g % 2)] != usize::MAX)
            .count();
        let n0 = t - npf;
        let l = self.factor.tail_factor();
        let mut y = Mat::<f64>::zeros(t, npf);
        invert_lower_triangular(
            y.as_mut().submatrix_mut(n0, 0, npf, npf),
            l.as_ref().submatrix(n0, n0, npf, npf),
            Par::Seq,
        );
        solve_upper_triangular_in_place(l.as_ref().transpose(), y.as_mut(), Par::Seq);
        // column of perimeter DOF g in y (usize::MAX where grounded)
        let col: Vec<usize> = (0..np)
            .map(|g| match tpos[dof(g / 2, g % 2)] {
                usize::MAX => usize::MAX,
                r => r - n0,
            })
            .collect();
        let mut comp = vec![0.0; np * np];
        for (gc, &k) in col.iter().enumerate() {
            if k == usize::MAX {
                continue;
            }
            for row in 0..np {
                let r = tpos[dof(row / 2, row % 2)];
                if r != usize::MAX {
                    comp[row * np + gc] = y[(r, k)];
                }
            }
        }
        let mut ring_strain = vec![[0.0; 3]; ring.len() * np];
        for (re, &e) in ring.iter().enumerate() {
            let el = &self.fem.elements[e];
            let rows = Fem::element_dofs(el).map(|d| tpos[d]);
            for (gc, &k) in col.iter().enumerate() {
                if k == usize::MAX {
                    continue;
                }
                let mut s = [0.0; 3];
                for (q, &r) in rows.iter().enumerate() {
                    if r != usize::MAX {
                        let u = y[(r, k)];
                        for (sr, br) in s.iter_mut().zip(&el.strain_displacement) {
                            *sr += br[q] * u;
                        }
                    }
                }
                ring_strain[re * np + gc] = s;
            }
        }
        (comp, ring_strain, pad_elems)
    }

    /// Whether direction d points strictly into the part at perimeter index a.
    fn interior(&self, a: usize, d: P2) -> bool {
        let x = self.pos(a);
        let (xn, xp) = (self.pos(self.next[a]), self.pos(self.prev[a]));
        let ang = |v: P2| {
            let u = [xn[0] - x[0], xn[1] - x[1]];
            let c = u[0] * v[1] - u[1] * v[0];
            let s = u[0] * v[0] + u[1] * v[1];
            let t = c.atan2(s);
            if t < 0.0 {
                t + 2.0 * std::f64::consts::PI
            } else {
                t
            }
        };
        let wedge = ang([xp[0] - x[0], xp[1] - x[1]]);
        let t = ang(d);
        let eps = 1e-9;
        t > eps && t < wedge - eps
    }

    /// Whether the ordered pair (i, j) is an admissible grasp.
    pub fn admissible(&self, i: usize, j: usize) -> bool {
        if i == j {
            return false;
        }
        let (xi, xj) = (self.pos(i), self.pos(j));
        let e = [xj[0] - xi[0], xj[1] - xi[1]];
        if e[0].hypot(e[1]) <= 0.0 {
            return false;
        }
        let ne = [-e[0], -e[1]];
        let ok = match self.opts.kind {
            Kind::Contracting => {
                self.interior(i, e)
                    && !self.interior(i, ne)
                    && self.interior(j, ne)
                    && !self.interior(j, e)
            }
            Kind::Expanding => {
                self.interior(i, ne)
                    && !self.interior(i, e)
                    && self.interior(j, e)
                    && !self.interior(j, ne)
            }
        };
        if !ok || !self.opts.check_line {
            return ok;
        }
        self.line_ok(i, j)
    }

    fn line_ok(&self, i: usize, j: usize) -> bool {
        let (xi, xj) = (self.pos(i), self.pos(j));
        let p = self.p();
        for a in 0..p {
            let b = self.next[a];
            if a == i || a == j || b == i || b == j {
                continue;
            }
            if segments_intersect(xi, xj, self.pos(a), self.pos(b)) {
                return false;
            }
        }
        let mid = [0.5 * (xi[0] + xj[0]), 0.5 * (xi[1] + xj[1])];
        let inside = self.inside(mid);
        match self.opts.kind {
            Kind::Contracting => inside,
            Kind::Expanding => !inside,
        }
    }

    /// Whether a point is inside the part (outer loop minus holes).
    pub fn inside(&self, q: P2) -> bool {
        let ring = |l: &Vec<usize>| -> Vec<P2> { l.iter().map(|&a| self.pos(a)).collect() };
        let mut it = self.loops.iter();
        let Some(outer) = it.next() else { return false };
        point_in_polygon(q, &ring(outer)) && it.all(|h| !point_in_polygon(q, &ring(h)))
    }

    fn convex_simple(&self) -> bool {
        if self.loops.len() != 1 {
            return false;
        }
        let l = &self.loops[0];
        l.iter().all(|&a| {
            let (x, n, pr) = (self.pos(a), self.pos(self.next[a]), self.pos(self.prev[a]));
            crate::geom::cross3(pr, x, n) >= -1e-12 * (1.0 + x[0].abs() + x[1].abs())
        })
    }

    fn build_pairs(&mut self) {
        let p = self.p();
        let mut sigma0 = vec![0.0; p * p];
        let mut k = vec![0.0; p * p];
        let mut valid = vec![false; p * p];
        let skip_line = self.convex_simple() && self.opts.kind == Kind::Contracting;
        for i in 0..p {
            for j in 0..p {
                let v = i * p + j;
                let (xi, xj) = (self.pos(i), self.pos(j));
                sigma0[v] = (xj[0] - xi[0]).hypot(xj[1] - xi[1]);
                if j < i {
                    // mirror of (j, i): identical
                    valid[v] = valid[j * p + i];
                    k[v] = k[j * p + i];
                    continue;
                }
                let ok = if skip_line {
                    i != j && {
                        let e = [xj[0] - xi[0], xj[1] - xi[1]];
                        let ne = [-e[0], -e[1]];
                        self.interior(i, e) && self.interior(j, ne)
                    }
                } else {
                    self.admissible(i, j)
                };
                if ok {
                    let c = self.pair_compliance(i, j);
                    if c > 0.0 && c.is_finite() {
                        valid[v] = true;
                        k[v] = 1.0 / c;
                    }
                }
            }
        }
        self.rest_separation = sigma0;
        self.stiffness = k;
        self.valid = valid;
    }

    /// The perimeter index of a jaw point, which must be a boundary node
    /// (within 1e-6 of the mesh's bounding-box diagonal).
    pub fn jaw_node(&self, q: P2) -> Result<usize, DeformError> {
        let a = self.nearest_perimeter(q);
        let x = self.pos(a);
        let distance = (x[0] - q[0]).hypot(x[1] - q[1]);
        if distance <= 1e-6 * crate::geom::bbox_diag(&self.mesh.nodes) {
            Ok(a)
        } else {
            Err(DeformError::OffBoundary {
                point: q,
                nearest: x,
                distance,
            })
        }
    }

    /// Snaps a point to the nearest perimeter index.
    pub fn nearest_perimeter(&self, q: P2) -> usize {
        (0..self.p())
            .min_by(|&a, &b| {
                let (x, y) = (self.pos(a), self.pos(b));
                let da = (x[0] - q[0]).powi(2) + (x[1] - q[1]).powi(2);
                let db = (y[0] - q[0]).powi(2) + (y[1] - q[1]).powi(2);
                da.partial_cmp(&db).unwrap_or(std::cmp::Ordering::Equal)
            })
            .unwrap_or(0)
    }
}

/// Bytes as GB with three significant digits.
/// The bytes a model takes, for p perimeter nodes and t trailing DOFs: the
/// dense parts (the trailing block of the factor and its inverse, 2·8t²; the
/// perimeter compliance, 8·(2p)²; the ring strains, about 2p ring elements ×
/// 2p loads × 24; the pair tables, 17p²) and half as much again for the
/// sparse factor and the rest (measured: 0.29 GB and 1.13 GB peak RSS for
/// estimates of 0.32 GB and 1.26 GB, foam block at h = 0.1 and 0.05).
pub fn model_bytes(p: usize, t: usize) -> u64 {
    let (p, t) = (p as u64, t as u64);
    let dense = (16 * t * t)
        .saturating_add(32 * p * p)
        .saturating_add(96 * p * p)
        .saturating_add(17 * p * p);
    dense.saturating_add(dense / 2)
}

/// [`model_bytes`] of the model of `mesh`, from its boundary and the nodes
/// that share a triangle with it, and its perimeter node count; cheap, so
/// that a caller can refuse a mesh before any work.
pub fn mesh_bytes(mesh: &Mesh) -> Result<(u64, usize), MeshError> {
    let loops = mesh.boundary_loops()?;
    let mut on = vec![0u8; mesh.nodes.len()];
    for &n in loops.iter().flatten() {
        on[n] = 2;
    }
    let p = loops.iter().map(Vec::len).sum::<usize>();
    let mut ring = 0;
    for t in &mesh.tris {
        if t.iter().any(|&n| on[n] == 2) {
            for &n in t {
                if on[n] == 0 {
                    on[n] = 1;
                    ring += 1;
                }
            }
        }
    }
    Ok((model_bytes(p, 2 * (p + ring)), p))
}

/// The DOFs eliminated last: those of the nodes sharing an element with a
/// perimeter node (Q), then the perimeter DOFs in perimeter order (P).
fn ring_tail(fem: &Fem, perim: &[usize], nn: usize) -> Vec<usize> {
    let mut on_perim = vec![false; nn];
    for &n in perim {
        on_perim[n] = true;
    }
    let mut in_q = vec![false; nn];
    let mut q = Vec::new();
    for el in &fem.elements {
        if el.nodes.iter().any(|&n| on_perim[n]) {
            for &n in &el.nodes {
                if !on_perim[n] && !in_q[n] {
                    in_q[n] = true;
                    q.push(n);
                }
            }
        }
    }
    q.iter()
        .chain(perim)
        .flat_map(|&n| [2 * n, 2 * n + 1])
        .collect()
}

/// Result of [`Model::optimum_all_pairs`].
#[derive(Debug, Clone, Default)]
pub struct AllPairs {
    /// The best pair's data and exact optimum.
    pub best: Option<(PairData, Optimum)>,
    /// Pairs considered (unordered, admissible).
    pub pairs: usize,
    /// Grid intervals used for the bounds.
    pub samples: usize,
    /// Pairs solved exactly.
    pub exact_solved: usize,
    /// Pairs whose grid bound was refined by a kinetic sweep with the strain
    /// lower bound (no FEM solve).
    pub swept: usize,
    /// Every unsolved pair's bound is below the best exact value.
    pub certified: bool,
    /// The largest bound among the pairs not solved.
    pub next_bound: f64,
}

/// Per-vertex state of a single-source bottleneck search, kept across the
/// searches of one sweep: only the entries a search touched are reset, so a
/// search costs what it visits, not the graph size.
#[derive(Default)]
struct SweepWork {
    best: Vec<(f64, f64)>,
    crit: Vec<u32>,
    parent: Vec<u32>,
    done: Vec<bool>,
    mark: Vec<u8>,
    touched: Vec<usize>,
    popped: Vec<usize>,
}

impl SweepWork {
    fn reset(&mut self, n: usize) {
        if self.best.len() != n {
            *self = SweepWork {
                best: vec![(f64::INFINITY, 0.0); n],
                crit: vec![u32::MAX; n],
                parent: vec![u32::MAX; n],
                done: vec![false; n],
                mark: vec![0; n],
                ..SweepWork::default()
            };
            return;
        }
        for &v in &self.touched {
            self.best[v] = (f64::INFINITY, 0.0);
            self.crit[v] = u32::MAX;
            self.parent[v] = u32::MAX;
            self.done[v] = false;
        }
        self.touched.clear();
        self.popped.clear();
    }

    fn set(&mut self, v: usize, best: (f64, f64), crit: u32, parent: u32) {
        if self.best[v].0 == f64::INFINITY {
            self.touched.push(v);
        }
        self.best[v] = best;
        self.crit[v] = crit;
        self.parent[v] = parent;
    }
}

struct Step {
    line: (f64, f64),
    critical: usize,
    path: Vec<usize>,
    cset: Vec<usize>,
    boundary: Vec<usize>,
}
