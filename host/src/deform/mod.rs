//! Two-jaw deform closure (Gopalakrishnan & Goldberg; ALGORITHMS.md §6, §8.1).
//!
//! * One sparse Cholesky factorization of the grounded stiffness, with the
//!   perimeter and its neighbouring nodes eliminated last, gives the perimeter
//!   compliance C_pp from the dense trailing block (their Schur complement);
//!   every pair's effective stiffness is then k_ij = 1 / (b_ijᵀ C_pp b_ij) in
//!   O(1) (O(pad²) with pads).
//! * The contact graph has a vertex per ordered pair of perimeter nodes and an
//!   edge where one jaw moves to an adjacent perimeter node (optionally both:
//!   8-neighbourhood). Vertex energy U(v, σ) = ½ k_v (σ0_v − σ)₊² (contracting)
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
pub mod grasp;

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

/// Options of the deform-closure model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Grasp kind.
    pub kind: Kind,
    /// Jaw pad width (arc length along the boundary); None = point jaws.
    pub pad: Option<f64>,
    /// Allow simultaneous moves of both jaws (8-neighbourhood).
    pub eight: bool,
    /// Exclude pairs whose jaw line leaves the part (contracting) or passes
    /// through material (expanding).
    pub check_line: bool,
    /// Evaluate the elastic limit on strain averaged (area-weighted) over the
    /// elements whose centroids lie within this radius of each element's
    /// centroid (None: element strain). Makes s_max mesh-independent where the
    /// strain is singular (point loads, re-entrant corners).
    pub strain_radius: Option<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            kind: Kind::Contracting,
            pad: None,
            eight: false,
            check_line: true,
            strain_radius: None,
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
    pub comp: Vec<f64>,
    /// Pair table: undeformed distance σ0 of ordered pair v = i·p + j.
    pub sigma0: Vec<f64>,
    /// Pair table: effective stiffness k_v (0 where invalid).
    pub k: Vec<f64>,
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
    /// Vertex index v0 = i·p + j.
    pub v: usize,
    /// Undeformed distance σ0.
    pub sigma0: f64,
    /// Effective stiffness k.
    pub k: f64,
    /// Largest absolute principal strain per unit compression.
    pub s_max: f64,
    /// Compression at the elastic limit c_L = e_L / s_max.
    pub c_l: f64,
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
    /// U_A(σ).
    pub u_a: f64,
    /// U_L(σ).
    pub u_l: f64,
    /// Q(σ) = min(U_A, U_L).
    pub q: f64,
}

/// An optimum over σ.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Optimum {
    /// σ*.
    pub sigma: f64,
    /// Q(σ*).
    pub quality: f64,
    /// U_A(σ*).
    pub u_a: f64,
    /// U_L(σ*).
    pub u_l: f64,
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
}

impl std::fmt::Display for DeformError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DeformError::Material(e) => write!(f, "{e}"),
            DeformError::Mesh(e) => write!(f, "{e}"),
            DeformError::Fem(e) => write!(f, "{e}"),
            DeformError::PadWidth(_) => f.write_str("--pad: width must be a positive number"),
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
            comp: Vec::new(),
            sigma0: Vec::new(),
            k: Vec::new(),
            valid: Vec::new(),
            ring_strain: Vec::new(),
            pad_elems: Vec::new(),
        };
        m.pads = m.make_pads(opts.pad)?;
        let t1 = std::time::Instant::now();
        let c1 = cpu_seconds();
        let (comp, ring_strain, pad_elems) = m.perimeter_compliance();
        m.comp = comp;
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
                        for (sr, br) in s.iter_mut().zip(&el.b) {
                            *sr += br[q] * u;
                        }
                    }
                }
                ring_strain[re * np + gc] = s;
            }
        }
        (comp, ring_strain, pad_elems)
    }

    /// A lower bound on the largest strain per unit compression of pair v: the
    /// exact strain of the elements touching the two pads.
    pub fn s_max_lower_bound(&self, v: usize) -> f64 {
        if self.opts.strain_radius.is_some_and(|r| r > 0.0) {
            // averaged strain: no cheap bound from the contact elements
            return 0.0;
        }
        let p = self.p();
        let np = 2 * p;
        let (i, j) = (v / p, v % p);
        let b = self.pair_load(i, j);
        let mut best = 0.0f64;
        for &re in self.pad_elems[i].iter().chain(self.pad_elems[j].iter()) {
            let mut s = [0.0; 3];
            for &(a, c, val) in &b {
                let r = self.ring_strain[re * np + 2 * a + c];
                for q in 0..3 {
                    s[q] += val * r[q];
                }
            }
            best = best.max(self.k[v] * max_abs_principal(s));
        }
        best
    }

    /// The optimal (pair, σ) over all admissible pairs (one of each mirror
    /// pair). Branch and bound: `samples` super-source bottleneck passes on a
    /// σ grid give, for every pair, a rigorous upper bound on max_σ Q (U_A and U
    /// are monotone in σ, so on a grid interval U_A ≤ B(left) − U(right), and
    /// U_A = 0 on intervals where the pair cannot be a strict local minimum;
    /// U_L is bounded with the strain lower bound of
    /// [`Model::s_max_lower_bound`]). In decreasing bound order each pair's
    /// bound is then refined by the kinetic sweep with that strain bound (no
    /// FEM solve); pairs still above the best are solved exactly (one FEM
    /// solve for the strain, a kinetic sweep for σ) until the best exact value
    /// beats every remaining bound (`certified`), or `max_exact` pairs were
    /// solved.
    pub fn optimum_all_pairs(
        &self,
        samples: usize,
        max_exact: usize,
        mut progress: impl FnMut(&str, usize, usize),
    ) -> AllPairs {
        let p = self.p();
        let e_l = self.elastic_limit;
        let cands: Vec<usize> = (0..p * p)
            .filter(|&v| self.valid[v] && v / p < v % p)
            .collect();
        let c_ub: Vec<f64> = cands
            .iter()
            .map(|&v| {
                let s = self.s_max_lower_bound(v);
                if s > 0.0 { e_l / s } else { f64::INFINITY }
            })
            .collect();
        let mut t_lo = f64::INFINITY;
        let mut t_hi = f64::NEG_INFINITY;
        for (x, &v) in cands.iter().enumerate() {
            let s0 = self.s0(v);
            let mut lo = s0 - c_ub[x];
            if self.opts.kind == Kind::Contracting {
                lo = lo.max(0.0);
            }
            t_lo = t_lo.min(lo);
            t_hi = t_hi.max(s0);
        }
        let n = samples.max(2);
        let mut ub = vec![0.0f64; cands.len()];
        if cands.is_empty() || !t_lo.is_finite() {
            return AllPairs::default();
        }
        let delta = (t_hi - t_lo) / n as f64;
        for s in 0..n {
            progress("bounds", s, n);
            let (ta, tb) = (t_lo + s as f64 * delta, t_lo + (s + 1) as f64 * delta);
            let b = self.bottleneck_all_t(ta);
            for (x, &v) in cands.iter().enumerate() {
                let s0 = self.s0(v);
                let dlo = s0 - c_ub[x];
                if tb < dlo || ta >= s0 || !self.may_be_local_min(v, ta.max(dlo), tb.min(s0)) {
                    continue;
                }
                let ua = b[v] - self.energy_t(v, tb);
                let c = s0 - tb.min(s0);
                let ul = 0.5 * self.k[v] * (c_ub[x] * c_ub[x] - c * c);
                let h = ua.min(ul);
                if h > ub[x] {
                    ub[x] = h;
                }
            }
        }
        let mut order: Vec<usize> = (0..cands.len()).collect();
        order.sort_by(|&a, &b| {
            ub[b]
                .partial_cmp(&ub[a])
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut out = AllPairs {
            samples: n,
            pairs: cands.len(),
            ..AllPairs::default()
        };
        let mut best_q = 0.0f64;
        let mut certified = true;
        // largest sweep bound among the pairs it excluded
        let mut swept_bound = 0.0f64;
        for &x in &order {
            if ub[x] <= best_q * (1.0 + 1e-12) || ub[x] <= 0.0 {
                out.next_bound = ub[x];
                break;
            }
            let v = cands[x];
            if c_ub[x].is_finite() {
                // exact sweep with c_ub ≥ c_L in place of c_L: U_A is exact and
                // U_L, and the σ range, can only grow, so its optimum bounds the
                // pair's Q without the FEM solve for s_max
                let bound = PairData {
                    v,
                    sigma0: self.sigma0[v],
                    k: self.k[v],
                    s_max: e_l / c_ub[x],
                    c_l: c_ub[x],
                    u_unit: Vec::new(),
                    s_max_element: 0,
                };
                let q = self.optimum_exact(&bound).quality;
                out.swept += 1;
                if q <= best_q * (1.0 + 1e-12) {
                    swept_bound = swept_bound.max(q);
                    continue;
                }
            }
            if out.exact_solved >= max_exact {
                certified = false;
                out.next_bound = ub[x];
                break;
            }
            progress("exact", out.exact_solved, max_exact.min(order.len()));
            let Ok(d) = self.pair_data(v) else { continue };
            let o = self.optimum_exact(&d);
            out.exact_solved += 1;
            if o.quality > best_q || out.best.is_none() {
                best_q = o.quality.max(best_q);
                out.best = Some((d, o));
            }
        }
        out.certified = certified;
        out.next_bound = out.next_bound.max(swept_bound);
        out
    }

    /// Whether v can be a strict local minimum of U somewhere in [a, b]
    /// (b ≤ σ0'_v). On that interval g_v = √(2U_v) is linear and every
    /// neighbour's g_w is convex, so g_w − g_v is convex: a neighbour with
    /// U_w ≤ U_v at both ends has U_w ≤ U_v throughout, and v is no strict
    /// minimum anywhere in [a, b] (then U_A = 0 there).
    fn may_be_local_min(&self, v: usize, a: f64, b: f64) -> bool {
        let mut nb = Vec::with_capacity(8);
        self.neighbours(v, &mut nb);
        let (ua, ub) = (self.energy_t(v, a), self.energy_t(v, b));
        !nb.iter()
            .any(|&w| self.energy_t(w, a) <= ua && self.energy_t(w, b) <= ub)
    }

    /// The pair load b_ij as (perimeter index, direction component, value) entries.
    pub fn pair_load(&self, i: usize, j: usize) -> Vec<(usize, usize, f64)> {
        let (xi, xj) = (self.pos(i), self.pos(j));
        let d = (xj[0] - xi[0]).hypot(xj[1] - xi[1]);
        let e = [(xj[0] - xi[0]) / d, (xj[1] - xi[1]) / d];
        let mut b = Vec::new();
        for &(a, w) in &self.pads[i] {
            b.push((a, 0, -w * e[0]));
            b.push((a, 1, -w * e[1]));
        }
        for &(a, w) in &self.pads[j] {
            b.push((a, 0, w * e[0]));
            b.push((a, 1, w * e[1]));
        }
        b
    }

    /// c_ij = b_ijᵀ C_pp b_ij.
    pub fn pair_compliance(&self, i: usize, j: usize) -> f64 {
        let np = 2 * self.p();
        let b = self.pair_load(i, j);
        let mut s = 0.0;
        for &(a, ca, va) in &b {
            let row = (2 * a + ca) * np;
            for &(bb, cb, vb) in &b {
                s += va * vb * self.comp[row + 2 * bb + cb];
            }
        }
        s
    }

    /// The full nodal load vector of pair (i, j).
    pub fn pair_load_full(&self, i: usize, j: usize) -> Vec<f64> {
        let mut f = vec![0.0; self.fem.ndof()];
        for (a, c, v) in self.pair_load(i, j) {
            f[2 * self.perim[a] + c] += v;
        }
        f
    }

    /// c_ij by one FEM solve (the per-pair method).
    pub fn pair_compliance_solve(&self, i: usize, j: usize) -> f64 {
        let f = self.pair_load_full(i, j);
        let u = self.factor.solve(&f);
        f.iter().zip(&u).map(|(a, b)| a * b).sum()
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
        self.sigma0 = sigma0;
        self.k = k;
        self.valid = valid;
    }

    /// Recomputes every admissible pair's stiffness by one FEM solve per
    /// unordered pair (the paper's method). Returns the k table.
    pub fn per_pair_stiffness(&self, mut progress: impl FnMut(usize, usize)) -> Vec<f64> {
        let p = self.p();
        let mut k = vec![0.0; p * p];
        let total = p * (p - 1) / 2;
        let mut done = 0;
        for i in 0..p {
            for j in i + 1..p {
                if self.valid[i * p + j] {
                    let c = self.pair_compliance_solve(i, j);
                    k[i * p + j] = 1.0 / c;
                    k[j * p + i] = 1.0 / c;
                }
                done += 1;
                if done % 1024 == 0 {
                    progress(done, total);
                }
            }
        }
        k
    }

    /// Internal separation t of σ (t = σ contracting, −σ expanding).
    pub fn to_t(&self, sigma: f64) -> f64 {
        match self.opts.kind {
            Kind::Contracting => sigma,
            Kind::Expanding => -sigma,
        }
    }
    /// σ of an internal separation t.
    pub fn to_sigma(&self, t: f64) -> f64 {
        self.to_t(t)
    }
    /// Internal σ0' of vertex v.
    #[inline]
    pub fn s0(&self, v: usize) -> f64 {
        match self.opts.kind {
            Kind::Contracting => self.sigma0[v],
            Kind::Expanding => -self.sigma0[v],
        }
    }

    /// Vertex energy U(v) at internal separation t.
    #[inline]
    pub fn energy_t(&self, v: usize, t: f64) -> f64 {
        let c = (self.s0(v) - t).max(0.0);
        0.5 * self.k[v] * c * c
    }

    /// Vertex energy at separation σ.
    pub fn energy(&self, v: usize, sigma: f64) -> f64 {
        self.energy_t(v, self.to_t(sigma))
    }

    /// Neighbours of vertex v in the contact graph (admissible ones only).
    #[inline]
    pub fn neighbours(&self, v: usize, out: &mut Vec<usize>) {
        out.clear();
        let p = self.p();
        let (i, j) = (v / p, v % p);
        let (ni, pi, nj, pj) = (self.next[i], self.prev[i], self.next[j], self.prev[j]);
        let mut push = |a: usize, b: usize| {
            let w = a * p + b;
            if self.valid[w] {
                out.push(w);
            }
        };
        push(ni, j);
        push(pi, j);
        push(i, nj);
        push(i, pj);
        if self.opts.eight {
            push(ni, nj);
            push(ni, pj);
            push(pi, nj);
            push(pi, pj);
        }
    }

    /// Whether v is a strict local minimum of U among its neighbours at t.
    /// (At zero energy the start pair counts as a minimum when every neighbour
    /// has positive energy: the jaws touch without squeezing and the part is
    /// caged by its shape, as in V-notches; U_A is then the left limit at σ0.)
    pub fn strict_local_min_t(&self, v: usize, t: f64) -> bool {
        let u0 = self.energy_t(v, t);
        let mut nb = Vec::with_capacity(8);
        self.neighbours(v, &mut nb);
        nb.iter().all(|&w| self.energy_t(w, t) > u0)
    }

    /// Bottleneck values B(v) for every vertex at internal t, by one Dijkstra
    /// from the super-source of all release vertices (∞ where none is reachable).
    pub fn bottleneck_all_t(&self, t: f64) -> Vec<f64> {
        let n = self.valid.len();
        let mut best = vec![f64::INFINITY; n];
        let mut done = vec![false; n];
        let mut heap = BinaryHeap::new();
        for (v, b) in best.iter_mut().enumerate() {
            if self.valid[v] && self.s0(v) <= t {
                *b = 0.0;
                heap.push(Reverse((0u64, v as u32)));
            }
        }
        let mut nb = Vec::with_capacity(8);
        while let Some(Reverse((_, v))) = heap.pop() {
            let v = v as usize;
            if done[v] {
                continue;
            }
            done[v] = true;
            let c = best[v];
            self.neighbours(v, &mut nb);
            for &w in &nb {
                if done[w] {
                    continue;
                }
                let cw = c.max(self.energy_t(w, t));
                if cw < best[w] {
                    best[w] = cw;
                    heap.push(Reverse((fkey(cw), w as u32)));
                }
            }
        }
        best
    }

    /// U_A for every vertex at internal t from one super-source pass (0 where
    /// the vertex is not a strict local minimum or already released).
    pub fn u_a_all_t(&self, t: f64) -> Vec<f64> {
        let b = self.bottleneck_all_t(t);
        (0..b.len())
            .map(|v| {
                if self.valid[v] && self.strict_local_min_t(v, t) {
                    b[v] - self.energy_t(v, t)
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// Bottleneck value from one start vertex at internal t (single-source,
    /// stops at the first release vertex).
    pub fn bottleneck_from_t(&self, v0: usize, t: f64) -> f64 {
        self.sweep_step(v0, t, false, &mut SweepWork::default())
            .map_or(f64::INFINITY, |s| {
                let g = s.line.0 - s.line.1 * t;
                0.5 * g.max(0.0).powi(2)
            })
    }

    /// U_A(v0) at internal t (single-source).
    pub fn u_a_t(&self, v0: usize, t: f64) -> f64 {
        if !self.valid[v0] || !self.strict_local_min_t(v0, t) {
            return 0.0;
        }
        let b = self.bottleneck_from_t(v0, t);
        b - self.energy_t(v0, t)
    }

    /// One lexicographic single-source bottleneck search at t⁺ (just above t):
    /// keys (g_v(t), −√k_v) with g_v(t) = √k_v (σ0'_v − t). Returns the
    /// critical line, the path's vertices and the strictly-below set C with its
    /// boundary ∂C. None if no release vertex is reachable (caged).
    fn sweep_step(&self, v0: usize, t: f64, want_sets: bool, ws: &mut SweepWork) -> Option<Step> {
        let n = self.valid.len();
        ws.reset(n);
        let line = |v: usize| {
            let b = self.k[v].sqrt();
            (b * self.s0(v), b)
        };
        // key at t+: released (s0 <= t) → minimal
        let key = |v: usize| -> (f64, f64) {
            if self.s0(v) <= t {
                (f64::NEG_INFINITY, 0.0)
            } else {
                let (a, b) = line(v);
                (a - b * t, -b)
            }
        };
        let lt = |x: (f64, f64), y: (f64, f64)| x.0 < y.0 || (x.0 == y.0 && x.1 < y.1);
        let kmax = |x: (f64, f64), y: (f64, f64)| if lt(x, y) { y } else { x };
        // heap key: lexicographic (g, −√k, vertex); keys are never NaN
        #[derive(PartialEq)]
        struct K(f64, f64, u32);
        impl Eq for K {}
        impl PartialOrd for K {
            fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(o))
            }
        }
        impl Ord for K {
            fn cmp(&self, o: &Self) -> std::cmp::Ordering {
                (self.0, self.1, self.2)
                    .partial_cmp(&(o.0, o.1, o.2))
                    .unwrap_or(std::cmp::Ordering::Equal)
            }
        }
        let mut heap = BinaryHeap::new();
        ws.set(v0, key(v0), v0 as u32, u32::MAX);
        heap.push(Reverse(K(ws.best[v0].0, ws.best[v0].1, v0 as u32)));
        let mut nb = Vec::with_capacity(8);
        while let Some(Reverse(K(_, _, v))) = heap.pop() {
            let v = v as usize;
            if ws.done[v] {
                continue;
            }
            ws.done[v] = true;
            if self.s0(v) <= t && v != v0 {
                // reached release: path = parents from v
                let c = ws.crit[v] as usize;
                let mut path = Vec::new();
                let mut x = ws.parent[v];
                while x != u32::MAX {
                    path.push(x as usize);
                    x = ws.parent[x as usize];
                }
                let (cset, boundary) = if want_sets {
                    let bkey = ws.best[v];
                    let cset: Vec<usize> = ws
                        .popped
                        .iter()
                        .copied()
                        .filter(|&u| lt(ws.best[u], bkey))
                        .collect();
                    // mark: 1 = in C, 2 = already in ∂C
                    for &u in &cset {
                        ws.mark[u] = 1;
                    }
                    let mut bd = Vec::new();
                    for &u in &cset {
                        self.neighbours(u, &mut nb);
                        for &w in &nb {
                            if ws.mark[w] == 0 {
                                ws.mark[w] = 2;
                                bd.push(w);
                            }
                        }
                    }
                    for &u in cset.iter().chain(&bd) {
                        ws.mark[u] = 0;
                    }
                    (cset, bd)
                } else {
                    (Vec::new(), Vec::new())
                };
                return Some(Step {
                    line: line(c),
                    critical: c,
                    path,
                    cset,
                    boundary,
                });
            }
            ws.popped.push(v);
            self.neighbours(v, &mut nb);
            for &w in &nb {
                if ws.done[w] {
                    continue;
                }
                let kw = key(w);
                let cw = kmax(ws.best[v], kw);
                if lt(cw, ws.best[w]) {
                    let cr = if lt(ws.best[v], kw) {
                        w as u32
                    } else {
                        ws.crit[v]
                    };
                    ws.set(w, cw, cr, v as u32);
                    heap.push(Reverse(K(cw.0, cw.1, w as u32)));
                }
            }
        }
        None
    }

    /// Per-pair data of start vertex v: stiffness and strain per unit compression
    /// (one FEM solve).
    pub fn pair_data(&self, v: usize) -> Result<PairData, DeformError> {
        let p = self.p();
        if v >= p * p || !self.valid[v] {
            return Err(DeformError::NotAdmissible(v / p.max(1), v % p.max(1)));
        }
        let (i, j) = (v / p, v % p);
        let f = self.pair_load_full(i, j);
        let mut u = self.factor.solve(&f);
        let k = self.k[v];
        // unit compression: force k gives relative displacement 1 along the jaw line
        let sign = match self.opts.kind {
            Kind::Contracting => 1.0,
            Kind::Expanding => -1.0,
        };
        for x in &mut u {
            *x *= sign * k;
        }
        let strains = self.fem.strains(&u);
        let strains = match self.opts.strain_radius {
            Some(r) if r > 0.0 => self.averaged(&strains, r),
            _ => strains,
        };
        let (mut s_max, mut arg) = (0.0, 0);
        for (e, st) in strains.iter().enumerate() {
            let s = max_abs_principal(*st);
            if s > s_max {
                s_max = s;
                arg = e;
            }
        }
        Ok(PairData {
            v,
            sigma0: self.sigma0[v],
            k,
            s_max,
            c_l: self.elastic_limit / s_max,
            u_unit: u,
            s_max_element: arg,
        })
    }

    /// Area-weighted average strain over the elements whose centroids lie
    /// within r of each element's centroid.
    pub fn averaged(&self, strains: &[[f64; 3]], r: f64) -> Vec<[f64; 3]> {
        let els = &self.fem.elements;
        let cen: Vec<P2> = els
            .iter()
            .map(|e| {
                let p = e.nodes.map(|n| self.mesh.nodes[n]);
                [
                    (p[0][0] + p[1][0] + p[2][0]) / 3.0,
                    (p[0][1] + p[1][1] + p[2][1]) / 3.0,
                ]
            })
            .collect();
        let cell = |p: P2| ((p[0] / r).floor() as i64, (p[1] / r).floor() as i64);
        let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> =
            std::collections::HashMap::new();
        for (e, c) in cen.iter().enumerate() {
            grid.entry(cell(*c)).or_default().push(e);
        }
        let r2 = r * r;
        cen.iter()
            .map(|c| {
                let (cx, cy) = cell(*c);
                let (mut acc, mut w) = ([0.0; 3], 0.0);
                for gx in cx - 1..=cx + 1 {
                    for gy in cy - 1..=cy + 1 {
                        if let Some(list) = grid.get(&(gx, gy)) {
                            for &f in list {
                                let d = [cen[f][0] - c[0], cen[f][1] - c[1]];
                                if d[0] * d[0] + d[1] * d[1] <= r2 {
                                    let a = els[f].area;
                                    for q in 0..3 {
                                        acc[q] += a * strains[f][q];
                                    }
                                    w += a;
                                }
                            }
                        }
                    }
                }
                [acc[0] / w, acc[1] / w, acc[2] / w]
            })
            .collect()
    }

    /// U_L at internal t for pair data d.
    pub fn u_l_t(&self, d: &PairData, t: f64) -> f64 {
        let c = self.s0(d.v) - t;
        if c < -1e-300 || c > d.c_l {
            // beyond σ0 U_L is taken at the undeformed state; below σ_L it is 0
            if c > d.c_l {
                return 0.0;
            }
            return 0.5 * d.k * d.c_l * d.c_l;
        }
        0.5 * d.k * (d.c_l * d.c_l - c * c)
    }

    /// U_A, U_L and Q at separation σ for pair d.
    pub fn at(&self, d: &PairData, sigma: f64) -> AtSigma {
        let t = self.to_t(sigma);
        let c = self.s0(d.v) - t;
        let u_a = self.u_a_t(d.v, t);
        let u_l = self.u_l_t(d, t);
        let q = if c < 0.0 || c > d.c_l {
            0.0
        } else {
            u_a.min(u_l)
        };
        AtSigma { sigma, u_a, u_l, q }
    }

    /// The internal t range [t_lo, t_hi] over which Q is maximized for pair d.
    pub fn t_range(&self, d: &PairData) -> (f64, f64) {
        let hi = self.s0(d.v);
        let mut lo = hi - d.c_l;
        if self.opts.kind == Kind::Contracting {
            lo = lo.max(0.0);
        }
        (lo, hi)
    }

    /// Samples of (σ, U_A, U_L, Q) at n evenly spaced separations in the range.
    pub fn curve(&self, d: &PairData, n: usize) -> Vec<AtSigma> {
        let (lo, hi) = self.t_range(d);
        let n = n.max(2);
        (0..n)
            .map(|s| {
                let t = lo + (hi - lo) * s as f64 / (n - 1) as f64;
                self.at(d, self.to_sigma(t))
            })
            .collect()
    }

    /// Sampled optimum over `n` evenly spaced separations (spacing Δ), with the
    /// paper's error bound Δ·max_v(σ0_v k_v) and the tighter Δ·max_v k_v(σ0'_v − t_lo)₊.
    pub fn optimum_sampled(&self, d: &PairData, n: usize) -> (Optimum, f64, f64, f64) {
        let c = self.curve(d, n);
        let (lo, hi) = self.t_range(d);
        let delta = (hi - lo) / (n.max(2) - 1) as f64;
        let best = c
            .iter()
            .copied()
            .fold(None::<AtSigma>, |b, x| match b {
                Some(b) if b.q >= x.q => Some(b),
                _ => Some(x),
            })
            .unwrap_or(AtSigma {
                sigma: self.to_sigma(hi),
                u_a: 0.0,
                u_l: 0.0,
                q: 0.0,
            });
        let (mut lp, mut lt) = (0.0f64, 0.0f64);
        for v in 0..self.valid.len() {
            if self.valid[v] {
                lp = lp.max(self.sigma0[v] * self.k[v]);
                lt = lt.max(self.k[v] * (self.s0(v) - lo).max(0.0));
            }
        }
        let lt = lt.max(d.k * d.c_l);
        (
            Optimum {
                sigma: best.sigma,
                quality: best.q,
                u_a: best.u_a,
                u_l: best.u_l,
                evaluations: n,
            },
            delta,
            delta * lp,
            delta * lt,
        )
    }

    /// Exact optimum of Q over σ for pair d by a kinetic sweep over the
    /// piecewise-quadratic pieces of U_A (ALGORITHMS.md §6.7, §8.1.3).
    pub fn optimum_exact(&self, d: &PairData) -> Optimum {
        let (lo, hi) = self.t_range(d);
        let v0 = d.v;
        let b0 = self.k[v0].sqrt();
        let a0 = b0 * self.s0(v0);
        let kc = d.k * d.c_l * d.c_l;
        let q_at = |t: f64, line: (f64, f64), local: bool| -> (f64, f64, f64) {
            let g = (line.0 - line.1 * t).max(0.0);
            let g0 = (a0 - b0 * t).max(0.0);
            let ua = if local {
                (0.5 * g * g - 0.5 * g0 * g0).max(0.0)
            } else {
                0.0
            };
            let c = self.s0(v0) - t;
            let ul = (0.5 * (kc - d.k * c * c)).max(0.0);
            (ua.min(ul), ua, ul)
        };
        let mut best = Optimum {
            sigma: self.to_sigma(hi),
            quality: 0.0,
            u_a: 0.0,
            u_l: self.u_l_t(d, hi),
            evaluations: 0,
        };
        let mut t = lo;
        let mut nbr = Vec::new();
        let mut ws = SweepWork::default();
        self.neighbours(v0, &mut nbr);
        let scale = 1e-12 * (1.0 + hi.abs() + lo.abs());
        let mut pieces = 0usize;
        while t < hi {
            pieces += 1;
            let Some(step) = self.sweep_step(v0, t, true, &mut ws) else {
                // caged until the next vertex is released: U_A = ∞, Q = U_L,
                // largest at the end of the stretch
                let mut tn = hi;
                for v in 0..self.valid.len() {
                    let s = self.s0(v);
                    if self.valid[v] && s > t + scale && s < tn {
                        tn = s;
                    }
                }
                let ul = self.u_l_t(d, tn);
                if ul > best.quality {
                    best = Optimum {
                        sigma: self.to_sigma(tn),
                        quality: ul,
                        u_a: f64::INFINITY,
                        u_l: ul,
                        evaluations: 0,
                    };
                }
                t = tn;
                continue;
            };
            let (a, b) = step.line;
            let cross_after = |w: usize, rising: bool| -> Option<f64> {
                // when does line w cross the critical line after t, in the bad direction?
                let bw = self.k[w].sqrt();
                let aw = bw * self.s0(w);
                let db = bw - b;
                if rising && db >= 0.0 || !rising && db <= 0.0 {
                    return None;
                }
                let x = (aw - a) / db;
                (x > t + scale).then_some(x)
            };
            let mut tn = hi;
            for &w in &step.path {
                if w != step.critical
                    && let Some(x) = cross_after(w, true)
                {
                    tn = tn.min(x);
                }
            }
            for &w in &step.boundary {
                if w != step.critical
                    && let Some(x) = cross_after(w, false)
                {
                    tn = tn.min(x);
                }
            }
            for &w in &step.cset {
                let s = self.s0(w);
                if s > t + scale {
                    tn = tn.min(s);
                }
            }
            for &w in &nbr {
                // local-minimum status of v0 changes where a neighbour crosses line 0
                let bw = self.k[w].sqrt();
                let aw = bw * self.s0(w);
                if (bw - b0).abs() > 0.0 {
                    let x = (aw - a0) / (bw - b0);
                    if x > t + scale {
                        tn = tn.min(x);
                    }
                }
                let s = self.s0(w);
                if s > t + scale {
                    tn = tn.min(s);
                }
            }
            let tn = tn.min(hi).max(t + scale);
            let mid = 0.5 * (t + tn);
            let local = self.strict_local_min_t(v0, mid);
            // candidates on [t, tn]
            let mut cands = vec![t, tn];
            let (ks, k0) = (b * b, b0 * b0);
            if (ks - k0).abs() > 0.0 {
                cands.push((ks * (a / b) - k0 * (a0 / b0)) / (ks - k0));
            }
            if b > 0.0 {
                cands.push((a - (k0).sqrt() * d.c_l) / b);
            }
            for &c in &cands {
                if c >= t && c <= tn {
                    let (q, ua, ul) = q_at(c, step.line, local);
                    if q > best.quality {
                        best = Optimum {
                            sigma: self.to_sigma(c),
                            quality: q,
                            u_a: ua,
                            u_l: ul,
                            evaluations: 0,
                        };
                    }
                }
            }
            t = tn;
        }
        best.evaluations = pieces;
        best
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
