//! `fixel deform`: optimal jaw separation for a two-jaw deform-closure grasp
//! of a planar elastic part (Gopalakrishnan & Goldberg; ALGORITHMS.md §6, §8.1).

use crate::cmd::{check_outputs, emit, write_output};
use crate::deform::grasp::{DEFAULT_MAX_EXACT, DEFAULT_SAMPLES, Solved, Verdict};
use crate::deform::report::{Report, Request, deform};
use crate::deform::{AtSigma, Graph, Kind, Model, Options, PairData};
use crate::error::{CliError, input_err};
use crate::fem::max_abs_principal;
use crate::geom::P2;
use crate::geom::bounds;
use crate::io::load;
use crate::io::part_file::mesh_part;
use crate::io::svg::{Canvas, Frame};
use crate::io::vtu::{Field, Values, unstructured_grid};
use crate::part::PartFile;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

/// The library's request for these arguments (the pair parsed first).
fn request(args: &Args, pair: Option<[P2; 2]>, at: Vec<f64>) -> Request {
    Request {
        options: Options {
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
        },
        pair,
        at,
        curve: args.curve,
        samples: args.samples,
        max_exact: args.max_exact,
        per_pair: args.per_pair,
        converge: args.converge,
        size: args.size,
        refine: !args.no_refine,
    }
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
    let part: PartFile = load(&args.part)?;
    let dir = args.part.parent().unwrap_or(Path::new("."));
    let pin_pts: Vec<P2> = pins.map(|p| p.to_vec()).unwrap_or_default();
    let mesh_at = |size: Option<f64>| mesh_part(&part, dir, size, &pin_pts);
    let quiet = args.json || !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let bar = if pins.is_none() {
        progress_bar(quiet)
    } else {
        None
    };
    let d = deform(
        &part,
        &request(args, pins, at_list),
        mesh_at,
        |stage, k, n| {
            if let Some(b) = &bar {
                b.set_length(n as u64);
                b.set_position(k as u64);
                b.set_message(stage.to_string());
            }
        },
    );
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let d = d.map_err(|e: CliError| e.at(&name))?;
    write_outputs(args, &d.solved, &d.report, &name)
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
