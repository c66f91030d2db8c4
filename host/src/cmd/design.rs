//! `fixel design`: choose locators, a clamp and supports from candidate
//! fixel sites (Xiong, Ding & Wang §5; see [`crate::design`]).

use crate::cmd::elastic::PerWrench;
use crate::cmd::{GraspOpts, emit, write_output};
use crate::design::{Design, Problem, Role, design};
use crate::error::{CliError, input_err};
use crate::grasp::GraspIn;
use crate::input::load;
use serde::{Deserialize, Serialize};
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

/// A candidate site.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CandidateIn {
    /// Point.
    pub p: Vec<f64>,
    /// Inward unit normal.
    pub n: Vec<f64>,
    /// "any" (default) | "locator" | "clamp" | "support".
    #[serde(default)]
    pub role: Role,
}

/// The input of `fixel design`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DesignIn {
    /// Candidate sites, all planar or all spatial.
    pub candidates: Vec<CandidateIn>,
    /// Optional part outline (planar) for the SVG.
    #[serde(default)]
    pub outer: Option<Vec<[f64; 2]>>,
    /// Stiffness per candidate (default 1).
    #[serde(default)]
    pub stiffness: Option<PerWrench>,
    /// Clamp force of the preload (default 1).
    #[serde(default)]
    pub clamp_force: Option<f64>,
    /// Task loads (external wrenches on the part).
    #[serde(default)]
    pub loads: Vec<Vec<f64>>,
    /// Most supports to add (default 2).
    #[serde(default)]
    pub supports: Option<usize>,
    /// Torque length scale L.
    #[serde(default)]
    pub torque_scale: Option<f64>,
    /// Torque reference point.
    #[serde(default)]
    pub reference_point: Option<Vec<f64>>,
    /// Free-form description.
    #[serde(default)]
    pub description: Option<String>,
}

/// The JSON report.
#[derive(Serialize, Debug)]
pub struct Report {
    /// Whether a fixture was found.
    pub found: bool,
    /// Why not, when none was found.
    pub reason: Option<String>,
    /// The design.
    #[serde(flatten)]
    pub design: Option<Design>,
}

/// Builds the problem from the input.
pub fn problem(input: &DesignIn, normalize: bool) -> Result<Problem, CliError> {
    let grasp = GraspIn {
        contacts: Some(
            input
                .candidates
                .iter()
                .map(|c| crate::grasp::ContactIn {
                    p: c.p.clone(),
                    n: c.n.clone(),
                })
                .collect(),
        ),
        torque_scale: input.torque_scale,
        reference_point: input.reference_point.clone(),
        ..GraspIn::default()
    };
    // Frictionless contacts: the candidates' wrench matrix is the grasp's.
    // Points and normals are validated with field names (reported as `contacts`).
    let g = grasp.wrenches(normalize).map_err(|e| match e {
        CliError::Input(m) => CliError::Input(m.replace("contacts", "candidates")),
        o => o,
    })?;
    let stiffness = match &input.stiffness {
        None => vec![1.0; g.len()],
        Some(k) => k.expand(g.len(), "stiffness", "candidate")?,
    };
    if let Some(i) = stiffness.iter().position(|k| !(k.is_finite() && *k > 0.0)) {
        return Err(input_err(format!(
            "field `stiffness[{i}]`: must be a finite number > 0"
        )));
    }
    let clamp_force = input.clamp_force.unwrap_or(1.0);
    if !(clamp_force.is_finite() && clamp_force > 0.0) {
        return Err(input_err(
            "field `clamp_force`: must be a finite number > 0",
        ));
    }
    for (i, w) in input.loads.iter().enumerate() {
        if w.len() != g.dim() || !w.iter().all(|x| x.is_finite()) {
            return Err(input_err(format!(
                "field `loads[{i}]`: must be {} finite numbers",
                g.dim()
            )));
        }
    }
    Ok(Problem {
        g,
        roles: input.candidates.iter().map(|c| c.role).collect(),
        stiffness,
        clamp_force,
        loads: input.loads.clone(),
        max_supports: input.supports.unwrap_or(2),
    })
}

/// Analyses a design input.
pub fn analyse(input: &DesignIn, normalize: bool) -> Result<Report, CliError> {
    let p = problem(input, normalize)?;
    Ok(match design(&p) {
        Ok(d) => Report {
            found: true,
            reason: None,
            design: Some(d),
        },
        Err(r) => Report {
            found: false,
            reason: Some(r),
            design: None,
        },
    })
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
    let r = analyse(&input, args.opts.normalize).map_err(|e| e.at(&place))?;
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
