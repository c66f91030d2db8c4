//! `fixel elastic`: stiffness, effective forces, preload, tolerable motions
//! and allowable loads of an elastic grasp (Xiong, Ding & Wang §4;
//! ALGORITHMS.md §2.6–2.8). Sign convention: an external load w is balanced
//! by Gλ = −w (see [`fixel_core::elastic`]).

use crate::cmd::{GraspOpts, check_outputs, emit, write_output};
use crate::elastic::analysis::{ElasticIn, Report, analyse};
use crate::elastic::slice_svg;
use crate::error::{CliError, input_err};
use crate::io::{parse_elastic, read_text};
use std::path::{Path, PathBuf};

/// Arguments of `fixel elastic`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Elastic grasp file (JSON or TOML): a `fixel closure` grasp plus
    /// `stiffness`, `preload` (\[λ0_i\] or "auto" with `limit`), optional
    /// `force_limit`, `wrench`, `twist`, `directions`, `slice`, `accuracy`.
    pub file: PathBuf,
    /// `--json`, `--normalize`.
    #[command(flatten)]
    pub opts: GraspOpts,
    /// Write an SVG picture of the 2-D allowable-load slice to this file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

/// Reads an elastic input file (JSON or TOML): [`parse_elastic`] of its text.
pub fn load_input(path: &Path) -> Result<ElasticIn, CliError> {
    parse_elastic(&read_text(path)?, path)
}

/// Runs `fixel elastic`.
pub fn run(args: &Args) -> Result<(), CliError> {
    check_outputs(&[("--svg", args.svg.as_deref())])?;
    let place = args.file.display().to_string();
    let input = load_input(&args.file)?;
    let r = analyse(&input, args.opts.normalize).map_err(|e| CliError::from(e).at(&place))?;
    if let Some(path) = &args.svg {
        let s = r
            .load_slice
            .as_ref()
            .filter(|s| s.axes.len() == 2)
            .ok_or_else(|| {
                input_err(format!(
                    "{place}: --svg needs a 2-axis `slice` in the input"
                ))
            })?;
        write_output(
            path,
            &slice_svg(s, [&r.axes[s.axes[0]], &r.axes[s.axes[1]]]),
        )?;
    }
    emit(args.opts.json, &r, || human(&r, &place))
}

fn fv(v: &[f64]) -> String {
    let p: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", p.join(", "))
}

/// The short human-readable report.
pub fn human(r: &Report, name: &str) -> String {
    let mut s = format!(
        "{name}: elastic grasp, {} wrenches, rank {}/{}\n  preload {}\n",
        r.wrenches,
        r.rank,
        r.dim,
        fv(&r.preload)
    );
    if let (Some(l), Some(t)) = (&r.effective_forces, &r.total_forces) {
        s += &format!("  effective forces {}\n  total forces {}\n", fv(l), fv(t));
    }
    if let Some(b) = r.in_allowable_load {
        s += &format!("  load allowable: {b}\n");
    }
    if let Some(b) = r.in_tolerable_motion {
        s += &format!("  motion tolerable: {b}\n");
    }
    for c in &r.load_capacity {
        s += &format!(
            "  capacity along {}: {} ({} of contact {})\n",
            fv(&c.direction),
            c.scale.map_or("unbounded".into(), |t| format!("{t:.6}")),
            c.limit.unwrap_or("-"),
            c.limiting_contact.map_or("-".into(), |x| x.to_string())
        );
    }
    if let Some(d) = &r.motion_polytope {
        s += &format!(
            "  D0: {} vertices, volume {:.6}\n",
            d.vertices.len(),
            d.volume
        );
    }
    if let Some(f) = &r.load_polytope {
        s += &format!(
            "  ALP: {} vertices, volume {:.6}\n",
            f.vertices.len(),
            f.volume
        );
    }
    if let Some(sl) = &r.load_slice {
        s += &format!(
            "  ALP slice: {} vertices, {}\n",
            sl.vertices.len(),
            sl.area.map_or_else(
                || format!("volume {:.6}", sl.volume.unwrap_or(f64::NAN)),
                |a| format!("area {a:.6}")
            )
        );
    }
    for w in &r.warnings {
        s += &format!("  warning: {w}\n");
    }
    s
}
