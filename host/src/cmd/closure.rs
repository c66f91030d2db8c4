//! `fixel closure`: form / relative form closure and quality of a grasp.

use crate::error::{CliError, input_err};
use crate::grasp::{CAPACITY, GraspIn};
use crate::input::{from_json_str, load};
use fixel_core::{Analysis, Options, Verdict, Wrenches, analyze};
use serde::Serialize;
use std::io::{BufRead, BufWriter, Write};
use std::path::PathBuf;

/// Arguments of `fixel closure`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Grasp files (JSON or TOML): contacts with a model, or raw wrenches.
    /// With several files and --json, one object per file, one per line.
    #[arg(required_unless_present = "batch")]
    pub files: Vec<PathBuf>,
    /// Read one JSON grasp per line from this file (`-` for stdin) and write one result per line.
    #[arg(long, value_name = "FILE.jsonl", conflicts_with = "files")]
    pub batch: Option<PathBuf>,
    /// Print one JSON object (per grasp) instead of a report.
    #[arg(long)]
    pub json: bool,
    /// Scale contact normals to unit length instead of rejecting non-unit ones.
    #[arg(long)]
    pub normalize: bool,
    /// Skip the Ferrari–Canny epsilon (the costliest metric for many wrenches).
    #[arg(long)]
    pub no_epsilon: bool,
    /// Largest number of facet candidates the epsilon may examine.
    #[arg(long, default_value_t = fixel_core::DEFAULT_EPSILON_BUDGET)]
    pub epsilon_budget: u64,
    /// Worker threads for --batch (default: all cores). Output order is the input order.
    #[arg(long)]
    pub threads: Option<usize>,
}

/// The JSON report of one grasp (field names are the CLI contract).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Report {
    /// "form" | "relative" | "none".
    pub closure: &'static str,
    /// Wrench-space dimension n.
    pub dim: usize,
    /// Rank r of G.
    pub rank: usize,
    /// rank == dim.
    pub c_determinate: bool,
    /// t* = max t s.t. Gλ = 0, Σλ = 1, λ ≥ t; null when 0 ∉ conv G.
    pub margin: Option<f64>,
    /// The LP's maximizing λ (one per wrench), null when 0 ∉ conv G.
    pub forces: Option<Vec<f64>>,
    /// Whether the grasp is a simplex grasp (m = r + 1, affinely independent).
    pub simplex: bool,
    /// The simplex grasp's unique inner-force distribution (Σλ = 1).
    pub inner_forces: Option<Vec<f64>>,
    /// Minimax index {max, min} of the inner forces.
    pub mmi: Option<Mmi>,
    /// Volume measure |det G̃| / r!.
    pub volume: Option<f64>,
    /// Ferrari–Canny epsilon (0 unless form closed; null when skipped or over budget).
    pub epsilon: Option<f64>,
    /// Unit normal of the GWS facet nearest the origin (the weakest direction).
    pub epsilon_direction: Option<Vec<f64>>,
    /// Smallest singular value of G.
    pub sigma_min: f64,
    /// Largest singular value of G.
    pub sigma_max: f64,
    /// sigma_min / sigma_max.
    pub isotropy: f64,
    /// A unit twist no contact resists ((v, ω) for contacts, d for raw wrenches); null when form closed.
    pub escape_twist: Option<Vec<f64>>,
    /// Number of wrenches m.
    pub wrenches: usize,
    /// Torque length scale L used.
    pub torque_scale: f64,
    /// Anything the user should know (e.g. epsilon skipped).
    pub warnings: Vec<String>,
}

/// Minimax index.
#[derive(Serialize, Debug, Clone, Copy, PartialEq)]
pub struct Mmi {
    /// max λ_i.
    pub max: f64,
    /// min λ_i.
    pub min: f64,
}

/// Analyses one grasp input.
pub fn analyse(grasp: &GraspIn, args: &Args) -> Result<Report, CliError> {
    // The smallest capacity that holds the grasp: the analysis is the same,
    // but small grasps then clear and copy less stack.
    match grasp.wrench_count() {
        0..=8 => analyse_in::<8>(grasp, args),
        9..=16 => analyse_in::<16>(grasp, args),
        17..=32 => analyse_in::<32>(grasp, args),
        _ => analyse_in::<CAPACITY>(grasp, args),
    }
}

fn analyse_in<const W: usize>(grasp: &GraspIn, args: &Args) -> Result<Report, CliError> {
    let g = grasp.wrenches_in::<W>(args.normalize)?;
    let opts = Options {
        epsilon: !args.no_epsilon,
        epsilon_budget: args.epsilon_budget,
    };
    let a = analyze(&g, &opts).map_err(|e| CliError::Internal(format!("analysis failed: {e}")))?;
    Ok(report(&g, &a))
}

fn report<const W: usize>(g: &Wrenches<f64, W>, a: &Analysis<f64, W>) -> Report {
    let n = g.dim();
    let m = g.len();
    let c = &a.closure;
    let mut warnings = Vec::new();
    let (epsilon, epsilon_direction) = match a.epsilon {
        None => (None, None),
        Some(Ok(e)) => {
            let dir = (e.value > 0.0).then(|| e.direction[..n].to_vec());
            (Some(e.value), dir)
        }
        Some(Err(e)) => {
            warnings.push(format!(
                "epsilon not computed: {e} (raise --epsilon-budget)"
            ));
            (None, None)
        }
    };
    if c.verdict == Verdict::NotClosed && c.margin.is_some_and(|t| t > 0.0) {
        warnings.push(format!(
            "margin {:.3e} is within the tolerance of zero: treated as not closed",
            c.margin.unwrap_or(0.0)
        ));
    }
    let simplex = a.simplex;
    Report {
        closure: match c.verdict {
            Verdict::Form => "form",
            Verdict::Relative { .. } => "relative",
            Verdict::NotClosed => "none",
        },
        dim: n,
        rank: c.rank,
        c_determinate: c.c_determinate,
        margin: c.margin,
        forces: c.forces.map(|f| f[..m].to_vec()),
        simplex: simplex.is_some(),
        inner_forces: simplex.map(|s| s.lambda[..s.len].to_vec()),
        mmi: simplex.map(|s| Mmi {
            max: s.max,
            min: s.min,
        }),
        volume: simplex.map(|s| s.volume),
        epsilon,
        epsilon_direction,
        sigma_min: a.singular.min,
        sigma_max: a.singular.max,
        isotropy: a.singular.isotropy,
        escape_twist: c.escape_twist.map(|d| d[..n].to_vec()),
        wrenches: m,
        torque_scale: g.torque_scale(),
        warnings,
    }
}

/// Runs `fixel closure`.
pub fn run(args: &Args) -> Result<(), CliError> {
    if let Some(batch) = &args.batch {
        return run_batch(batch, args);
    }
    let out = std::io::stdout();
    let mut out = out.lock();
    let io = |e: std::io::Error| CliError::Internal(e.to_string());
    for path in &args.files {
        let grasp: GraspIn = load(path)?;
        let r = analyse(&grasp, args).map_err(|e| e.at(&path.display().to_string()))?;
        if args.json {
            serde_json::to_writer(&mut out, &r).map_err(|e| CliError::Internal(e.to_string()))?;
            writeln!(out).map_err(io)?;
        } else {
            write!(out, "{}", human(&r, &path.display().to_string())).map_err(io)?;
        }
    }
    Ok(())
}

/// Parses one batch line: the plain serde_json path first (fast); only a
/// line that fails is parsed again to name the offending field.
fn parse_line(line: &str) -> Result<GraspIn, CliError> {
    serde_json::from_str(line).or_else(|_| from_json_str::<GraspIn>(line))
}

/// The output line (without newline) for one input line, or its error message.
fn batch_line(line: &str, lineno: usize, args: &Args, place: &str) -> Result<Vec<u8>, String> {
    let res = parse_line(line).and_then(|g| analyse(&g, args));
    match res {
        Ok(r) => {
            if args.json {
                serde_json::to_vec(&r).map_err(|e| e.to_string())
            } else {
                Ok(format!(
                    "line {lineno}: {} (rank {}/{}, margin {})",
                    r.closure,
                    r.rank,
                    r.dim,
                    r.margin.map_or("none".to_string(), |t| format!("{t:.6}"))
                )
                .into_bytes())
            }
        }
        Err(e) => Err(format!("{}", e.at(&format!("{place}:{lineno}")))),
    }
}

/// One grasp per line in, one result per line out (same order). A bad line
/// yields `{"error": ..., "line": k}` and the run ends with exit code 2.
/// Lines are read in blocks and analysed by `--threads` workers.
fn run_batch(path: &PathBuf, args: &Args) -> Result<(), CliError> {
    let reader: Box<dyn BufRead> = if path.as_os_str() == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let f = std::fs::File::open(path)
            .map_err(|e| input_err(format!("{}: cannot read: {e}", path.display())))?;
        Box::new(std::io::BufReader::with_capacity(1 << 16, f))
    };
    let place = path.display().to_string();
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let out = std::io::stdout();
    let mut out = BufWriter::with_capacity(1 << 16, out.lock());
    let io = |e: std::io::Error| CliError::Internal(e.to_string());
    let mut bad = 0usize;
    let mut lines = reader.lines().enumerate();
    const BLOCK: usize = 8192;
    loop {
        let mut block: Vec<(usize, String)> = Vec::with_capacity(BLOCK);
        for (k, line) in lines.by_ref() {
            let line = line.map_err(io)?;
            if !line.trim().is_empty() {
                block.push((k + 1, line));
            }
            if block.len() == BLOCK {
                break;
            }
        }
        if block.is_empty() {
            break;
        }
        let chunk = block.len().div_ceil(threads);
        let results: Vec<Result<Vec<u8>, String>> = if threads == 1 {
            block
                .iter()
                .map(|(n, l)| batch_line(l, *n, args, &place))
                .collect()
        } else {
            std::thread::scope(|s| {
                let handles: Vec<_> = block
                    .chunks(chunk)
                    .map(|part| {
                        let place = &place;
                        s.spawn(move || {
                            part.iter()
                                .map(|(n, l)| batch_line(l, *n, args, place))
                                .collect::<Vec<_>>()
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .flat_map(|h| {
                        h.join()
                            .unwrap_or_else(|_| vec![Err("worker failed".into())])
                    })
                    .collect()
            })
        };
        for ((lineno, _), res) in block.iter().zip(results) {
            match res {
                Ok(bytes) => {
                    out.write_all(&bytes).map_err(io)?;
                    out.write_all(b"\n").map_err(io)?;
                }
                Err(msg) => {
                    bad += 1;
                    eprintln!("{msg}");
                    if args.json {
                        serde_json::to_writer(
                            &mut out,
                            &serde_json::json!({"error": msg, "line": lineno}),
                        )
                        .map_err(|e| CliError::Internal(e.to_string()))?;
                        out.write_all(b"\n").map_err(io)?;
                    }
                }
            }
        }
    }
    out.flush().map_err(io)?;
    if bad > 0 {
        return Err(input_err(format!(
            "{bad} line(s) of {place} could not be analysed"
        )));
    }
    Ok(())
}

/// The short human-readable report.
pub fn human(r: &Report, name: &str) -> String {
    let mut s = String::new();
    let verdict = match r.closure {
        "form" => "FORM CLOSED".to_string(),
        "relative" => format!(
            "RELATIVELY FORM CLOSED in a {}-dimensional subspace",
            r.rank
        ),
        _ => "NOT CLOSED".to_string(),
    };
    s += &format!("{name}: {verdict}\n");
    s += &format!(
        "  wrenches {} in {}-D, rank {}{}\n",
        r.wrenches,
        r.dim,
        r.rank,
        if r.c_determinate {
            " (C-determinate)"
        } else {
            ""
        }
    );
    match r.margin {
        Some(t) => s += &format!("  margin t* = {t:.6}\n"),
        None => s += "  margin: none (the origin is outside the convex hull of the wrenches)\n",
    }
    if let (Some(l), Some(mmi), Some(v)) = (&r.inner_forces, r.mmi, r.volume) {
        s += &format!(
            "  simplex grasp: inner forces {}; MMI max {:.6} min {:.6}; volume {v:.6}\n",
            fmt_vec(l),
            mmi.max,
            mmi.min
        );
    }
    if let Some(e) = r.epsilon {
        s += &format!("  epsilon {e:.6} (torque scale {})\n", r.torque_scale);
    }
    s += &format!(
        "  singular values: min {:.6} max {:.6} isotropy {:.6}\n",
        r.sigma_min, r.sigma_max, r.isotropy
    );
    if let Some(d) = &r.escape_twist {
        s += &format!("  escape twist (no contact resists it): {}\n", fmt_vec(d));
    }
    for w in &r.warnings {
        s += &format!("  warning: {w}\n");
    }
    s
}

fn fmt_vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", parts.join(", "))
}
