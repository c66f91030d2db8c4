//! `fixel design`: choose locators, a clamp and supports from candidate
//! fixel sites (Xiong, Ding & Wang §5; see [`crate::elastic::design`]).

use crate::cmd::{GraspOpts, emit, write_output};
use crate::elastic::design::{Design, DesignIn, Report, analyse};
use crate::error::CliError;
use crate::io::load;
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
    let pts: Vec<[f64; 2]> = input.candidates.iter().map(|c| [c.p[0], c.p[1]]).collect();
    let mut all = pts.clone();
    if let Some(o) = &input.outer {
        all.extend(o.iter().copied());
    }
    let (x0, x1) = all
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[0]), b.max(p[0])));
    let (y0, y1) = all
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[1]), b.max(p[1])));
    let (w, h, pad) = (520.0, 520.0, 70.0);
    let sc = ((w - 2.0 * pad) / (x1 - x0).max(1e-9)).min((h - 2.0 * pad) / (y1 - y0).max(1e-9));
    let tx = |x: f64| pad + (x - x0) * sc;
    let ty = |y: f64| h - pad - (y - y0) * sc;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    if let Some(o) = &input.outer {
        let p: Vec<String> = o
            .iter()
            .map(|q| format!("{:.2},{:.2}", tx(q[0]), ty(q[1])))
            .collect();
        s += &format!(
            "<polygon points=\"{}\" fill=\"#eeeeee\" stroke=\"black\"/>\n",
            p.join(" ")
        );
    }
    let arrow = 0.12 * (x1 - x0).max(y1 - y0);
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
        let (px, py) = (c.p[0], c.p[1]);
        let (nx, ny) = (c.n[0], c.n[1]);
        s += &format!(
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{color}\" stroke-width=\"2\"/>\n<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"4\" fill=\"{color}\"/>\n<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"12\" font-family=\"sans-serif\" fill=\"{color}\">{tag}{i}</text>\n",
            tx(px - arrow * nx),
            ty(py - arrow * ny),
            tx(px),
            ty(py),
            tx(px),
            ty(py),
            tx(px - arrow * nx) + 4.0,
            ty(py - arrow * ny) - 4.0
        );
    }
    s += &format!(
        "<text x=\"10\" y=\"20\" font-size=\"13\" font-family=\"sans-serif\">fixture: locators {:?}, clamp {}, supports {:?}; {} closure</text>\n</svg>\n",
        d.locators,
        d.clamp,
        d.supports.iter().map(|x| x.index).collect::<Vec<_>>(),
        d.closure
    );
    s
}

/// Runs `fixel design`.
pub fn run(args: &Args) -> Result<(), CliError> {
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
