//! Plans of every kind: a catalog part ([`PartEntry`]) and the planner it
//! names ([`Planned`]) give the [`Plan`] a controller checks.
//!
//! Each kind calls the same library function as its CLI subcommand, with
//! the same defaults, so a plan carries what the subcommand prints (in f32):
//!
//! | `Planned` | subcommand | the plan's spec |
//! |---|---|---|
//! | `grasp` | `fixel closure` | [`Spec::Grasp`]: margin and σ_min thresholds |
//! | `jaws` | `fixel deform` | [`Spec::Jaws`]: σ*, the quality band, σ_L, k |
//! | `regions` | `fixel regions` | [`Spec::Regions`]: the four regions as boundary arcs |
//! | `vgrip` | `fixel vgrip` | [`Spec::VGrip`]: the best contracting v-grip, seated |
//! | `fixture` | `fixel design` | [`Spec::Fixture`]: locators, clamp and supports; the supports stay in contact |
//! | `sheet` | `fixel unilateral` | [`Spec::Sheet`]: the primary jaws seated, the supports in place |

use crate::deform::grasp::{DEFAULT_MAX_EXACT, DEFAULT_SAMPLES, Jaws, Verdict, grasp_checked};
use crate::geom::{P2, Polygon};
use crate::io::part_file::{Meshed, load_mesh, load_polygon};
use crate::part::curve::Boundary;
use crate::part::{PartFile, Shape};
use crate::regions::report::{Options as RegionsOptions, Report, curve_report, polygon_report};
use crate::rigid::analysis;
use crate::rigid::grasp::{ContactIn, GraspError, GraspIn, ModelIn};
use crate::vgrip::Method;
use fixel_core::wire::{
    self, Arc, Band, Contact, ContactSet, ErrorCode, MAX_ARC_POINTS, MAX_CONTACTS, Model, Plan,
    PlannedContact, Spec, VGrip,
};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// How a plan's thresholds and bands are derived for a part.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PlanParams {
    /// Region radius around each planned contact point (and the sensing
    /// tolerance of region arcs and v-grip seats).
    pub region_radius: f64,
    /// Smallest cosine between sensed and planned normal.
    pub normal_min_cos: f64,
    /// Jaw separation band [min, max] (rigid grasps).
    pub jaw_separation: [f64; 2],
    /// Preload force (rigid grasps, v-grips).
    pub preload: f64,
    /// Clamp force band [min, max] (rigid grasps, v-grips).
    pub clamp_force: [f64; 2],
    /// min_margin = this × the planned margin t*.
    pub margin_fraction: f64,
    /// min_sigma = this × the planned σ_min.
    pub sigma_fraction: f64,
    /// Plan validity (ms).
    pub valid_ms: u32,
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            region_radius: 0.05,
            normal_min_cos: 0.98,
            jaw_separation: [0.0, 1.0e3],
            preload: 5.0,
            clamp_force: [1.0, 50.0],
            margin_fraction: 0.5,
            sigma_fraction: 0.5,
            valid_ms: 1000,
        }
    }
}

/// Two jaws on a deformable part (`fixel deform FILE [--pair …]`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct JawsIn {
    /// The part file (relative to the catalog file).
    pub file: PathBuf,
    /// The jaw points x0, y0, x1, y1 (default: the best pair).
    #[serde(default)]
    pub pair: Option<[f64; 4]>,
    /// The separation band keeps Q(σ) ≥ this × Q(σ*).
    #[serde(default = "default_fraction")]
    pub quality_fraction: f64,
}

fn default_fraction() -> f64 {
    0.9
}

/// Four frictionless fingers in independent regions (`fixel regions FILE`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RegionsIn {
    /// The part file (relative to the catalog file).
    pub file: PathBuf,
    /// Half-width of the regions around the start grasp (`--half-width`).
    #[serde(default)]
    pub half_width: Option<f64>,
}

/// The best contracting v-grip of a polygonal part (`fixel vgrip FILE`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VGripIn {
    /// The part file (relative to the catalog file).
    pub file: PathBuf,
    /// Jaw radius (default: the part file's, else 0).
    #[serde(default)]
    pub jaw_radius: Option<f64>,
    /// The part may turn by at most this while the jaws relax (degrees).
    #[serde(default = "default_orientation_tol")]
    pub orientation_tol_deg: f64,
}

fn default_orientation_tol() -> f64 {
    1.0
}

/// A fixture designed on candidate sites (`fixel design FILE`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FixtureIn {
    /// The design file (relative to the catalog file).
    pub file: PathBuf,
}

/// Sheet metal from one side (`fixel unilateral FILE`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SheetIn {
    /// The sheet file (relative to the catalog file).
    pub file: PathBuf,
}

/// What the planner plans for a part: one key of the catalog entry.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Planned {
    /// The nominal contacts of a rigid grasp.
    Grasp(GraspIn),
    /// Two jaws on a deformable part.
    Jaws(JawsIn),
    /// Four frictionless fingers in independent regions.
    Regions(RegionsIn),
    /// A v-grip.
    Vgrip(VGripIn),
    /// Locators, a clamp and supports chosen from candidate sites.
    Fixture(FixtureIn),
    /// Primary jaws and supports for sheet metal.
    Sheet(SheetIn),
}

impl Planned {
    /// The plan kind's name, as [`Spec::name`] gives it.
    pub fn kind(&self) -> &'static str {
        match self {
            Planned::Grasp(_) => "grasp",
            Planned::Jaws(_) => "jaws",
            Planned::Regions(_) => "regions",
            Planned::Vgrip(_) => "vgrip",
            Planned::Fixture(_) => "fixture",
            Planned::Sheet(_) => "sheet",
        }
    }

    /// The part file a heavy planner reads (none for a rigid grasp, planned inline).
    pub fn file(&self) -> Option<&Path> {
        match self {
            Planned::Grasp(_) => None,
            Planned::Jaws(j) => Some(&j.file),
            Planned::Regions(r) => Some(&r.file),
            Planned::Vgrip(v) => Some(&v.file),
            Planned::Fixture(f) => Some(&f.file),
            Planned::Sheet(s) => Some(&s.file),
        }
    }

    fn file_mut(&mut self) -> Option<&mut PathBuf> {
        match self {
            Planned::Grasp(_) => None,
            Planned::Jaws(j) => Some(&mut j.file),
            Planned::Regions(r) => Some(&mut r.file),
            Planned::Vgrip(v) => Some(&mut v.file),
            Planned::Fixture(f) => Some(&mut f.file),
            Planned::Sheet(s) => Some(&mut s.file),
        }
    }
}

/// One part of the planner's catalog.
#[derive(Clone, Debug, Deserialize)]
pub struct PartEntry {
    /// Part id.
    pub id: u32,
    /// Name.
    #[serde(default)]
    pub name: String,
    /// The planner and its input.
    #[serde(flatten)]
    pub planned: Planned,
    /// Thresholds and bands.
    #[serde(default)]
    pub plan: PlanParams,
}

impl PartEntry {
    /// Resolves the part file against the catalog's directory.
    pub fn resolve(&mut self, dir: &Path) {
        if let Some(f) = self.planned.file_mut()
            && f.is_relative()
        {
            *f = dir.join(&*f);
        }
    }
}

/// Why a part could not be planned: the wire's code and a message for the log.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanFailure {
    /// What the controller is told.
    pub code: ErrorCode,
    /// What the planner's log says.
    pub message: String,
}

impl PlanFailure {
    fn new(code: ErrorCode, message: impl std::fmt::Display) -> Self {
        PlanFailure {
            code,
            message: message.to_string(),
        }
    }
}

fn unsupported(e: impl std::fmt::Display) -> PlanFailure {
    PlanFailure::new(ErrorCode::Unsupported, e)
}

fn f32_of(x: f64) -> f32 {
    x as f32
}

fn band(b: [f64; 2]) -> Band {
    Band {
        min: f32_of(b[0]),
        max: f32_of(b[1]),
    }
}

fn planned_contact(p: P2, n: P2, params: &PlanParams) -> PlannedContact {
    PlannedContact {
        at: Contact {
            p: [f32_of(p[0]), f32_of(p[1]), 0.0],
            n: [f32_of(n[0]), f32_of(n[1]), 0.0],
        },
        radius: f32_of(params.region_radius),
        min_cos: f32_of(params.normal_min_cos),
    }
}

/// A plan's common fields for planar contacts, with the spec to check.
fn planar_plan(
    ids: (u32, u32),
    contacts: heapless::Vec<PlannedContact, MAX_CONTACTS>,
    params: &PlanParams,
    spec: Spec,
) -> Plan {
    Plan {
        part_id: ids.0,
        plan_id: ids.1,
        dim: 2,
        model: Model::Frictionless,
        torque_scale: 1.0,
        contacts,
        jaw_separation: band(params.jaw_separation),
        preload: f32_of(params.preload),
        clamp_force: band(params.clamp_force),
        planned_margin: 0.0,
        min_margin: 0.0,
        min_sigma: 0.0,
        valid_ms: params.valid_ms.max(1),
        spec,
    }
}

/// Plans the entry (`ids` = part id, plan id). The heavy kinds read their
/// part file here: this is what the planner's worker runs.
pub fn plan_entry(entry: &PartEntry, plan_id: u32) -> Result<Plan, PlanFailure> {
    let ids = (entry.id, plan_id);
    let plan = match &entry.planned {
        Planned::Grasp(g) => plan_from_grasp(ids, g, &entry.plan),
        Planned::Jaws(j) => plan_jaws(ids, j, &entry.plan),
        Planned::Regions(r) => plan_regions(ids, r, &entry.plan),
        Planned::Vgrip(v) => plan_vgrip(ids, v, &entry.plan),
        Planned::Fixture(f) => plan_fixture(ids, f, &entry.plan),
        Planned::Sheet(s) => plan_sheet(ids, s, &entry.plan),
    }?;
    plan.validate().map_err(|e| {
        PlanFailure::new(
            ErrorCode::Internal,
            format!("the plan does not fit the wire: {e}"),
        )
    })?;
    Ok(plan)
}

/// A rigid grasp on given contacts: closure, margin and σ_min thresholds.
pub fn plan_from_grasp(
    ids: (u32, u32),
    grasp: &GraspIn,
    params: &PlanParams,
) -> Result<Plan, PlanFailure> {
    // The controller takes torques about the origin: so must the
    // thresholds (σ_min depends on the reference point; t* does not).
    let grasp = &GraspIn {
        reference_point: None,
        ..grasp.clone()
    };
    let cs = grasp
        .contacts
        .as_ref()
        .ok_or_else(|| unsupported("a plan needs contacts, not wrenches"))?;
    if cs.is_empty() || cs.len() > MAX_CONTACTS {
        return Err(unsupported(format!(
            "{} contacts: a plan holds 1 to {MAX_CONTACTS}",
            cs.len()
        )));
    }
    let opts = analysis::Options {
        epsilon: false,
        ..analysis::Options::default()
    };
    let r = analysis::analyse(grasp, &opts).map_err(|e| match e {
        GraspError::Invalid(m) => unsupported(m),
        GraspError::Numerical(m) => PlanFailure::new(ErrorCode::Internal, m),
    })?;
    if r.closure != analysis::Verdict::Form {
        return Err(PlanFailure::new(
            ErrorCode::NotClosed,
            "the contacts are not form closed",
        ));
    }
    let margin = r.margin.unwrap_or(0.0);
    let dim = cs.first().map_or(0, |c| c.p.len());
    let mut contacts = heapless::Vec::new();
    for c in cs {
        let mut p = [0.0f32; 3];
        let mut n = [0.0f32; 3];
        for (d, s) in p.iter_mut().zip(&c.p) {
            *d = f32_of(*s);
        }
        for (d, s) in n.iter_mut().zip(&c.n) {
            *d = f32_of(*s);
        }
        let pc = PlannedContact {
            at: Contact { p, n },
            radius: f32_of(params.region_radius),
            min_cos: f32_of(params.normal_min_cos),
        };
        contacts
            .push(pc)
            .map_err(|_| unsupported("too many contacts"))?;
    }
    let model = wire_model(&grasp.model)?;
    Ok(Plan {
        part_id: ids.0,
        plan_id: ids.1,
        dim: dim as u8,
        model,
        torque_scale: f32_of(r.torque_scale),
        contacts,
        jaw_separation: band(params.jaw_separation),
        preload: f32_of(params.preload),
        clamp_force: band(params.clamp_force),
        planned_margin: f32_of(margin),
        min_margin: f32_of(margin * params.margin_fraction),
        min_sigma: f32_of(r.sigma_min * params.sigma_fraction),
        valid_ms: params.valid_ms.max(1),
        spec: Spec::Grasp,
    })
}

/// The wire's model of a grasp's. The controller rebuilds the cones in
/// fixel's phase: a model in another phase, or Dex-Net's soft patch,
/// cannot go on the wire.
fn wire_model(m: &ModelIn) -> Result<Model, PlanFailure> {
    Ok(match *m {
        ModelIn::Frictionless => Model::Frictionless,
        ModelIn::Coulomb {
            mu,
            edges,
            axis: None,
        } => Model::Coulomb {
            mu: f32_of(mu),
            edges,
        },
        ModelIn::SoftFinger {
            mu,
            edges,
            torsion,
            axis: None,
        } => Model::SoftFinger {
            mu: f32_of(mu),
            edges,
            torsion: f32_of(torsion),
        },
        _ => {
            return Err(unsupported(
                "the controller rebuilds cones in fixel's phase: no `axis`, no `soft_patch`",
            ));
        }
    })
}

/// The grasp of a controller's contact set.
pub fn grasp_of(set: &ContactSet) -> GraspIn {
    let d = usize::from(set.dim);
    GraspIn {
        contacts: Some(
            set.contacts
                .iter()
                .map(|c| ContactIn {
                    p: c.p[..d].iter().map(|x| f64::from(*x)).collect(),
                    n: c.n[..d].iter().map(|x| f64::from(*x)).collect(),
                })
                .collect(),
        ),
        wrenches: None,
        model: match set.model {
            Model::Frictionless => ModelIn::Frictionless,
            Model::Coulomb { mu, edges } => ModelIn::Coulomb {
                mu: f64::from(mu),
                edges,
                axis: None,
            },
            Model::SoftFinger { mu, edges, torsion } => ModelIn::SoftFinger {
                mu: f64::from(mu),
                edges,
                torsion: f64::from(torsion),
                axis: None,
            },
        },
        torque_scale: Some(f64::from(set.torque_scale)),
        torque_scaling: None,
        reference_point: None,
    }
}

// ---------------------------------------------------------------- jaws

/// Two jaws on a deformable part: `fixel deform`'s optimum σ* with its
/// refinement check, the separations around σ* where Q ≥ fraction · Q*
/// (never below σ_L), and the forces the stiffness gives there.
fn plan_jaws(ids: (u32, u32), j: &JawsIn, params: &PlanParams) -> Result<Plan, PlanFailure> {
    if !(j.quality_fraction > 0.0 && j.quality_fraction <= 1.0) {
        return Err(unsupported("jaws.quality_fraction: must be in (0, 1]"));
    }
    let pins: Vec<P2> = j
        .pair
        .map(|p| vec![[p[0], p[1]], [p[2], p[3]]])
        .unwrap_or_default();
    let Meshed {
        part,
        material,
        mesh,
    } = load_mesh(&j.file, None, &pins).map_err(unsupported)?;
    let refine_on = part.element_size().map(|h| (&part, h));
    let jaws = match j.pair {
        Some(p) => Jaws::Pair([[p[0], p[1]], [p[2], p[3]]]),
        None => Jaws::AllPairs {
            samples: DEFAULT_SAMPLES,
            max_exact: DEFAULT_MAX_EXACT,
        },
    };
    let opts = crate::deform::Options::default();
    let c =
        grasp_checked(mesh, material, opts, jaws, refine_on, |_, _, _| {}).map_err(unsupported)?;
    // Only a barrier that persists on the finer mesh goes to a controller:
    // an unrefined one (a part file whose mesh is given, not generated from
    // a size) may be the mesh's, and a false "held" is the worst answer.
    if c.verdict != Verdict::Closure {
        return Err(PlanFailure::new(
            ErrorCode::NotClosed,
            format!(
                "the jaws do not certainly hold the part ({:?}; a plan needs the refinement check, so a mesh size)",
                c.verdict
            ),
        ));
    }
    let s = &c.solved;
    let (m, d) = (&s.model, &s.data);
    let sigma_l = m.to_sigma(m.t_range(d).0);
    let (sigma_star, q_star) = (s.exact.sigma, s.exact.quality);
    let floor = j.quality_fraction * q_star;
    let good = |sigma: f64| m.at(d, sigma).quality >= floor;
    let lo = band_end(good, sigma_star, sigma_l);
    let hi = band_end(good, sigma_star, d.rest_separation);
    let k = d.stiffness;
    let force = |sigma: f64| (k * (d.rest_separation - sigma)).max(0.0);
    // The stiffness's forces on the band, widened by a tenth of the
    // largest for the force sensor.
    let slack = 0.1 * force(lo);
    let [a, b] = s.jaw_points();
    let n = unit([b[0] - a[0], b[1] - a[1]]).ok_or_else(|| unsupported("the jaws coincide"))?;
    let contacts = [
        planned_contact(a, n, params),
        planned_contact(b, [-n[0], -n[1]], params),
    ];
    let spec = Spec::Jaws(wire::Jaws {
        sigma0: f32_of(d.rest_separation),
        sigma_star: f32_of(sigma_star),
        elastic_limit: f32_of(sigma_l),
        stiffness: f32_of(k),
        quality_fraction: f32_of(j.quality_fraction),
    });
    let mut plan = planar_plan(ids, contacts.into_iter().collect(), params, spec);
    plan.jaw_separation = band([lo, hi]);
    plan.clamp_force = band([(force(hi) - slack).max(0.0), force(lo) + slack]);
    plan.preload = f32_of(force(sigma_star));
    Ok(plan)
}

/// The end of the band of `good` separations from `inside` towards `limit`:
/// the farthest good point of 64 steps, then 40 bisections on the step past it.
/// Bisection on the predicate, not `regions::brent` on Q − floor: the end it
/// returns is always a point where the quality was seen to hold.
fn band_end(good: impl Fn(f64) -> bool, inside: f64, limit: f64) -> f64 {
    const STEPS: usize = 64;
    let at = |t: f64| inside + t * (limit - inside);
    let mut last = 0.0;
    for i in 1..=STEPS {
        let t = i as f64 / STEPS as f64;
        if !good(at(t)) {
            let (mut a, mut b) = (last, t);
            for _ in 0..40 {
                let mid = 0.5 * (a + b);
                if good(at(mid)) {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            return at(a);
        }
        last = t;
    }
    limit
}

fn unit(v: P2) -> Option<P2> {
    let l = v[0].hypot(v[1]);
    (l > 0.0 && l.is_finite()).then(|| [v[0] / l, v[1] / l])
}

// ---------------------------------------------------------------- regions

/// Four frictionless fingers: `fixel regions`' certified regions, each as
/// a boundary arc, and the contacts at the arcs' middles.
fn plan_regions(ids: (u32, u32), r: &RegionsIn, params: &PlanParams) -> Result<Plan, PlanFailure> {
    let pf: PartFile = crate::io::load(&r.file).map_err(unsupported)?;
    let shape = pf.shape().map_err(unsupported)?;
    let opts = RegionsOptions {
        half_width: r.half_width,
        ..RegionsOptions::default()
    };
    let (report, arcs) = match &shape {
        Shape::Curve(bd) => {
            let kind = pf.curve.as_ref().map_or("curve", |c| c.kind());
            let (rep, _, _) = curve_report(bd, kind, &opts).map_err(unsupported)?;
            let arcs = rep.regions.to_array().map(|iv| curve_arc(bd, iv, params));
            (rep, arcs)
        }
        Shape::Polygon(poly) => {
            let rep = polygon_report(poly, &opts).map_err(unsupported)?;
            let arcs = polygon_arcs(poly, &rep, params)?;
            (rep, arcs)
        }
    };
    if !report.certified {
        return Err(PlanFailure::new(
            ErrorCode::NotClosed,
            format!(
                "the regions are not certified: {}",
                report.certificate.reason
            ),
        ));
    }
    let mut contacts = heapless::Vec::new();
    let mut wire_arcs = heapless::Vec::new();
    for (a, middle) in arcs {
        let _ = contacts.push(planned_contact(middle.0, middle.1, params));
        let _ = wire_arcs.push(a);
    }
    Ok(planar_plan(ids, contacts, params, Spec::Regions(wire_arcs)))
}

/// A point and its inward normal.
type Located = (P2, P2);

/// The region `[lo, hi]` of a smooth boundary as a polyline of
/// [`MAX_ARC_POINTS`] points, oriented with the part on its left; its
/// tolerance is the chords' largest deviation from the curve plus the
/// sensing radius, and its normal cone the chords' largest turn from the
/// curve's normals plus the sensing angle. Returns the arc and the point at
/// the middle of the region.
fn curve_arc(bd: &Boundary, iv: [f64; 2], params: &PlanParams) -> (Arc, Located) {
    let n = MAX_ARC_POINTS;
    let u = |k: usize| iv[0] + (iv[1] - iv[0]) * k as f64 / (n - 1) as f64;
    let mut pts: Vec<P2> = (0..n).map(|k| bd.point(u(k))).collect();
    let mid = 0.5 * (iv[0] + iv[1]);
    let (pm, nm) = (bd.point(mid), bd.normal(mid));
    // The part on the left of the chords: else reverse them.
    let d = [
        pts[n / 2][0] - pts[n / 2 - 1][0],
        pts[n / 2][1] - pts[n / 2 - 1][1],
    ];
    let left = [-d[1], d[0]];
    let ccw = left[0] * nm[0] + left[1] * nm[1] > 0.0;
    let (mut dev, mut turn) = (0.0f64, 0.0f64);
    for seg in 0..n - 1 {
        let (a, b) = (pts[seg], pts[seg + 1]);
        let Some(t) = unit([b[0] - a[0], b[1] - a[1]]) else {
            continue;
        };
        let m = if ccw { [-t[1], t[0]] } else { [t[1], -t[0]] };
        for s in 0..=16 {
            let uu = u(seg) + (u(seg + 1) - u(seg)) * s as f64 / 16.0;
            let (q, nq) = (bd.point(uu), bd.normal(uu));
            dev = dev.max(crate::geom::segment_distance(q, a, b).0);
            turn = turn.max((nq[0] * m[0] + nq[1] * m[1]).clamp(-1.0, 1.0).acos());
        }
    }
    if !ccw {
        pts.reverse();
    }
    let sensing = params.normal_min_cos.clamp(-1.0, 1.0).acos();
    let arc = Arc {
        points: pts.iter().map(|p| [f32_of(p[0]), f32_of(p[1])]).collect(),
        tol: f32_of(dev + params.region_radius),
        min_cos: f32_of((turn + sensing).min(std::f64::consts::PI).cos()),
    };
    (arc, (pm, nm))
}

/// A polygon's regions: straight stretches of its edges, each with the
/// edge's inward normal.
fn polygon_arcs(
    poly: &Polygon,
    rep: &Report,
    params: &PlanParams,
) -> Result<[(Arc, Located); 4], PlanFailure> {
    let (Some(points), Some(edges)) = (&rep.points, rep.edges) else {
        return Err(PlanFailure::new(
            ErrorCode::Internal,
            "regions without their edges",
        ));
    };
    let all = poly.edges();
    let segs = points.to_array();
    let mut out = Vec::with_capacity(4);
    for (seg, e) in segs.iter().zip(edges) {
        let edge = all
            .get(e)
            .ok_or_else(|| PlanFailure::new(ErrorCode::Internal, "edge index"))?;
        let [mut a, mut b] = *seg;
        let left = [-(b[1] - a[1]), b[0] - a[0]];
        if left[0] * edge.n[0] + left[1] * edge.n[1] < 0.0 {
            std::mem::swap(&mut a, &mut b);
        }
        let arc = Arc {
            points: [a, b]
                .iter()
                .map(|p| [f32_of(p[0]), f32_of(p[1])])
                .collect(),
            tol: f32_of(params.region_radius),
            min_cos: f32_of(params.normal_min_cos),
        };
        out.push((arc, ([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])], edge.n)));
    }
    out.try_into()
        .map_err(|_| PlanFailure::new(ErrorCode::Internal, "four regions"))
}

// ---------------------------------------------------------------- fixtures

/// `fixel design`'s fixture: its locators, clamp and supports as the
/// plan's contacts (in that order), the rigid thresholds of all of them,
/// the clamp's preload.
fn plan_fixture(ids: (u32, u32), f: &FixtureIn, params: &PlanParams) -> Result<Plan, PlanFailure> {
    use crate::elastic::design::{DesignIn, analyse};
    let input: DesignIn = crate::io::load(&f.file).map_err(unsupported)?;
    let report = analyse(&input, false).map_err(unsupported)?;
    let Some(d) = report.design else {
        let why = report.reason.unwrap_or_else(|| "no fixture".to_string());
        return Err(PlanFailure::new(ErrorCode::NotClosed, why));
    };
    let contacts = (d.fixture.iter())
        .map(|&i| {
            let c = input
                .candidates
                .get(i)
                .ok_or_else(|| PlanFailure::new(ErrorCode::Internal, "fixture index"))?;
            Ok(ContactIn {
                p: c.p.clone(),
                n: c.n.clone(),
            })
        })
        .collect::<Result<Vec<_>, PlanFailure>>()?;
    let grasp = GraspIn {
        contacts: Some(contacts),
        model: ModelIn::Frictionless,
        torque_scale: input.torque_scale,
        ..GraspIn::default()
    };
    let mut plan = plan_from_grasp(ids, &grasp, params)?;
    plan.spec = Spec::Fixture {
        supports: u8::try_from(d.supports.len()).map_err(|_| unsupported("too many supports"))?,
    };
    // The clamp's preload, inside the clamp force band.
    let preload = d
        .preload
        .get(d.locators.len())
        .copied()
        .unwrap_or(params.preload);
    plan.preload = f32_of(preload);
    plan.clamp_force.min = plan.clamp_force.min.min(plan.preload);
    plan.clamp_force.max = plan.clamp_force.max.max(plan.preload);
    Ok(plan)
}

// ---------------------------------------------------------------- sheet metal

/// `fixel unilateral`'s fixture: the primary jaws' four groove contacts
/// (projected on the sheet; each normal from its jaw's centre to the
/// contact, the direction the jaw pushes) and the supports under the sheet.
fn plan_sheet(ids: (u32, u32), s: &SheetIn, params: &PlanParams) -> Result<Plan, PlanFailure> {
    let sheet: crate::sheet::SheetFile = crate::io::load(&s.file).map_err(unsupported)?;
    let fx = crate::sheet::plan(&sheet, &|_| {}, &|_| {}).map_err(unsupported)?;
    let Some(p) = &fx.primary else {
        let why = fx
            .message
            .clone()
            .unwrap_or_else(|| "no primary jaws".to_string());
        return Err(PlanFailure::new(ErrorCode::NotClosed, why));
    };
    if !fx.tolerance_met {
        return Err(PlanFailure::new(
            ErrorCode::NotClosed,
            "the supports found do not meet the tolerance",
        ));
    }
    if fx.supports.len() > wire::MAX_SUPPORTS {
        return Err(unsupported(format!(
            "{} supports: a plan holds at most {}",
            fx.supports.len(),
            wire::MAX_SUPPORTS
        )));
    }
    let mut contacts = heapless::Vec::new();
    let mut radius = 0.0;
    for (k, q) in p.contacts.iter().enumerate() {
        let c = p.jaw_centres[k / 2];
        let d = [q[0] - c[0], q[1] - c[1]];
        let n = unit(d).ok_or_else(|| {
            PlanFailure::new(ErrorCode::Internal, "a groove contact at its jaw's centre")
        })?;
        radius += 0.25 * d[0].hypot(d[1]);
        let _ = contacts.push(planned_contact(*q, n, params));
    }
    let p32 = |q: P2| [f32_of(q[0]), f32_of(q[1])];
    let jaws = VGrip {
        vertices: [p32(p.a), p32(p.b)],
        centres: [p32(p.jaw_centres[0]), p32(p.jaw_centres[1])],
        radius: f32_of(radius),
        seat_tol: f32_of(params.region_radius),
        sensitivity: f32_of(p.quality),
    };
    let spec = Spec::Sheet {
        jaws,
        supports: fx.supports.iter().map(|q| p32(*q)).collect(),
        support_tol: f32_of(params.region_radius),
    };
    Ok(planar_plan(ids, contacts, params, spec))
}

// ---------------------------------------------------------------- v-grips

/// The best contracting v-grip of `fixel vgrip`'s ranking: its four
/// contacts, jaw centres and vertices; the separations that keep the part
/// within the orientation tolerance (relaxing by δ turns it by ≤ R δ).
fn plan_vgrip(ids: (u32, u32), v: &VGripIn, params: &PlanParams) -> Result<Plan, PlanFailure> {
    let (poly, file_r) = load_polygon(&v.file, None).map_err(unsupported)?;
    let r = v.jaw_radius.or(file_r).unwrap_or(0.0);
    let (report, cv, grips) = crate::vgrip::report::analyse(&poly, r, Method::Auto);
    let best = grips
        .iter()
        .find(|g| g.kind == fixel_core::vgrip::Kind::Contracting);
    let Some(g) = best else {
        let why = report
            .message
            .unwrap_or_else(|| "no contracting v-grip".to_string());
        return Err(PlanFailure::new(ErrorCode::NotClosed, why));
    };
    let (Some(a), Some(b)) = (cv.get(g.a), cv.get(g.b)) else {
        return Err(PlanFailure::new(ErrorCode::Internal, "grip index"));
    };
    let contacts = fixel_core::vgrip::contacts(&a.notch, &b.notch)
        .iter()
        .map(|c| planned_contact(c.p, c.n, params))
        .collect();
    let p32 = |p: P2| [f32_of(p[0]), f32_of(p[1])];
    let spec = Spec::VGrip(VGrip {
        vertices: [p32(a.notch.vertex), p32(b.notch.vertex)],
        centres: [p32(a.notch.centre), p32(b.notch.centre)],
        radius: f32_of(r),
        seat_tol: f32_of(params.region_radius),
        sensitivity: f32_of(g.quality),
    });
    let relax = v.orientation_tol_deg.to_radians() / g.quality.max(f64::MIN_POSITIVE);
    let mut plan = planar_plan(ids, contacts, params, spec);
    let closest = (g.distance - params.region_radius).max(0.0);
    plan.jaw_separation = band([closest, g.distance + relax]);
    Ok(plan)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four Coulomb contacts at a regular tetrahedron's corners, pushing to its centre.
    fn tetrahedron(model: ModelIn) -> GraspIn {
        let s = 1.0 / 3f64.sqrt();
        let corners = [[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]];
        GraspIn {
            contacts: Some(
                corners
                    .iter()
                    .map(|p| ContactIn {
                        p: p.to_vec(),
                        n: p.iter().map(|x| -x).collect(),
                    })
                    .collect(),
            ),
            model,
            ..Default::default()
        }
    }

    /// The controller rebuilds cones in fixel's phase from the wire's
    /// model: a plan in another phase, or with Dex-Net's soft patch, is
    /// refused rather than sent with cones the controller would not match.
    #[test]
    fn plans_the_controller_cannot_rebuild_are_refused() {
        let params = PlanParams::default();
        let coulomb = |axis| ModelIn::Coulomb {
            mu: 0.5,
            edges: 8,
            axis,
        };
        let code = |g: &GraspIn| plan_from_grasp((1, 1), g, &params).err().map(|e| e.code);
        assert_eq!(code(&tetrahedron(coulomb(None))), None);
        let phased = tetrahedron(coulomb(Some([1.0, 0.0, 0.0])));
        assert_eq!(code(&phased), Some(ErrorCode::Unsupported));
        let patch = tetrahedron(ModelIn::SoftPatch {
            mu: 0.5,
            edges: 8,
            radius: 0.01,
            axis: None,
        });
        assert_eq!(code(&patch), Some(ErrorCode::Unsupported));
    }

    /// The band search stops where the predicate turns, from either side.
    #[test]
    fn band_ends_are_where_the_quality_falls_below_its_floor() {
        let good = |s: f64| (s - 10.0).abs() <= 1.2345;
        assert!((band_end(good, 10.0, 5.0) - 8.7655).abs() < 1e-9);
        assert!((band_end(good, 10.0, 20.0) - 11.2345).abs() < 1e-9);
        assert_eq!(band_end(good, 10.0, 11.0), 11.0);
    }
}
