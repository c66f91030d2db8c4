//! `fixel design`: choose locators, a clamp and supports from candidate
//! fixel sites (Xiong, Ding & Wang §5; see [`crate::elastic::design`]).

use crate::cmd::grasp::{solid_err, write_pictures};
use crate::cmd::{GraspOpts, check_outputs, emit, write_output};
use crate::elastic::design::{Design, DesignIn, Report, analyse};
use crate::elastic::sites::{Layout, MAX_SITES, MeshDesign, MeshReport, design_on_mesh};
use crate::error::{CliError, input_err};
use crate::geom::bounds;
use crate::io::load;
use crate::io::svg::{Canvas, Frame};
use crate::io::views::Marks;
use crate::solid::{Solid, Units};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `fixel design`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Design file (JSON or TOML): `candidates` [{p, n, role}], optional
    /// `outer` (part outline for the picture), `stiffness`, `clamp_force`,
    /// `loads`, `supports`, `torque_scale`, `reference_point`. Or a closed
    /// mesh (.stl, .obj): candidate sites are made on its surface (--sites).
    pub file: PathBuf,
    /// `--json`, `--normalize`.
    #[command(flatten)]
    pub opts: GraspOpts,
    /// Write an SVG of the chosen fixture (planar parts; spatial ones are
    /// drawn in x–y; meshes in three views).
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Meshes: the fixture as binary glTF, in metres.
    #[arg(long, value_name = "FILE.glb")]
    pub gltf: Option<PathBuf>,
    /// Meshes (.stl, .obj): the length unit, mm, cm, m or in.
    #[arg(long, default_value = "mm")]
    pub units: String,
    /// Meshes: candidate sites: `321` (3-2-1 datums on the three largest
    /// mutually square flat faces, clamp sites on the other flat faces) or
    /// `sample` (--site-count sites drawn over the surface, any role).
    #[arg(long, default_value = "321")]
    pub sites: String,
    /// Meshes: candidate sites on surface regions instead: a JSON list of
    /// {"point": [x, y, z], "radius": r, "role": "any"|"locator"|"clamp"|"support", "sites": k}.
    #[arg(long, value_name = "FILE.json")]
    pub regions: Option<PathBuf>,
    /// Meshes: sites drawn with `--sites sample`.
    #[arg(long, default_value_t = 40)]
    pub site_count: usize,
    /// Meshes: seed of the site sampling.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Meshes: a task load, 6 numbers FX,FY,FZ,MX,MY,MZ (moments about the
    /// centre of mass, divided by the torque scale); repeat for more.
    #[arg(long, value_name = "W", allow_hyphen_values = true)]
    pub load: Vec<String>,
    /// Meshes: the clamp's force (default 1).
    #[arg(long)]
    pub clamp_force: Option<f64>,
    /// Meshes: most supports (default 2).
    #[arg(long)]
    pub supports: Option<usize>,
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
    check_outputs(&[
        ("--svg", args.svg.as_deref()),
        ("--gltf", args.gltf.as_deref()),
    ])?;
    let place = args.file.display().to_string();
    let ext = args
        .file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if matches!(ext.as_deref(), Some("stl" | "obj")) {
        return on_mesh(args, &place);
    }
    if args.gltf.is_some() {
        return Err(input_err("--gltf: only for meshes (.stl, .obj)"));
    }
    let input: DesignIn = load(&args.file)?;
    let r = analyse(&input, args.opts.normalize).map_err(|e| CliError::from(e).at(&place))?;
    if let (Some(path), Some(d)) = (&args.svg, &r.design) {
        write_output(path, &svg(&input, d))?;
    }
    emit(args.opts.json, &r, || human(&r, &place))
}

/// `fixel design MESH`: sites on the mesh, then the same design.
fn on_mesh(args: &Args, place: &str) -> Result<(), CliError> {
    let units = Units::parse(&args.units).ok_or_else(|| {
        input_err(format!(
            "--units: `{}` is not one of mm, cm, m, in",
            args.units
        ))
    })?;
    let layout = match (&args.regions, args.sites.as_str()) {
        (Some(path), _) => Layout::Regions(crate::io::load(path)?),
        (None, sites) => match sites {
            "321" => Layout::ThreeTwoOne,
            "sample" if (7..=MAX_SITES).contains(&args.site_count) => {
                Layout::Sampled(args.site_count)
            }
            "sample" => {
                return Err(input_err(format!(
                    "--site-count: must be 7..={MAX_SITES}, got {}",
                    args.site_count
                )));
            }
            s => {
                return Err(input_err(format!(
                    "--sites: `{s}` is not one of 321, sample"
                )));
            }
        },
    };
    let solid = Solid::load(&args.file, units).map_err(solid_err)?;
    let ask = MeshDesign {
        layout,
        seed: args.seed,
        loads: loads(&args.load)?,
        clamp_force: args.clamp_force,
        supports: args.supports,
    };
    let r = design_on_mesh(&solid, place, &ask).map_err(|m| input_err(format!("{place}: {m}")))?;
    let marks = fixture_marks(&r);
    write_pictures(&solid, &marks, args.svg.as_deref(), args.gltf.as_deref())?;
    emit(args.opts.json, &r, || human(&r.design, place))
}

/// The `--load` values: six numbers each.
fn loads(given: &[String]) -> Result<Vec<Vec<f64>>, CliError> {
    given
        .iter()
        .map(|w| {
            let v: Vec<f64> = w.split(',').filter_map(|x| x.trim().parse().ok()).collect();
            if v.len() == 6 && w.split(',').count() == 6 && v.iter().all(|x| x.is_finite()) {
                Ok(v)
            } else {
                Err(input_err(format!(
                    "--load: `{w}` is not 6 finite numbers FX,FY,FZ,MX,MY,MZ"
                )))
            }
        })
        .collect()
}

/// Locators blue, clamp red, supports green, unused sites grey.
fn fixture_marks(r: &MeshReport) -> Vec<Marks> {
    let site = |i: usize| {
        let c = &r.candidates[i];
        let v = |x: &[f64]| [x[0], x[1], x[2]];
        (v(&c.p), v(&c.n))
    };
    let group = |colour: &str, idx: Vec<usize>| Marks {
        colour: colour.into(),
        contacts: idx.into_iter().map(site).collect(),
        joined: false,
    };
    let Some(d) = &r.design.design else {
        return vec![group("#999", (0..r.candidates.len()).collect())];
    };
    let used: Vec<usize> = d.fixture.clone();
    vec![
        group("#1f5fbf", d.locators.clone()),
        group("#c02020", vec![d.clamp]),
        group("#208020", d.supports.iter().map(|s| s.index).collect()),
        group(
            "#aaa",
            (0..r.candidates.len())
                .filter(|i| !used.contains(i))
                .collect(),
        ),
    ]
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
