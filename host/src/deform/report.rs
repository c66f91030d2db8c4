//! The report of `fixel deform` as a library call: [`deform`] takes a part
//! and a [`Request`] and gives the typed [`Report`] (the fields the CLI's
//! `--json` prints) with the solved grasp, for pictures.

use crate::deform::grasp::{
    Checked, DEFAULT_MAX_EXACT, DEFAULT_SAMPLES, Jaws, Refined, Rejected, Solved, Verdict,
    grasp_checked,
};
use crate::deform::{AtSigma, DeformError, Graph, Kind, Options, SetupTimes};
use crate::fem::mesh::Mesh;
use crate::geom::P2;
use crate::part::{Material, PartFile};
use serde::Serialize;
use std::time::Instant;

/// What to compute for a part, beyond the [`Options`] of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// The model's options (kind, pad, graph, strain radius, memory limit).
    pub options: Options,
    /// The jaw points (snapped to the nearest perimeter nodes); `None`
    /// searches every admissible pair.
    pub pair: Option<[P2; 2]>,
    /// Report U_A, U_L and Q at these separations.
    pub at: Vec<f64>,
    /// Samples of the σ curve to report.
    pub curve: usize,
    /// Samples of the uniform σ grid (sampled optimum, all-pairs bounds).
    pub samples: usize,
    /// Largest number of pairs solved exactly in the all-pairs search.
    pub max_exact: usize,
    /// Recompute every pair's stiffness with one FEM solve per pair.
    pub per_pair: bool,
    /// Solve at this many successive halvings of the element size.
    pub converge: Option<usize>,
    /// Element size, overriding the part's mesh size.
    pub size: Option<f64>,
    /// Check the barrier on a mesh of half the element size.
    pub refine: bool,
}

impl Default for Request {
    fn default() -> Self {
        Request {
            options: Options {
                kind: Kind::Contracting,
                pad: None,
                graph: Graph::Eight,
                check_line: true,
                strain_radius: None,
                memory_limit: crate::deform::MEMORY_LIMIT,
            },
            pair: None,
            at: Vec::new(),
            curve: 50,
            samples: DEFAULT_SAMPLES,
            max_exact: DEFAULT_MAX_EXACT,
            per_pair: false,
            converge: None,
            size: None,
            refine: true,
        }
    }
}

/// The report and the grasp it describes (its model, for pictures).
pub struct Deformed {
    /// The report.
    pub report: Report,
    /// The solved grasp.
    pub solved: Solved,
}

/// Solves the two-jaw grasp of a part: the mesh, the optimum (for the
/// given pair or over all pairs, with `progress(stage, done, total)`),
/// the refinement check, and what `req` asks for besides.
///
/// `mesh_at(size)` meshes the part (the jaw points of `req.pair` as
/// nodes) at an element size, `None` for the part's own: the caller reads
/// mesh files (`io::part_file::mesh_part`), the engine never does; its
/// errors, like the engine's [`DeformError`]s, come back as `E`.
pub fn deform<E: From<DeformError>>(
    part: &PartFile,
    req: &Request,
    mesh_at: impl Fn(Option<f64>) -> Result<Mesh, E>,
    progress: impl FnMut(&str, usize, usize),
) -> Result<Deformed, E> {
    let total = Instant::now();
    let material = part.material().map_err(DeformError::Material)?;
    let t_mesh = Instant::now();
    let mesh = mesh_at(req.size)?;
    let mesh_secs = t_mesh.elapsed().as_secs_f64();
    if let Some(levels) = req.converge {
        converge_fits(&mesh, levels, req.options.memory_limit)?;
    }
    let base_size = req.size.or(part.element_size());
    let refine_on = base_size.filter(|_| req.refine).map(|h| (part, h));
    let jaws = match req.pair {
        Some(p) => Jaws::Pair(p),
        None => Jaws::AllPairs {
            samples: req.samples,
            max_exact: req.max_exact,
        },
    };
    let c = grasp_checked(mesh, material, req.options, jaws, refine_on, progress)?;
    let convergence = match req.converge {
        Some(levels) => {
            let h0 = base_size.ok_or(DeformError::NoMeshSize)?;
            let jaws = req.pair.unwrap_or(c.solved.jaw_points());
            Some(converge(&mesh_at, material, req, (h0, levels), jaws)?)
        }
        None => None,
    };
    let mut r = report(req, &c);
    r.per_pair = req.per_pair.then(|| per_pair(&c.solved));
    r.convergence = convergence;
    r.times.mesh = mesh_secs;
    r.times.total = total.elapsed().as_secs_f64();
    Ok(Deformed {
        report: r,
        solved: c.solved,
    })
}

/// The pair in the report.
#[derive(Serialize, Debug, Clone)]
pub struct PairOut {
    /// Mesh node ids of the two jaws.
    pub nodes: [usize; 2],
    /// Their points.
    pub points: [P2; 2],
}

/// Sampled cross-check.
#[derive(Serialize, Debug, Clone)]
pub struct SampledOut {
    /// σ of the best sample.
    pub sigma: f64,
    /// Q there.
    pub quality: f64,
    /// Sample spacing Δ.
    pub delta: f64,
    /// The paper's bound Δ·max(σ0·k).
    pub bound: f64,
    /// The tighter bound Δ·max k(σ0 − σ_lo)₊.
    pub bound_tight: f64,
    /// exact − sampled.
    pub gap: f64,
}

/// The JSON report (field names are the CLI contract).
#[derive(Serialize, Debug, Clone)]
pub struct Report {
    /// "contracting" | "expanding".
    pub kind: &'static str,
    /// Whether the part is held: "closure" (a barrier that persists when
    /// the element size is halved), "escapes", "mesh_dependent" (a barrier
    /// that collapses on the finer mesh) or "unrefined" (not checked).
    pub verdict: Verdict,
    /// "eight" | "four": the contact graph.
    pub graph: &'static str,
    /// U_A at σ* on a mesh of half the element size (null when not checked).
    pub refinement: Option<Refined>,
    /// All-pairs optima whose barrier collapsed on the finer mesh, in the
    /// order tried (up to 4 are tried before the best is reported as
    /// mesh-dependent): `points`, `quality`, `refinement`.
    pub rejected: Vec<Rejected>,
    /// Undeformed jaw distance σ0.
    pub sigma0: f64,
    /// Effective stiffness k of the pair.
    pub stiffness: f64,
    /// Optimal separation σ*.
    pub sigma_opt: f64,
    /// Q(σ*).
    pub quality: f64,
    /// U_A(σ*).
    pub u_a: f64,
    /// U_L(σ*).
    pub u_l: f64,
    /// Separation at the elastic limit σ_L.
    pub sigma_l: f64,
    /// Largest absolute principal strain per unit compression.
    pub s_max: f64,
    /// The pair.
    pub pair: PairOut,
    /// Values at the requested separations.
    pub at: Vec<AtSigma>,
    /// The σ curve.
    pub curve: Vec<AtSigma>,
    /// The sampled optimum with its error bound.
    pub sampled: SampledOut,
    /// Pieces visited by the exact sweep.
    pub exact_pieces: usize,
    /// All-pairs search summary (null for a given pair).
    pub all_pairs: Option<AllPairsOut>,
    /// Mesh size.
    pub mesh: MeshOut,
    /// Pad width (null = point jaws).
    pub pad: Option<f64>,
    /// Strain-averaging radius (null = element strain).
    pub strain_radius: Option<f64>,
    /// Per-pair validation (null unless --per-pair).
    pub per_pair: Option<PerPairOut>,
    /// Convergence report (null unless --converge).
    pub convergence: Option<Vec<LevelOut>>,
    /// Stage times, seconds.
    pub times: TimesOut,
    /// Notes.
    pub warnings: Vec<String>,
}

/// All-pairs summary.
#[derive(Serialize, Debug, Clone)]
pub struct AllPairsOut {
    /// Admissible unordered pairs.
    pub pairs: usize,
    /// σ-grid intervals of the bounds.
    pub samples: usize,
    /// Pairs solved exactly.
    pub exact_solved: usize,
    /// Pairs bounded by a kinetic sweep without a FEM solve.
    pub swept: usize,
    /// The optimum is certified over all pairs.
    pub certified: bool,
    /// Largest bound among unsolved pairs.
    pub next_bound: f64,
}

/// Mesh summary.
#[derive(Serialize, Debug, Clone)]
pub struct MeshOut {
    /// Nodes.
    pub nodes: usize,
    /// Triangles.
    pub triangles: usize,
    /// Perimeter nodes p.
    pub perimeter: usize,
    /// Admissible ordered pairs (graph vertices).
    pub graph_vertices: usize,
}

/// Per-pair mode.
#[derive(Serialize, Debug, Clone)]
pub struct PerPairOut {
    /// Seconds for the per-pair stiffness.
    pub seconds: f64,
    /// Seconds of the fast path's compliance + pair table.
    pub fast_seconds: f64,
    /// Their ratio.
    pub speedup: f64,
    /// FEM solves.
    pub solves: usize,
    /// Max relative difference of k.
    pub max_rel_diff: f64,
}

/// One refinement level.
#[derive(Serialize, Debug, Clone)]
pub struct LevelOut {
    /// Element size.
    pub size: f64,
    /// Nodes.
    pub nodes: usize,
    /// k.
    pub stiffness: f64,
    /// s_max.
    pub s_max: f64,
    /// max U_L = ½ k c_L².
    pub u_l_max: f64,
    /// σ*.
    pub sigma_opt: f64,
    /// Q*.
    pub quality: f64,
    /// U_A(σ*): the escape barrier on this mesh.
    pub u_a: f64,
    /// Relative change of σ* from the previous level.
    pub sigma_opt_change: Option<f64>,
    /// Relative change of k.
    pub stiffness_change: Option<f64>,
    /// Relative change of U_L max.
    pub u_l_change: Option<f64>,
}

/// Stage times.
#[derive(Serialize, Debug, Clone, Default)]
pub struct TimesOut {
    /// Meshing.
    pub mesh: f64,
    /// Model set-up.
    pub setup: SetupTimes,
    /// Optimum search.
    pub optimum: f64,
    /// Total.
    pub total: f64,
}

/// What the verdict and the all-pairs search warn about.
fn warnings(c: &Checked) -> Vec<String> {
    let s = &c.solved;
    let mut w = Vec::new();
    match c.verdict {
        Verdict::Escapes => w.push("no deform closure: U_A = 0 at every separation (not a strict local minimum, or no compression)".into()),
        Verdict::MeshDependent => w.push(format!(
            "no deform closure: the barrier U_A {:.3e} falls to {:.3e} when the element size is halved (a property of the mesh, not of the part)",
            s.exact.escape_energy,
            c.refinement.map_or(0.0, |r| r.u_a)
        )),
        Verdict::Unrefined => w.push(
            "the barrier was not checked on a finer mesh (a given mesh, or --no-refine): it may be a property of the mesh".into(),
        ),
        Verdict::Closure => {}
    }
    if let Some(a) = &s.all
        && !a.certified
    {
        w.push(format!(
            "all-pairs optimum not certified: stopped after {} exact pairs (raise --max-exact)",
            a.exact_solved
        ));
    }
    w
}

/// `--per-pair`: every pair's stiffness by its own solve, against the fast path.
fn per_pair(s: &Solved) -> PerPairOut {
    let m = &s.model;
    let p = m.p();
    let t = Instant::now();
    let k = m.per_pair_stiffness(|_, _| {});
    let secs = t.elapsed().as_secs_f64();
    let mut worst = 0.0f64;
    let mut solves = 0;
    for (v, (&kv, &mk)) in k.iter().zip(&m.stiffness).enumerate() {
        if m.valid[v] {
            worst = worst.max((kv - mk).abs() / mk);
            if v / p < v % p {
                solves += 1;
            }
        }
    }
    let fast = s.times.compliance + s.times.pairs;
    PerPairOut {
        seconds: secs,
        fast_seconds: fast,
        speedup: secs / fast.max(1e-12),
        solves,
        max_rel_diff: worst,
    }
}

/// Refuses `--converge LEVELS` before any work when its finest mesh (h0 /
/// 2^(LEVELS-1): twice the perimeter nodes a level, four times the bytes)
/// would go over the memory limit.
fn converge_fits(mesh: &Mesh, levels: usize, limit: u64) -> Result<(), DeformError> {
    let (need, perimeter) = crate::deform::mesh_bytes(mesh)?;
    let grow = 4u64.saturating_pow(levels.saturating_sub(1) as u32);
    let need = need.saturating_mul(grow);
    if need > limit {
        return Err(DeformError::ConvergeTooLarge {
            levels,
            perimeter: perimeter.saturating_mul(1 << (levels - 1).min(60)),
            need,
            limit,
        });
    }
    Ok(())
}

/// `--converge L`: the same jaw points re-solved at element sizes h0 / 2^l.
fn converge<E: From<DeformError>>(
    mesh_at: &impl Fn(Option<f64>) -> Result<Mesh, E>,
    material: Material,
    req: &Request,
    (h0, levels): (f64, usize),
    jaws: [P2; 2],
) -> Result<Vec<LevelOut>, E> {
    let mut out: Vec<LevelOut> = Vec::new();
    for l in 0..levels {
        let h = h0 / 2f64.powi(l as i32);
        let mesh = mesh_at(Some(h))?;
        let nodes = mesh.nodes.len();
        let sl = grasp_checked(
            mesh,
            material,
            req.options,
            Jaws::Pair(jaws),
            None,
            |_, _, _| {},
        )?
        .solved;
        let ulm = 0.5 * sl.data.stiffness * sl.data.limit_compression * sl.data.limit_compression;
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        let prev = out.last();
        out.push(LevelOut {
            size: h,
            nodes,
            stiffness: sl.data.stiffness,
            s_max: sl.data.strain_per_compression,
            u_l_max: ulm,
            sigma_opt: sl.exact.sigma,
            quality: sl.exact.quality,
            u_a: sl.exact.escape_energy,
            sigma_opt_change: prev.map(|q| rel(sl.exact.sigma, q.sigma_opt)),
            stiffness_change: prev.map(|q| rel(sl.data.stiffness, q.stiffness)),
            u_l_change: prev.map(|q| rel(ulm, q.u_l_max)),
        });
    }
    Ok(out)
}

/// The report of a checked grasp (per-pair, convergence and the mesh and
/// total times are the caller's to fill).
fn report(req: &Request, c: &Checked) -> Report {
    let s = &c.solved;
    let (m, d) = (&s.model, &s.data);
    let p = m.p();
    let (i, j) = (d.pair / p, d.pair % p);
    let (samp, delta, bound, tight) = m.optimum_sampled(d, req.samples.max(2) + 1);
    let (lo, _) = m.t_range(d);
    Report {
        kind: match req.options.kind {
            Kind::Expanding => "expanding",
            Kind::Contracting => "contracting",
        },
        verdict: c.verdict,
        graph: match req.options.graph {
            Graph::Eight => "eight",
            Graph::Four => "four",
        },
        refinement: c.refinement,
        rejected: c.rejected.clone(),
        sigma0: d.rest_separation,
        stiffness: d.stiffness,
        sigma_opt: s.exact.sigma,
        quality: s.exact.quality,
        u_a: s.exact.escape_energy,
        u_l: s.exact.limit_energy,
        sigma_l: m.to_sigma(lo),
        s_max: d.strain_per_compression,
        pair: PairOut {
            nodes: [m.perim[i], m.perim[j]],
            points: [m.pos(i), m.pos(j)],
        },
        at: req.at.iter().map(|&x| m.at(d, x)).collect(),
        curve: if req.curve > 0 {
            m.curve(d, req.curve)
        } else {
            Vec::new()
        },
        sampled: SampledOut {
            sigma: samp.sigma,
            quality: samp.quality,
            delta,
            bound,
            bound_tight: tight,
            gap: s.exact.quality - samp.quality,
        },
        exact_pieces: s.exact.evaluations,
        all_pairs: s.all.as_ref().map(|a| AllPairsOut {
            pairs: a.pairs,
            samples: a.samples,
            exact_solved: a.exact_solved,
            swept: a.swept,
            certified: a.certified,
            next_bound: a.next_bound,
        }),
        mesh: MeshOut {
            nodes: m.mesh.nodes.len(),
            triangles: m.mesh.tris.len(),
            perimeter: p,
            graph_vertices: m.valid.iter().filter(|&&x| x).count(),
        },
        pad: req.options.pad,
        strain_radius: req.options.strain_radius,
        per_pair: None,
        convergence: None,
        times: TimesOut {
            mesh: 0.0,
            setup: s.times,
            optimum: s.optimum_secs,
            total: 0.0,
        },
        warnings: warnings(c),
    }
}
