//! `fixel unilateral`: a unilateral fixture for a sheet-metal part
//! (primary grooved jaws in holes + pushing secondary supports).

use crate::cmd::{check_outputs, emit, write_output};
use crate::error::{CliError, input_err};
use crate::io::load;
use crate::sheet::{Fixture, SheetFile, plan, svg};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Arguments of `fixel unilateral`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The sheet file (JSON or TOML): outline, holes, material, jaw radius,
    /// loads, tolerances, stay-in / stay-out regions, search bounds.
    pub sheet: PathBuf,
    /// Print one JSON object instead of a report.
    #[arg(long)]
    pub json: bool,
    /// Write an SVG of the sheet, its deflection map, the jaws and supports.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Override `search.max_supports`.
    #[arg(long)]
    pub max_supports: Option<usize>,
    /// Override `search.branching` (children tried per tree node).
    #[arg(long)]
    pub branching: Option<usize>,
    /// Override `search.max_nodes`.
    #[arg(long)]
    pub max_nodes: Option<usize>,
    /// Override `search.max_memory` (GB): the most memory the plate model
    /// may take; a finer mesh is refused with its estimate before meshing.
    #[arg(long, value_name = "GB", allow_negative_numbers = true)]
    pub max_memory: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `fixel unilateral`.
pub fn run(args: &Args) -> Result<(), CliError> {
    check_outputs(&[("--svg", args.svg.as_deref())])?;
    let mut sheet: SheetFile = load(&args.sheet)?;
    if let Some(m) = args.max_supports {
        sheet.search.max_supports = m;
    }
    if let Some(b) = args.branching {
        sheet.search.branching = b;
    }
    if let Some(n) = args.max_nodes {
        sheet.search.max_nodes = n;
    }
    if let Some(g) = args.max_memory {
        if !(g.is_finite() && g > 0.0) {
            return Err(input_err(format!(
                "--max-memory: must be a positive number of GB, got {g}"
            )));
        }
        sheet.search.max_memory = g;
    }
    let pb = if args.quiet {
        ProgressBar::hidden()
    } else {
        let pb = ProgressBar::new_spinner();
        pb.set_style(
            ProgressStyle::with_template("{spinner} {elapsed} {msg} {pos} tree nodes")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        pb
    };
    let progress = |m: &str| pb.set_message(m.to_string());
    let tick = |n: usize| pb.set_position(n as u64);
    let fx: Fixture = plan(&sheet, &progress, &tick)
        .map_err(|e| CliError::from(e).at(&args.sheet.display().to_string()))?;
    pb.finish_and_clear();
    if let Some(path) = &args.svg {
        let place = args.sheet.display().to_string();
        write_output(
            path,
            &svg(&sheet, &fx).map_err(|e| CliError::from(e).at(&place))?,
        )?;
    }
    emit(args.json, &fx, || {
        human(&fx, &args.sheet.display().to_string())
    })
}

/// The short human-readable report.
pub fn human(fx: &Fixture, name: &str) -> String {
    let mut s = format!(
        "{name}: mesh {} nodes / {} triangles, {} candidate sites, {} primary pairs\n",
        fx.mesh[0],
        fx.mesh[1],
        fx.sites,
        fx.primaries.len()
    );
    if let Some(p) = &fx.primary {
        s += &format!(
            "primary jaws: ({:.2}, {:.2}) – ({:.2}, {:.2}), Q = {:.5} (R_x {:.5}, R_y {:.5}, R_z {:.5})\n",
            p.a[0], p.a[1], p.b[0], p.b[1], p.quality, p.r[0], p.r[1], p.r[2]
        );
    }
    for (q, r) in fx.supports.iter().zip(fx.reactions.iter()) {
        s += &format!("support at ({:.2}, {:.2}), reaction {:.1}\n", q[0], q[1], r);
    }
    for l in &fx.loads {
        let a = &l.at;
        s += &format!(
            "load {} at ({:.2}, {:.2}): |w| {:.4} / tol {:.4} = {:.3}",
            l.kind.as_deref().unwrap_or(""),
            a.point[0],
            a.point[1],
            a.deflection,
            a.tolerance,
            a.ratio
        );
        if let Some(z) = &l.zone_worst {
            s += &format!(
                "; its zone's worst ({:.2}, {:.2}): {:.3}",
                z.point[0], z.point[1], z.ratio
            );
        }
        s.push('\n');
    }
    s += &format!(
        "max |w| = {:.4}, max |w|/tol = {:.3} ({}), tree: {} nodes visited, depth {}, {:.2} s\n",
        fx.max_deflection,
        fx.max_ratio,
        if fx.tolerance_met {
            "tolerances met"
        } else {
            "tolerances not met"
        },
        fx.tree.nodes_visited,
        fx.tree.depth,
        fx.seconds
    );
    for r in &fx.refinement {
        s += &format!(
            "re-checked on a mesh of {} nodes / {} triangles (max_area {}): max |w|/tol = {:.3} ({})\n",
            r.mesh[0],
            r.mesh[1],
            r.max_area,
            r.max_ratio,
            if r.tolerance_met { "met" } else { "not met" }
        );
    }
    if let Some(m) = &fx.message {
        s += &format!("{m}\n");
    }
    s
}
