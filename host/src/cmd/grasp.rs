//! `fixel grasp`: grasps sampled on a 3-D mesh and ranked.

use crate::cmd::{check_outputs, emit, write_output};
use crate::error::{CliError, input_err};
use crate::io::gltf::glb;
use crate::io::views::{Marks, three_views};
use crate::sampling::rank::Stage;
use crate::sampling::report::{Report, report};
use crate::sampling::{Ask, Contact, SampleError, sample};
use crate::solid::{Solid, SolidError, Units};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// The contact models `--contact` names.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactArg {
    /// Coulomb point contacts (the cone by `--edges` edges).
    Coulomb,
    /// fixel's soft fingers: torsion up to `--torsion` × the normal force.
    SoftFinger,
    /// Dex-Net's soft fingers: pure moments ±π r² μ n, r = `--radius`.
    SoftPatch,
}

/// Arguments of `fixel grasp`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The part: a closed triangle mesh, STL (binary or ASCII) or OBJ.
    pub mesh: PathBuf,
    /// The mesh's length unit: mm, cm, m or in. Lengths in and out are in
    /// it; it sets the defaults given in metres (the 5 mm finger radius).
    #[arg(long, default_value = "mm")]
    pub units: String,
    /// Fingers: 2 (parallel jaws, antipodal sampling; the default), 3 or 4 (contact sets).
    #[arg(long)]
    pub fingers: Option<usize>,
    /// Grasps to find: antipodal ones (2 fingers) or closed sets (3, 4); default 100.
    #[arg(long)]
    pub samples: Option<usize>,
    /// The most attempts spent finding them (default 100 × samples).
    #[arg(long)]
    pub attempts: Option<usize>,
    /// Contact model (default: soft-patch for 2 fingers, as Dex-Net; coulomb for 3 and 4).
    #[arg(long, value_enum)]
    pub contact: Option<ContactArg>,
    /// Friction coefficient (default 0.5).
    #[arg(long)]
    pub mu: Option<f64>,
    /// Friction cone edges, 3..=16 (default 8).
    #[arg(long)]
    pub edges: Option<u8>,
    /// Soft-patch contact radius (default 5 mm, Dex-Net's).
    #[arg(long)]
    pub radius: Option<f64>,
    /// Soft-finger torsion coefficient, a length (default 2/3 μ × 5 mm:
    /// a uniformly pressed disc of that radius).
    #[arg(long)]
    pub torsion: Option<f64>,
    /// The first cone edge leans along this direction's projection on each
    /// tangent plane (`1,0,0` is Dex-Net's); default: fixel's basis.
    #[arg(
        long,
        value_name = "X,Y,Z",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub axis: Option<Vec<f64>>,
    /// Widest jaw opening (2 fingers; default: any).
    #[arg(long)]
    pub max_width: Option<f64>,
    /// Torque scale L: torques about the centre of mass are divided by it
    /// (default: the farthest vertex from the centre of mass).
    #[arg(long)]
    pub torque_scale: Option<f64>,
    /// Monte Carlo trials per grasp for the robustness score (0: none; default 20).
    #[arg(long)]
    pub trials: Option<usize>,
    /// Position error per axis of the jaws' centre or of each finger
    /// (default: 1 % of the bounding-box diagonal).
    #[arg(long)]
    pub position_sigma: Option<f64>,
    /// Tilt of the jaw line, radians (default 0.05).
    #[arg(long)]
    pub rotation_sigma: Option<f64>,
    /// Relative error of the friction coefficient (default 0.1).
    #[arg(long)]
    pub mu_sigma: Option<f64>,
    /// Also the mean epsilon over the trials (a hull a trial: about 20
    /// times the cost of the closure test the robustness needs).
    #[arg(long)]
    pub robust_epsilon: bool,
    /// Seed of every random stream (default 0; results do not depend on --threads).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads, 1..=256 (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Grasps listed (default: all found; the text report shows 20 at most).
    #[arg(long)]
    pub top: Option<usize>,
    /// Print one JSON object instead of a report.
    #[arg(long)]
    pub json: bool,
    /// Write three views of the part with the best grasps (SVG).
    #[arg(long, value_name = "FILE.svg")]
    pub svg: Option<PathBuf>,
    /// Write the part with the best grasps as binary glTF, in metres.
    #[arg(long, value_name = "FILE.glb")]
    pub gltf: Option<PathBuf>,
    /// Grasps drawn in --svg and --gltf.
    #[arg(long, default_value_t = 3)]
    pub show: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `fixel grasp`.
pub fn run(args: &Args) -> Result<(), CliError> {
    check_outputs(&[
        ("--svg", args.svg.as_deref()),
        ("--gltf", args.gltf.as_deref()),
    ])?;
    let units = Units::parse(&args.units).ok_or_else(|| {
        input_err(format!(
            "--units: `{}` is not one of mm, cm, m, in",
            args.units
        ))
    })?;
    let solid = Solid::load(&args.mesh, units).map_err(solid_err)?;
    let req = ask(args)?.request(&solid).map_err(sample_err)?;
    let bar = progress_bar(args.quiet);
    let sampled = sample(&solid, &req, &|stage, done, of| {
        let msg = match stage {
            Stage::Sampling => "sampling attempts",
            Stage::Evaluating => "evaluating trials",
        };
        bar.set_message(msg);
        bar.set_length(of as u64);
        bar.set_position(done as u64);
    })
    .map_err(sample_err)?;
    bar.finish_and_clear();
    let shown: Vec<_> = sampled
        .grasps
        .iter()
        .take(args.show)
        .map(|g| g.candidate.contacts.clone())
        .collect();
    write_pictures(
        &solid,
        &Marks::ranked(&shown),
        args.svg.as_deref(),
        args.gltf.as_deref(),
    )?;
    let name = args.mesh.display().to_string();
    let r = report(
        &solid,
        &name,
        &req,
        &sampled,
        args.top.unwrap_or(usize::MAX),
    );
    emit(args.json, &r, || human(&r))
}

/// Writes the three views and the glTF of `solid` with `marks`, where asked.
pub fn write_pictures(
    solid: &Solid,
    marks: &[Marks],
    svg: Option<&std::path::Path>,
    gltf: Option<&std::path::Path>,
) -> Result<(), CliError> {
    if let Some(path) = svg {
        write_output(path, &three_views(solid, marks))?;
    }
    if let Some(path) = gltf {
        let bytes = glb(solid, marks).map_err(|e| CliError::Internal(e.to_string()))?;
        std::fs::write(path, bytes)
            .map_err(|e| input_err(format!("{}: cannot write: {e}", path.display())))?;
    }
    Ok(())
}

/// A bad request is the user's to fix (exit 2); a failed analysis is ours (1).
pub fn sample_err(e: SampleError) -> CliError {
    match e {
        SampleError::Invalid(m) => input_err(m),
        SampleError::Analysis(m) => CliError::Internal(m),
    }
}

/// A mesh that cannot be used is the user's input to fix (exit 2).
pub fn solid_err(e: SolidError) -> CliError {
    input_err(e.to_string())
}

fn progress_bar(quiet: bool) -> ProgressBar {
    if quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        return ProgressBar::hidden();
    }
    ProgressBar::new(1).with_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    )
}

/// What the arguments ask (the engine fills in the defaults).
fn ask(args: &Args) -> Result<Ask, CliError> {
    let axis = match args.axis.as_deref() {
        None => None,
        Some([x, y, z]) => Some([*x, *y, *z]),
        Some(_) => return Err(input_err("--axis: give three numbers, x,y,z")),
    };
    Ok(Ask {
        fingers: args.fingers,
        samples: args.samples,
        attempts: args.attempts,
        contact: args.contact.map(|c| match c {
            ContactArg::Coulomb => Contact::Coulomb,
            ContactArg::SoftFinger => Contact::SoftFinger,
            ContactArg::SoftPatch => Contact::SoftPatch,
        }),
        mu: args.mu,
        edges: args.edges,
        radius: args.radius,
        torsion: args.torsion,
        axis,
        max_width: args.max_width,
        torque_scale: args.torque_scale,
        trials: args.trials,
        position_sigma: args.position_sigma,
        rotation_sigma: args.rotation_sigma,
        mu_sigma: args.mu_sigma,
        robust_epsilon: args.robust_epsilon,
        seed: args.seed,
        threads: args.threads,
    })
}

/// The text report: the mesh, then the best 20 grasps.
pub fn human(r: &Report) -> String {
    let m = &r.mesh;
    let u = m.units.name();
    let mut s = format!(
        "{}: {} triangles, volume {:.6e} {u}³, area {:.6e} {u}², centre of mass ({:.6}, {:.6}, {:.6})\n",
        m.file, m.triangles, m.volume, m.area, m.com[0], m.com[1], m.com[2]
    );
    s += &format!(
        "{} grasps of {} fingers in {} attempts (wanted {}), torque scale {:.6} {u}\n",
        r.found, r.fingers, r.attempts, r.samples, r.torque_scale
    );
    for g in r.grasps.iter().take(20) {
        let pts: Vec<String> = g
            .contacts
            .iter()
            .map(|c| format!("({:.4}, {:.4}, {:.4})", c.p[0], c.p[1], c.p[2]))
            .collect();
        s += &format!(
            "{:>3}. {:<5} eps={:.5} robust={} {}{}\n",
            g.rank,
            g.closure,
            g.epsilon,
            g.robustness.map_or("-".into(), |x| format!("{x:.2}")),
            pts.join(" "),
            g.jaw
                .as_ref()
                .map_or(String::new(), |j| format!(" width={:.4}", j.width))
        );
    }
    if r.grasps.len() > 20 {
        s += &format!("... {} more (use --json)\n", r.grasps.len() - 20);
    }
    s
}
