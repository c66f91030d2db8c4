//! `fixel deform`: optimal jaw separation for a two-jaw deform-closure grasp
//! of a planar elastic part (Gopalakrishnan & Goldberg; ALGORITHMS.md §6, §8.1).

use crate::cmd::{check_outputs, emit, write_output};
use crate::deform::grasp::{
    Checked, DEFAULT_MAX_EXACT, DEFAULT_SAMPLES, Jaws, Refined, Rejected, Solved, Verdict,
    grasp_checked,
};
use crate::deform::{AtSigma, Graph, Kind, Model, Options, PairData, SetupTimes};
use crate::error::{CliError, input_err};
use crate::fem::max_abs_principal;
use crate::fem::mesh::Mesh;
use crate::geom::P2;
use crate::geom::bounds;
use crate::io::part_file::{Meshed, load_mesh};
use crate::io::svg::{Canvas, Frame};
use crate::io::vtu::{Field, Values, unstructured_grid};
use crate::part::{Material, PartFile};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// The most samples `--curve` and `--samples` may ask for.
const MAX_SAMPLES: i64 = 1_000_000;
/// The most mesh halvings `--converge` may ask for (4^12 times the bytes).
const MAX_LEVELS: i64 = 12;

/// A count option bounded to `range` (clap names the option and the range).
fn count(
    range: std::ops::RangeInclusive<i64>,
) -> impl clap::builder::TypedValueParser<Value = usize> {
    clap::builder::TypedValueParser::map(clap::value_parser!(u32).range(range), |n| n as usize)
}

/// Arguments of `fixel deform`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The part file (JSON or TOML): outline, holes, material, mesh.
    pub part: PathBuf,
    /// Jaw points x0,y0,x1,y1 (snapped to the nearest perimeter nodes).
    #[arg(
        long,
        value_name = "x0,y0,x1,y1",
        allow_hyphen_values = true,
        conflicts_with = "all_pairs"
    )]
    pub pair: Option<String>,
    /// Search the optimal (pair, σ) over all admissible perimeter pairs (the default without --pair).
    #[arg(long)]
    pub all_pairs: bool,
    /// Report U_A, U_L and Q at these separations.
    #[arg(long, value_name = "s1,s2,...", allow_hyphen_values = true)]
    pub at: Option<String>,
    /// Number of samples of the σ curve to report.
    #[arg(long, value_name = "N", default_value_t = 50,
          value_parser = count(0..=MAX_SAMPLES))]
    pub curve: usize,
    /// Jaw pad width (arc length): the load is spread over the nodes under the pad.
    #[arg(long, value_name = "WIDTH", allow_negative_numbers = true)]
    pub pad: Option<f64>,
    /// Evaluate the elastic limit on strain averaged over this radius (default:
    /// half the pad width with --pad, element strain without).
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    pub strain_radius: Option<f64>,
    /// Expanding grasp (jaws open inside a hole or slot) instead of contracting.
    #[arg(long)]
    pub expanding: bool,
    /// The contact graph: `eight` (either jaw or both move, so the jaws can
    /// slide together along the boundary) or `four` (one jaw at a time, the
    /// paper's graph, for reproducing it).
    #[arg(long, value_enum, default_value_t = GraphArg::Eight)]
    pub graph: GraphArg,
    /// The most memory the model may take, in GB (default 4): a finer mesh
    /// is refused with its estimated size before anything is allocated.
    #[arg(long, value_name = "GB", allow_negative_numbers = true)]
    pub max_memory: Option<f64>,
    /// Skip the check of the barrier on a mesh of half the element size
    /// (the verdict is then `unrefined`).
    #[arg(long)]
    pub no_refine: bool,
    /// Element size h, overriding the part file's mesh size.
    #[arg(long, value_name = "H", allow_negative_numbers = true)]
    pub size: Option<f64>,
    /// Samples of the uniform σ grid (sampled optimum and all-pairs bounds).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_SAMPLES,
          value_parser = count(0..=MAX_SAMPLES))]
    pub samples: usize,
    /// Largest number of pairs solved exactly in --all-pairs.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_EXACT)]
    pub max_exact: usize,
    /// Recompute every pair's stiffness with one FEM solve per pair (the paper's method) and compare.
    #[arg(long)]
    pub per_pair: bool,
    /// Mesh-convergence report: solve at LEVELS successive halvings of the element size.
    #[arg(long, value_name = "LEVELS",
          value_parser = count(1..=MAX_LEVELS))]
    pub converge: Option<usize>,
    /// Print one JSON object instead of a report.
    #[arg(long)]
    pub json: bool,
    /// Draw the mesh, the jaws and the deformed shape at σ* (SVG).
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Plot U_A, U_L and Q against σ (SVG).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Write displacement and strain at σ* for ParaView (VTK XML .vtu).
    #[arg(long, value_name = "FILE")]
    pub vtu: Option<PathBuf>,
}

/// `--graph`: the contact graph's moves.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum GraphArg {
    /// Either jaw or both move (the default).
    Eight,
    /// One jaw at a time (the paper's graph).
    Four,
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

fn parse_list(s: &str, what: &str) -> Result<Vec<f64>, CliError> {
    s.split(',')
        .map(|w| {
            w.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| input_err(format!("{what}: `{w}` is not a number")))
        })
        .collect()
}

/// The library's options for these arguments.
fn options(args: &Args) -> Options {
    Options {
        kind: if args.expanding {
            Kind::Expanding
        } else {
            Kind::Contracting
        },
        pad: args.pad,
        graph: match args.graph {
            GraphArg::Eight => Graph::Eight,
            GraphArg::Four => Graph::Four,
        },
        check_line: true,
        strain_radius: args.strain_radius.or(args.pad.map(|w| 0.5 * w)),
        memory_limit: args
            .max_memory
            .map_or(crate::deform::MEMORY_LIMIT, |g| (g * 1e9) as u64),
    }
}

/// Solves the grasp with a progress bar for the all-pairs search, and its
/// refinement check when `refine_on` is given.
fn solve(
    mesh: Mesh,
    material: Material,
    args: &Args,
    pins: Option<[P2; 2]>,
    refine_on: Option<(&PartFile, f64)>,
    quiet: bool,
) -> Result<Checked, CliError> {
    let jaws = match pins {
        Some(p) => Jaws::Pair(p),
        None => Jaws::AllPairs {
            samples: args.samples,
            max_exact: args.max_exact,
        },
    };
    let bar = if pins.is_none() {
        progress_bar(quiet)
    } else {
        None
    };
    let opts = options(args);
    let c = grasp_checked(mesh, material, opts, jaws, refine_on, |stage, k, n| {
        if let Some(b) = &bar {
            b.set_length(n as u64);
            b.set_position(k as u64);
            b.set_message(stage.to_string());
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(c?)
}

fn progress_bar(quiet: bool) -> Option<indicatif::ProgressBar> {
    if quiet {
        return None;
    }
    let b = indicatif::ProgressBar::new(1);
    b.set_style(
        indicatif::ProgressStyle::with_template("{msg:>8} [{bar:40}] {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(b)
}

/// `--pair x0,y0,x1,y1` as two points.
fn jaw_pins(args: &Args) -> Result<Option<[P2; 2]>, CliError> {
    let Some(s) = &args.pair else {
        return Ok(None);
    };
    let v = parse_list(s, "--pair")?;
    if v.len() != 4 {
        return Err(input_err("--pair: give four numbers x0,y0,x1,y1"));
    }
    Ok(Some([[v[0], v[1]], [v[2], v[3]]]))
}

/// Runs `fixel deform`.
pub fn run(args: &Args) -> Result<(), CliError> {
    let total = Instant::now();
    check_outputs(&[
        ("--svg", args.svg.as_deref()),
        ("--plot", args.plot.as_deref()),
        ("--vtu", args.vtu.as_deref()),
    ])?;
    let name = args.part.display().to_string();
    if let Some(g) = args.max_memory.filter(|g| !(g.is_finite() && *g > 0.0)) {
        return Err(input_err(format!(
            "--max-memory: must be a positive number of GB, got {g}"
        )));
    }
    let pins = jaw_pins(args)?;
    let at_list = match &args.at {
        Some(s) => parse_list(s, "--at")?,
        None => Vec::new(),
    };
    let pin_pts: Vec<P2> = pins.map(|p| p.to_vec()).unwrap_or_default();
    let t_mesh = Instant::now();
    let Meshed {
        part,
        material,
        mesh,
    } = load_mesh(&args.part, args.size, &pin_pts)?;
    let mesh_secs = t_mesh.elapsed().as_secs_f64();
    if let Some(levels) = args.converge {
        converge_fits(&mesh, levels, options(args).memory_limit).map_err(|e| e.at(&name))?;
    }
    let base_size = args.size.or(part.element_size());
    let refine_on = base_size.filter(|_| !args.no_refine).map(|h| (&part, h));
    let quiet = args.json || !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let c = solve(mesh, material, args, pins, refine_on, quiet).map_err(|e| e.at(&name))?;
    let per_pair = args.per_pair.then(|| per_pair(&c.solved));
    let jaws = pins.unwrap_or(c.solved.jaw_points());
    let convergence = match args.converge {
        Some(levels) => {
            let h0 = base_size.ok_or_else(|| {
                input_err("--converge needs a mesh size (part file `mesh.size` or --size)")
            })?;
            Some(converge(args, material, h0, levels, &pin_pts, jaws)?)
        }
        None => None,
    };
    let mut r = report(args, &c, &at_list);
    r.per_pair = per_pair;
    r.convergence = convergence;
    r.times.mesh = mesh_secs;
    r.times.total = total.elapsed().as_secs_f64();
    write_outputs(args, &c.solved, &r, &name)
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
fn converge_fits(mesh: &Mesh, levels: usize, limit: u64) -> Result<(), CliError> {
    let (need, perimeter) = crate::deform::mesh_bytes(mesh)?;
    let grow = 4u64.saturating_pow(levels.saturating_sub(1) as u32);
    let need = need.saturating_mul(grow);
    if need > limit {
        return Err(input_err(format!(
            "--converge {levels}: its finest mesh ({} perimeter nodes) needs about {:.3} GB; \
             the limit is {:.3} GB, set by --max-memory (or ask for fewer levels)",
            perimeter.saturating_mul(1 << (levels - 1).min(60)),
            need as f64 / 1e9,
            limit as f64 / 1e9
        )));
    }
    Ok(())
}

/// `--converge L`: the same jaw points re-solved at element sizes h0 / 2^l.
fn converge(
    args: &Args,
    material: Material,
    h0: f64,
    levels: usize,
    pin_pts: &[P2],
    jaws: [P2; 2],
) -> Result<Vec<LevelOut>, CliError> {
    let mut out: Vec<LevelOut> = Vec::new();
    for l in 0..levels {
        let h = h0 / 2f64.powi(l as i32);
        let mesh = load_mesh(&args.part, Some(h), pin_pts)?.mesh;
        let nodes = mesh.nodes.len();
        let sl = solve(mesh, material, args, Some(jaws), None, true)?.solved;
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
fn report(args: &Args, c: &Checked, at_list: &[f64]) -> Report {
    let s = &c.solved;
    let (m, d) = (&s.model, &s.data);
    let p = m.p();
    let (i, j) = (d.pair / p, d.pair % p);
    let (samp, delta, bound, tight) = m.optimum_sampled(d, args.samples.max(2) + 1);
    let (lo, _) = m.t_range(d);
    Report {
        kind: if args.expanding {
            "expanding"
        } else {
            "contracting"
        },
        verdict: c.verdict,
        graph: match args.graph {
            GraphArg::Eight => "eight",
            GraphArg::Four => "four",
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
        at: at_list.iter().map(|&x| m.at(d, x)).collect(),
        curve: if args.curve > 0 {
            m.curve(d, args.curve)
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
        pad: args.pad,
        strain_radius: args.strain_radius.or(args.pad.map(|w| 0.5 * w)),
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

/// Writes the pictures asked for and the report (JSON or text) to stdout.
fn write_outputs(args: &Args, s: &Solved, r: &Report, name: &str) -> Result<(), CliError> {
    let (m, d) = (&s.model, &s.data);
    if let Some(f) = &args.svg {
        write_output(f, &mesh_svg(m, d, s.exact.sigma))?;
    }
    if let Some(f) = &args.plot {
        let c = m.curve(d, args.curve.max(200));
        write_output(f, &plot_svg(&c, s.exact.sigma, d.rest_separation))?;
    }
    if let Some(f) = &args.vtu {
        write_output(f, &vtu(m, d, s.exact.sigma))?;
    }
    emit(args.json, r, || human(r, name))
}

/// The human-readable report.
pub fn human(r: &Report, name: &str) -> String {
    let mut s = format!(
        "{name}: {} two-jaw grasp, mesh {} nodes / {} triangles, {} perimeter nodes\n",
        r.kind, r.mesh.nodes, r.mesh.triangles, r.mesh.perimeter
    );
    s += &format!(
        "  verdict: {} ({}-graph)\n",
        verdict_text(r.verdict),
        r.graph
    );
    if let Some(f) = &r.refinement {
        s += &format!(
            "  refined: {} nodes, U_A {:.6} at sigma* ({:.3} of this mesh's)\n",
            f.nodes, f.u_a, f.ratio
        );
    }
    for x in &r.rejected {
        s += &format!(
            "  rejected: jaws ({:.4}, {:.4}) ({:.4}, {:.4}), Q {:.6}: its barrier keeps {:.3} when refined\n",
            x.points[0][0],
            x.points[0][1],
            x.points[1][0],
            x.points[1][1],
            x.quality,
            x.refinement.ratio
        );
    }
    s += &format!(
        "  pair: nodes {} {} at ({:.4}, {:.4}) ({:.4}, {:.4})\n",
        r.pair.nodes[0],
        r.pair.nodes[1],
        r.pair.points[0][0],
        r.pair.points[0][1],
        r.pair.points[1][0],
        r.pair.points[1][1]
    );
    s += &format!(
        "  sigma0 {:.6}  stiffness {:.6}  s_max {:.6}  sigma_L {:.6}\n",
        r.sigma0, r.stiffness, r.s_max, r.sigma_l
    );
    s += &format!(
        "  optimum: sigma* {:.6}  Q {:.6}  (U_A {:.6}, U_L {:.6}; {} pieces)\n",
        r.sigma_opt, r.quality, r.u_a, r.u_l, r.exact_pieces
    );
    s += &format!(
        "  sampled: sigma {:.6}  Q {:.6}  gap {:.3e} <= bound {:.3e} (Δ {:.4})\n",
        r.sampled.sigma, r.sampled.quality, r.sampled.gap, r.sampled.bound, r.sampled.delta
    );
    if let Some(a) = &r.all_pairs {
        s += &format!(
            "  all pairs: {} pairs, {} solved exactly, certified {}\n",
            a.pairs, a.exact_solved, a.certified
        );
    }
    for a in &r.at {
        s += &format!(
            "  at sigma {:.6}: U_A {:.6} U_L {:.6} Q {:.6}\n",
            a.sigma, a.escape_energy, a.limit_energy, a.quality
        );
    }
    if let Some(pp) = &r.per_pair {
        s += &format!(
            "  per-pair: {} solves in {:.3} s vs {:.3} s fast ({:.0}x), max rel diff {:.2e}\n",
            pp.solves, pp.seconds, pp.fast_seconds, pp.speedup, pp.max_rel_diff
        );
    }
    if let Some(c) = &r.convergence {
        s += "  convergence: size nodes stiffness s_max U_L_max U_A sigma* (change)\n";
        for l in c {
            s += &format!(
                "    {:.4} {:>7} {:.6} {:.6} {:.6} {:.6} {:.6} ({})\n",
                l.size,
                l.nodes,
                l.stiffness,
                l.s_max,
                l.u_l_max,
                l.u_a,
                l.sigma_opt,
                l.sigma_opt_change
                    .map_or("-".into(), |x| format!("{:.3}%", 100.0 * x))
            );
        }
    }
    s += &format!("  time {:.3} s\n", r.times.total);
    for w in &r.warnings {
        s += &format!("  warning: {w}\n");
    }
    s
}

fn verdict_text(v: Verdict) -> &'static str {
    match v {
        Verdict::Closure => "deform closure (the barrier persists on a mesh of half the size)",
        Verdict::Escapes => "no deform closure (the part escapes)",
        Verdict::MeshDependent => "no deform closure (the barrier is an artefact of the mesh)",
        Verdict::Unrefined => "deform closure on this mesh, not checked on a finer one",
    }
}

fn deformed(m: &Model, d: &PairData, sigma: f64) -> (Vec<f64>, f64) {
    let c = (m.s0(d.pair) - m.to_t(sigma)).max(0.0);
    (d.u_unit.iter().map(|u| u * c).collect(), c)
}

/// SVG of the mesh (grey), the deformed mesh at σ* (blue, displacement to
/// scale) and the two jaws (red arrows along the jaw line).
pub fn mesh_svg(m: &Model, d: &PairData, sigma: f64) -> String {
    let (u, _) = deformed(m, d, sigma);
    let nodes = &m.mesh.nodes;
    let moved = nodes
        .iter()
        .enumerate()
        .map(|(k, p)| [p[0] + u[2 * k], p[1] + u[2 * k + 1]]);
    let (lo, hi) = bounds(nodes.iter().copied().chain(moved));
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-300);
    let (f, w, hgt) = Frame::fit(lo, hi, 0.12, 800.0);
    let tx = |x: f64| f.x(x);
    let ty = |y: f64| f.y(y);
    let mut s = Canvas::new(w, hgt);
    let mut tri_path = |off: &dyn Fn(usize, usize) -> f64, color: &str, width: f64| {
        let mut path = String::new();
        for t in &m.mesh.tris {
            let pt = |k: usize| {
                (
                    tx(nodes[t[k]][0] + off(t[k], 0)),
                    ty(nodes[t[k]][1] + off(t[k], 1)),
                )
            };
            let (a, b, c) = (pt(0), pt(1), pt(2));
            path += &format!(
                "M{:.2} {:.2}L{:.2} {:.2}L{:.2} {:.2}Z",
                a.0, a.1, b.0, b.1, c.0, c.1
            );
        }
        let _ = writeln!(
            s,
            "<path d=\"{path}\" fill=\"none\" stroke=\"{color}\" stroke-width=\"{width}\"/>"
        );
    };
    tri_path(&|_, _| 0.0, "#bbbbbb", 0.5);
    tri_path(&|n, c| u[2 * n + c], "#1f5fbf", 0.6);
    let p = m.p();
    let (i, j) = (d.pair / p, d.pair % p);
    let (a, b) = (m.perim[i], m.perim[j]);
    let pa = [nodes[a][0] + u[2 * a], nodes[a][1] + u[2 * a + 1]];
    let pb = [nodes[b][0] + u[2 * b], nodes[b][1] + u[2 * b + 1]];
    let e = [
        (pb[0] - pa[0]) / (pb[0] - pa[0]).hypot(pb[1] - pa[1]),
        (pb[1] - pa[1]) / (pb[0] - pa[0]).hypot(pb[1] - pa[1]),
    ];
    let sign = if m.opts.kind == Kind::Contracting {
        1.0
    } else {
        -1.0
    };
    let l = 0.1 * span;
    for (q, dir) in [(pa, sign), (pb, -sign)] {
        let tail = [q[0] - dir * e[0] * l, q[1] - dir * e[1] * l];
        let _ = writeln!(
            s,
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"#d62728\" stroke-width=\"4\"/><circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"5\" fill=\"#d62728\"/>",
            tx(tail[0]),
            ty(tail[1]),
            tx(q[0]),
            ty(q[1]),
            tx(q[0]),
            ty(q[1])
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"10\" y=\"20\" font-family=\"sans-serif\" font-size=\"14\">deformed at σ* = {sigma:.4} (σ0 = {:.4}); grey: undeformed</text>",
        d.rest_separation
    );
    s.finish()
}

/// SVG plot of U_A, U_L and Q against σ (the paper's figure).
pub fn plot_svg(c: &[AtSigma], sigma_opt: f64, sigma0: f64) -> String {
    let (w, h, ml, mb, mt, mr) = (720.0, 440.0, 70.0, 50.0, 30.0, 20.0);
    let xs: Vec<f64> = c.iter().map(|a| a.sigma).collect();
    let (x0, x1) = (
        xs.iter().copied().fold(f64::INFINITY, f64::min),
        xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let ymax = c
        .iter()
        .flat_map(|a| [a.escape_energy, a.limit_energy])
        .filter(|y| y.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-300)
        * 1.05;
    let f = Frame::axes([x0, x1], [0.0, ymax], ml, w - mr, h - mb, mt);
    let px = |x: f64| f.x(x);
    let py = |y: f64| f.y(y.min(ymax));
    let mut s = Canvas::new(w, h);
    let _ = writeln!(
        s,
        "<line x1=\"{ml}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/><line x1=\"{ml}\" y1=\"{mt}\" x2=\"{ml}\" y2=\"{}\" stroke=\"black\"/>",
        h - mb,
        w - mr,
        h - mb,
        h - mb
    );
    for (k, (name, color)) in [("U_A", "#1f77b4"), ("U_L", "#2ca02c"), ("Q", "#d62728")]
        .iter()
        .enumerate()
    {
        let pts: Vec<String> = c
            .iter()
            .map(|a| {
                let y = match k {
                    0 => a.escape_energy,
                    1 => a.limit_energy,
                    _ => a.quality,
                };
                format!(
                    "{:.2},{:.2}",
                    px(a.sigma),
                    py(if y.is_finite() { y } else { ymax })
                )
            })
            .collect();
        let wdt = if k == 2 { 3.0 } else { 1.8 };
        let _ = writeln!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{color}\" stroke-width=\"{wdt}\"/>",
            pts.join(" ")
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"14\" fill=\"{color}\">{name}</text>",
            w - mr - 60.0,
            mt + 18.0 * (k as f64 + 1.0)
        );
    }
    let _ = writeln!(
        s,
        "<line x1=\"{x:.2}\" y1=\"{mt}\" x2=\"{x:.2}\" y2=\"{}\" stroke=\"gray\" stroke-dasharray=\"4 3\"/>\n<text x=\"{x:.2}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"12\">σ* = {sigma_opt:.4}</text>",
        h - mb,
        mt - 8.0,
        x = px(sigma_opt)
    );
    for k in 0..=4 {
        let x = x0 + (x1 - x0) * k as f64 / 4.0;
        let y = ymax * k as f64 / 4.0;
        let _ = writeln!(
            s,
            "<text x=\"{:.2}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"middle\">{x:.3}</text>\n<text x=\"{}\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"end\">{y:.3}</text>",
            px(x),
            h - mb + 16.0,
            ml - 6.0,
            py(y) + 4.0
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"13\" text-anchor=\"middle\">jaw separation σ (σ0 = {sigma0:.4})</text>",
        (ml + w - mr) / 2.0,
        h - 10.0
    );
    s.finish()
}

/// VTK XML unstructured grid with point displacement and cell strain,
/// max-abs principal strain and stress at σ*.
pub fn vtu(m: &Model, d: &PairData, sigma: f64) -> String {
    let (u, _) = deformed(m, d, sigma);
    let strains = m.fem.strains(&u);
    let stresses = m.fem.stresses(&u);
    let disp: Vec<[f64; 3]> = u.chunks_exact(2).map(|c| [c[0], c[1], 0.0]).collect();
    let peak: Vec<f64> = strains.iter().map(|e| max_abs_principal(*e)).collect();
    unstructured_grid(
        &m.mesh,
        &[Field {
            name: "displacement",
            values: Values::Vectors(&disp),
        }],
        &[
            Field {
                name: "strain",
                values: Values::Vectors(&strains),
            },
            Field {
                name: "max_abs_principal_strain",
                values: Values::Scalars(&peak),
            },
            Field {
                name: "stress",
                values: Values::Vectors(&stresses),
            },
        ],
    )
}
