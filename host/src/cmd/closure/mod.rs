//! `fixel closure`: form / relative form closure and quality of a grasp.

use crate::error::{CliError, input_err};
use crate::io::load_known;
use crate::rigid::analysis::{self, Only, Options, Report, Verdict, by_capacity, centred_closure};
use crate::rigid::grasp::{GRASP_KEYS, GraspIn, WrenchSource};
use fixel_core::Error;
use std::io::Write;
use std::path::PathBuf;

mod batch;
mod json;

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
    /// Largest number of convex-hull facets the epsilon may build at once
    /// (about 200 bytes each; the default, 4,194,304, is under 1 GB).
    #[arg(long, default_value_t = fixel_core::DEFAULT_EPSILON_BUDGET)]
    pub epsilon_budget: u64,
    /// Worker threads for --batch, 1..=256 (default: all cores). Output order is the input order.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Compute only part of the report (with --json; the other fields are
    /// null): `closure` = verdict, rank, margin, forces and escape twist (the
    /// closure LP alone); `epsilon` = the Ferrari–Canny epsilon and its
    /// direction (what a convex-hull epsilon computes). For like-for-like
    /// benchmarks; the default is the full report.
    #[arg(long, value_enum, requires = "json")]
    pub only: Option<OnlyArg>,
    /// Print, instead of the report, the wrench matrix fixel analyses for
    /// each file: one JSON line `{"wrenches": [[...], ...]}` (one row per
    /// wrench, torque rows already divided by the torque scale), itself a
    /// valid grasp file, to compare with another tool's matrix.
    #[arg(long, conflicts_with_all = ["batch", "only"])]
    pub wrenches: bool,
    /// The contact normals in the input point out of the part (Dex-Net's
    /// and most meshes' convention); fixel negates them before the
    /// analysis. Without it they point into the part.
    #[arg(long)]
    pub outward_normals: bool,
}

/// The parts of the report `--only` selects.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnlyArg {
    /// Verdict, rank, margin, forces and escape twist.
    Closure,
    /// The Ferrari–Canny epsilon and its direction.
    Epsilon,
}

impl From<OnlyArg> for Only {
    fn from(o: OnlyArg) -> Self {
        match o {
            OnlyArg::Closure => Only::Closure,
            OnlyArg::Epsilon => Only::Epsilon,
        }
    }
}

/// The library's options for these arguments.
pub fn options(args: &Args) -> Options {
    Options {
        normalize: args.normalize,
        epsilon: !args.no_epsilon,
        epsilon_budget: args.epsilon_budget,
    }
}

fn analysis_failed(e: &Error) -> CliError {
    CliError::Internal(format!("analysis failed: {e}"))
}

/// Analyses one grasp and appends its output line (without newline) to `out`:
/// the JSON report with `--json`, else a one-line summary.
fn emit<const W: usize, S: WrenchSource>(
    src: &S,
    args: &Args,
    label: &dyn std::fmt::Display,
    out: &mut Vec<u8>,
) -> Result<(), CliError> {
    src.with_wrenches::<W, _>(args.normalize, |g| {
        let centred = match args.only {
            Some(OnlyArg::Epsilon) => None,
            _ => centred_closure(src, args.normalize)?,
        };
        analysis::compute(
            g,
            centred,
            &options(args),
            args.only.map(Only::from),
            |parts| {
                if args.json {
                    json::write(out, g, parts);
                } else if let Some(c) = parts.closure {
                    let _ = write!(
                        out,
                        "{label}: {} (rank {}/{}, margin {})",
                        Verdict::from(c.verdict).name(),
                        c.rank,
                        c.dim,
                        c.margin.map_or("none".to_string(), |t| format!("{t:.6}"))
                    );
                }
            },
        )
        .map_err(|e| analysis_failed(&e))
    })?
}

pub use crate::rigid::batch::MAX_THREADS;

fn check_args(args: &Args) -> Result<(), CliError> {
    if args.only == Some(OnlyArg::Epsilon) && args.no_epsilon {
        return Err(input_err(
            "--only epsilon and --no-epsilon contradict each other",
        ));
    }
    if let Some(t) = args.threads.filter(|t| !(1..=MAX_THREADS).contains(t)) {
        return Err(input_err(format!(
            "--threads: must be 1..={MAX_THREADS}, got {t}"
        )));
    }
    Ok(())
}

/// Runs `fixel closure`.
pub fn run(args: &Args) -> Result<(), CliError> {
    check_args(args)?;
    if let Some(batch) = &args.batch {
        return batch::run(batch, args);
    }
    let out = std::io::stdout();
    let mut out = out.lock();
    let io = |e: std::io::Error| CliError::Internal(e.to_string());
    let mut buf = Vec::new();
    for path in &args.files {
        let mut grasp: GraspIn = load_known(path, &GRASP_KEYS)?;
        if args.outward_normals {
            grasp.flip_normals();
        }
        let name = path.display().to_string();
        buf.clear();
        if args.wrenches {
            let rows = grasp
                .wrench_rows(args.normalize)
                .map_err(|e| CliError::from(e).at(&name))?;
            let v = serde_json::json!({ "wrenches": rows });
            buf.extend_from_slice(v.to_string().as_bytes());
            buf.push(b'\n');
        } else if args.json {
            by_capacity!(grasp.wrench_count(), emit, &grasp, args, &name, &mut buf)
                .map_err(|e| e.at(&name))?;
            buf.push(b'\n');
        } else {
            let r = analysis::analyse(&grasp, &options(args))
                .map_err(|e| CliError::from(e).at(&name))?;
            buf.extend_from_slice(human(&r, &name).as_bytes());
        }
        out.write_all(&buf).map_err(io)?;
    }
    Ok(())
}

/// The short human-readable report.
pub fn human(r: &Report, name: &str) -> String {
    let mut s = String::new();
    let verdict = match r.closure {
        Verdict::Form => "FORM CLOSED".to_string(),
        Verdict::Relative => format!(
            "RELATIVELY FORM CLOSED in a {}-dimensional subspace",
            r.rank
        ),
        Verdict::NotClosed => "NOT CLOSED".to_string(),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::batch_line as line;
    use crate::io::from_json_str;
    use crate::rigid::analysis::Parts;
    use crate::rigid::grasp::{ContactIn, ModelIn};
    use fixel_core::analyze;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn args() -> Args {
        Args {
            files: Vec::new(),
            batch: None,
            json: true,
            normalize: false,
            no_epsilon: false,
            epsilon_budget: fixel_core::DEFAULT_EPSILON_BUDGET,
            threads: Some(1),
            only: None,
            wrenches: false,
            outward_normals: false,
        }
    }

    fn unit(rng: &mut ChaCha8Rng, d: usize) -> Vec<f64> {
        let v: Vec<f64> = (0..d).map(|_| rng.random_range(-1.0..1.0)).collect();
        let l = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v.iter().map(|x| x / l).collect()
    }

    /// Random grasps of every input shape: planar and spatial contacts under
    /// each model (closed or not, some with a frame), and raw wrenches.
    fn random_grasps(count: usize, seed: u64) -> Vec<GraspIn> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..count)
            .map(|k| {
                let mut g = GraspIn::default();
                match k % 5 {
                    4 => {
                        let dim = rng.random_range(1..=6);
                        let m = rng.random_range(1..=dim + 3);
                        g.wrenches = Some((0..m).map(|_| unit(&mut rng, dim)).collect());
                    }
                    kind => {
                        let d = if kind == 0 { 2 } else { 3 };
                        // Few friction contacts: the epsilon of a non-simplex
                        // grasp enumerates facets, which grows fast with m.
                        let m = if kind >= 2 {
                            rng.random_range(2..=4)
                        } else {
                            rng.random_range(2..=8)
                        };
                        g.contacts = Some(
                            (0..m)
                                .map(|_| {
                                    let p = unit(&mut rng, d);
                                    let mut n: Vec<f64> = p.iter().map(|x| -x).collect();
                                    let t = unit(&mut rng, d);
                                    n.iter_mut().zip(&t).for_each(|(a, b)| *a += 0.4 * b);
                                    let l = n.iter().map(|x| x * x).sum::<f64>().sqrt();
                                    ContactIn {
                                        p,
                                        n: n.iter().map(|x| x / l).collect(),
                                    }
                                })
                                .collect(),
                        );
                        g.model = match kind {
                            2 => ModelIn::Coulomb {
                                mu: rng.random_range(0.1..0.8),
                                edges: rng.random_range(3..=4),
                                axis: None,
                            },
                            3 => ModelIn::SoftFinger {
                                mu: 0.3,
                                edges: 4,
                                torsion: 0.01,
                                axis: None,
                            },
                            _ => ModelIn::Frictionless,
                        };
                        if rng.random_bool(0.3) {
                            g.torque_scale = Some(rng.random_range(0.5..2.0));
                            g.reference_point = Some(unit(&mut rng, d));
                        }
                    }
                }
                g
            })
            .collect()
    }

    /// The hand-written JSON writer gives the bytes serde_json gives for the
    /// `Report` struct (the CLI contract), for every kind of grasp, including
    /// reports with warnings.
    #[test]
    fn writer_matches_serde() {
        let mut grasps = random_grasps(400, 11);
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/grasps");
        for e in std::fs::read_dir(dir).expect("examples") {
            grasps
                .push(load_known(&e.expect("entry").path(), &GRASP_KEYS).expect("example parses"));
        }
        let mut seen_warning = false;
        for (k, g) in grasps.iter().enumerate() {
            for budget in [fixel_core::DEFAULT_EPSILON_BUDGET, 2] {
                let w = g
                    .wrenches_in::<{ crate::rigid::grasp::CAPACITY }>(false)
                    .expect("valid grasp");
                let opts = fixel_core::Options {
                    epsilon: k % 7 != 3,
                    epsilon_budget: budget,
                };
                let a = analyze(&w, &opts).expect("analysis");
                let r = crate::rigid::analysis::report(&w, &a);
                seen_warning |= !r.warnings.is_empty();
                let mut mine = Vec::new();
                json::write(&mut mine, &w, &Parts::from(&a));
                let theirs = serde_json::to_vec(&r).expect("serializes");
                assert_eq!(
                    String::from_utf8_lossy(&mine),
                    String::from_utf8_lossy(&theirs),
                    "grasp {k}"
                );
            }
        }
        assert!(seen_warning, "no case exercised the warnings");
    }

    /// A line read on the fast path gives the very bytes the serde-parsed
    /// grasp gives, compact or pretty-printed, with and without --normalize.
    #[test]
    fn fast_path_gives_the_serde_path_output() {
        let mut fast = line::LineGrasp::default();
        let mut a = args();
        for (k, g) in random_grasps(600, 12).iter().enumerate() {
            a.normalize = k % 2 == 1;
            let text = if k % 3 == 0 {
                serde_json::to_string_pretty(g)
            } else {
                serde_json::to_string(g)
            }
            .expect("serializes");
            assert!(fast.parse(text.as_bytes()), "fast path refused {text}");
            assert_eq!(fast.wrench_count(), g.wrench_count());
            let label = k;
            let mut via_fast = Vec::new();
            let mut via_serde = Vec::new();
            let r1 = by_capacity!(fast.wrench_count(), emit, &fast, &a, &label, &mut via_fast);
            let r2 = by_capacity!(g.wrench_count(), emit, g, &a, &label, &mut via_serde);
            assert_eq!(r1, r2, "{text}");
            assert_eq!(
                String::from_utf8_lossy(&via_fast),
                String::from_utf8_lossy(&via_serde),
                "{text}"
            );
            // The serde path reads the same numbers from the same text
            // (both round correctly), so a line gives one answer either way.
            let reparsed: GraspIn = from_json_str(&text).expect("serde parses");
            let mut via_reparsed = Vec::new();
            let r3 = by_capacity!(
                reparsed.wrench_count(),
                emit,
                &reparsed,
                &a,
                &label,
                &mut via_reparsed
            );
            assert_eq!(r1, r3);
            assert_eq!(via_fast, via_reparsed, "{text}");
        }
    }

    /// `--only` computes the same values as the full report for its fields
    /// and leaves the others null.
    #[test]
    fn only_gives_a_subset_of_the_full_report() {
        let mut a = args();
        for g in random_grasps(200, 13) {
            let mut full = Vec::new();
            a.only = None;
            by_capacity!(g.wrench_count(), emit, &g, &a, &"x", &mut full).expect("full");
            let full: serde_json::Value = serde_json::from_slice(&full).expect("json");
            for (only, kept) in [
                (
                    OnlyArg::Closure,
                    &[
                        "closure",
                        "rank",
                        "c_determinate",
                        "margin",
                        "forces",
                        "escape_twist",
                    ][..],
                ),
                (OnlyArg::Epsilon, &["epsilon", "epsilon_direction"][..]),
            ] {
                a.only = Some(only);
                let mut part = Vec::new();
                by_capacity!(g.wrench_count(), emit, &g, &a, &"x", &mut part).expect("part");
                let part: serde_json::Value = serde_json::from_slice(&part).expect("json");
                let (full, part) = (full.as_object().unwrap(), part.as_object().unwrap());
                assert_eq!(
                    full.keys().collect::<Vec<_>>(),
                    part.keys().collect::<Vec<_>>()
                );
                for (key, v) in part {
                    if key == "warnings" {
                        // Each part keeps the warnings about what it computed.
                        let eps = |w: &&serde_json::Value| {
                            w.as_str().is_some_and(|w| w.starts_with("epsilon"))
                        };
                        let want: Vec<_> = full[key]
                            .as_array()
                            .unwrap()
                            .iter()
                            .filter(|w| eps(w) == (only == OnlyArg::Epsilon))
                            .collect();
                        assert_eq!(v.as_array().unwrap().iter().collect::<Vec<_>>(), want);
                    } else if kept.contains(&key.as_str())
                        || ["dim", "wrenches", "torque_scale"].contains(&key.as_str())
                    {
                        assert_eq!(v, &full[key], "{only:?} {key}");
                    } else {
                        assert!(v.is_null(), "{only:?} {key} = {v}");
                    }
                }
            }
        }
    }
}
