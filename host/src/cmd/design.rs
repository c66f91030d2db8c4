//! `fixel design`: choose locators, a clamp and supports from candidate
//! fixel sites (Xiong, Ding & Wang §5; see [`crate::elastic::design`]).

use crate::cmd::{GraspOpts, check_outputs, emit, write_output};
use crate::elastic::design::{Design, DesignIn, Report, analyse};
use crate::error::CliError;
use crate::geom::bounds;
use crate::io::load;
use crate::io::svg::{Canvas, Frame};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `fixel design`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Design file (JSON or TOML): `candidates` [{p, n, role}], optional
    /// `outer` (part outline for the picture), `stiffness`, `clamp_force`,
    /// `loads`, `supports`, `torque_scale`, `reference_point`.
    pub file: PathBuf,
    /// `--json`, `--normalize`.
    #[command(flatten)]
    pub opts: GraspOpts,
    /// Write an SVG of the chosen fixture (planar parts; spatial ones are drawn in x–y).
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

/// An SVG of the fixture: outline, candidates (grey), locators (blue),
/// clamp (red), supports (green), arrows along the inward normals.
pub fn svg(input: &DesignIn, d: &Design) -> String {
    let pts = input.candidates.iter().map(|c| [c.p[0], c.p[1]]);
    let outline = input.outer.iter().flatten().copied();
    let (lo, hi) = bounds(pts.chain(outline));
    let (w, h, pad) = (520.0, 520.0, 70.0);
    let f = Frame::fit_in(lo, hi, w, h, pad);
    let mut s = Canvas::new(w, h);
    if let Some(o) = &input.outer {
        let _ = writeln!(
            s,
            "<polygon points=\"{}\" fill=\"#eeeeee\" stroke=\"black\"/>",
            f.points(o.iter().copied())
        );
    }
    let arrow = 0.12 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    for (i, c) in input.candidates.iter().enumerate() {
        let (color, tag) = if d.locators.contains(&i) {
            ("#1f5fbf", "L")
        } else if d.clamp == i {
            ("#c02020", "C")
        } else if d.supports.iter().any(|x| x.index == i) {
            ("#208020", "S")
        } else {
            ("#999999", "")
        };
        let (px, py) = f.at([c.p[0], c.p[1]]);
        let (tx, ty) = f.at([c.p[0] - arrow * c.n[0], c.p[1] - arrow * c.n[1]]);
        let _ = writeln!(
            s,
            "<line x1=\"{tx:.2}\" y1=\"{ty:.2}\" x2=\"{px:.2}\" y2=\"{py:.2}\" stroke=\"{color}\" stroke-width=\"2\"/>\n<circle cx=\"{px:.2}\" cy=\"{py:.2}\" r=\"4\" fill=\"{color}\"/>\n<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"12\" font-family=\"sans-serif\" fill=\"{color}\">{tag}{i}</text>",
            tx + 4.0,
            ty - 4.0
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"10\" y=\"20\" font-size=\"13\" font-family=\"sans-serif\">fixture: locators {:?}, clamp {}, supports {:?}; {} closure</text>",
        d.locators,
        d.clamp,
        d.supports.iter().map(|x| x.index).collect::<Vec<_>>(),
        d.closure
    );
    s.finish()
}

/// Runs `fixel design`.
pub fn run(args: &Args) -> Result<(), CliError> {
    check_outputs(&[("--svg", args.svg.as_deref())])?;
    let place = args.file.display().to_string();
    let input: DesignIn = load(&args.file)?;
    let r = analyse(&input, args.opts.normalize).map_err(|e| CliError::from(e).at(&place))?;
    if let (Some(path), Some(d)) = (&args.svg, &r.design) {
        write_output(path, &svg(&input, d))?;
    }
    emit(args.opts.json, &r, || human(&r, &place))
}

/// The one-line human-readable report.
pub fn human(r: &Report, place: &str) -> String {
    match (&r.design, &r.reason) {
        (Some(d), _) => format!(
            "{place}: fixture found: locators {:?} (score {:.6}), clamp {}, supports {:?}; {} closure, rank {}\n",
            d.locators,
            d.locating_score,
            d.clamp,
            d.supports.iter().map(|x| x.index).collect::<Vec<_>>(),
            d.closure,
            d.dim
        ),
        (None, Some(why)) => format!("{place}: no fixture: {why}\n"),
        (None, None) => format!("{place}: no fixture\n"),
    }
}
