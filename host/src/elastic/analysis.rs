//! The analysis of an elastic grasp (Xiong, Ding & Wang §4) as a library
//! call: an [`ElasticIn`] (a grasp plus stiffnesses, preload, limits, loads)
//! in, a typed [`Report`] (the fields `fixel elastic --json` prints) out.

use crate::elastic::polytope::PolyError;
use crate::elastic::{HostElastic, PolytopeOut, Sets, SliceOut, axis_index, axis_names};
use crate::rigid::grasp::{CAPACITY, GraspError, GraspIn, HostWrenches};
use fixel_core::Error;
use fixel_core::elastic::{Accuracy, Capacity, Elastic, Envelope, Limit, Membership};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Why an elastic grasp cannot be analysed.
#[derive(Debug, Clone, PartialEq)]
pub enum ElasticError {
    /// The input is wrong: the message names the field and what is wrong.
    Invalid(String),
    /// The automatic max-min preload could not be computed.
    AutoPreload(Error),
    /// fixel-core failed on valid input (a numerical failure).
    Numerical(Error),
}

impl std::fmt::Display for ElasticError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ElasticError::Invalid(m) => f.write_str(m),
            ElasticError::AutoPreload(e) => write!(f, "auto preload failed: {e}"),
            ElasticError::Numerical(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ElasticError {}

impl From<GraspError> for ElasticError {
    fn from(e: GraspError) -> Self {
        match e {
            GraspError::Invalid(m) => ElasticError::Invalid(m),
            GraspError::Numerical(e) => ElasticError::Numerical(e),
        }
    }
}

fn invalid(msg: impl Into<String>) -> ElasticError {
    ElasticError::Invalid(msg.into())
}

/// One number for all wrenches, or one per wrench.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged, expecting = "expected a number or a list of numbers")]
pub enum PerWrench {
    /// The same value for every wrench.
    All(f64),
    /// One value per wrench.
    Each(Vec<f64>),
}

impl PerWrench {
    /// The `m` values, one per `item` ("wrench", "candidate"); a list of
    /// another length is an input error naming `field`.
    pub fn expand(&self, m: usize, field: &str, item: &str) -> Result<Vec<f64>, ElasticError> {
        match self {
            PerWrench::All(x) => Ok(vec![*x; m]),
            PerWrench::Each(v) if v.len() == m => Ok(v.clone()),
            PerWrench::Each(v) => Err(invalid(format!(
                "field `{field}`: has {} entries, expected {m} (one per {item}) or a single number",
                v.len()
            ))),
        }
    }
}

/// The preload: explicit forces or "auto".
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged, expecting = "expected a list of forces or \"auto\"")]
pub enum PreloadIn {
    /// λ0 per wrench.
    Forces(Vec<f64>),
    /// "auto": the max-min preload in ker G with forces ≤ `limit`.
    Word(String),
}

/// The accuracy requirement De = {dᵀEd ≤ bound²}.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AccuracyIn {
    /// E, n × n.
    pub weight: Vec<Vec<f64>>,
    /// ε_e.
    pub bound: f64,
}

/// The input file of `fixel elastic`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct ElasticIn {
    /// The grasp, as for `fixel closure`.
    #[serde(flatten)]
    pub grasp: GraspIn,
    /// Contact stiffnesses k_i (one number or one per wrench).
    pub stiffness: PerWrench,
    /// Preload λ0 (per wrench) or "auto" (default "auto").
    #[serde(default)]
    pub preload: Option<PreloadIn>,
    /// The actuator limit of the "auto" preload (default 1).
    #[serde(default)]
    pub limit: Option<f64>,
    /// Force limits λ̄ (one number or one per wrench; default none).
    #[serde(default)]
    pub force_limit: Option<PerWrench>,
    /// External load w on the part (n entries).
    #[serde(default)]
    pub wrench: Option<Vec<f64>>,
    /// A twist d to test against D (default: the motion Ks⁻¹w of `wrench`).
    #[serde(default)]
    pub twist: Option<Vec<f64>>,
    /// Load directions for the capacity (default ± every axis in span G).
    #[serde(default)]
    pub directions: Option<Vec<Vec<f64>>>,
    /// Two or three axis names for the allowable-load slice.
    #[serde(default)]
    pub slice: Option<Vec<String>>,
    /// Accuracy ellipsoid.
    #[serde(default)]
    pub accuracy: Option<AccuracyIn>,
    /// Free-form description.
    #[serde(default)]
    pub description: Option<String>,
    /// Every other key (serde's `deny_unknown_fields` does not work with
    /// `flatten`): the CLI's file reader (`io::parse_elastic`) rejects them.
    #[serde(flatten, skip_serializing)]
    pub unknown: BTreeMap<String, serde_json::Value>,
}

/// The top-level keys of an elastic input file.
pub const KEYS: [&str; 15] = [
    "contacts",
    "wrenches",
    "model",
    "torque_scale",
    "reference_point",
    "stiffness",
    "preload",
    "limit",
    "force_limit",
    "wrench",
    "twist",
    "directions",
    "slice",
    "accuracy",
    "description",
];

/// Membership in the three sets.
#[derive(Serialize, Debug, Clone, Copy, PartialEq)]
pub struct MemberOut {
    /// D0 / F0: no contact lifts off.
    pub loaded: bool,
    /// D1 / F1: no force limit exceeded.
    pub within_limits: bool,
    /// De / Fe (true without accuracy).
    pub accurate: bool,
}

impl From<Membership> for MemberOut {
    fn from(m: Membership) -> Self {
        MemberOut {
            loaded: m.loaded,
            within_limits: m.within_limits,
            accurate: m.accurate,
        }
    }
}

/// One load-capacity entry.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct CapacityOut {
    /// The direction u as given.
    pub direction: Vec<f64>,
    /// t*(u): loads t·u are allowed for 0 ≤ t ≤ scale (null: unbounded).
    pub scale: Option<f64>,
    /// The contact that limits it (null for accuracy or unbounded).
    pub limiting_contact: Option<usize>,
    /// The wrench that limits it.
    pub limiting_wrench: Option<usize>,
    /// "lift_off" | "force_limit" | "accuracy" | null.
    pub limit: Option<&'static str>,
}

/// The JSON report (field names are the CLI contract).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Report {
    /// Wrench-space dimension n.
    pub dim: usize,
    /// Rank r of G.
    pub rank: usize,
    /// Number of wrenches m.
    pub wrenches: usize,
    /// Axis names of the wrench space.
    pub axes: Vec<String>,
    /// Ks = G K Gᵀ (n × n).
    pub stiffness_matrix: Vec<Vec<f64>>,
    /// Ks⁻¹ (pseudo-inverse when r < n).
    pub compliance: Vec<Vec<f64>>,
    /// λ0 used.
    pub preload: Vec<f64>,
    /// ε0 = K⁻¹λ0 (29).
    pub initial_deformation: Vec<f64>,
    /// Force limits λ̄ (null: none).
    pub force_limits: Vec<Option<f64>>,
    /// Rows of the response matrix A = −K Gᵀ Ks⁻¹ (m × n): λs = A w.
    pub response_rows: Vec<Vec<f64>>,
    /// λs = A w (25), null without `wrench`.
    pub effective_forces: Option<Vec<f64>>,
    /// λ0 + λs (27), null without `wrench`.
    pub total_forces: Option<Vec<f64>>,
    /// d = Ks⁻¹ w (24).
    pub motion: Option<Vec<f64>>,
    /// ½ wᵀKs⁻¹w (26).
    pub energy: Option<f64>,
    /// The twist tested against D ("twist" or the motion of "wrench").
    pub tested_twist: Option<Vec<f64>>,
    /// That twist ∈ D = D0 ∩ D1 ∩ De.
    pub in_tolerable_motion: Option<bool>,
    /// Per-set membership of that twist.
    pub tolerable_motion: Option<MemberOut>,
    /// `wrench` ∈ F = F0 ∩ F1 ∩ Fe.
    pub in_allowable_load: Option<bool>,
    /// Per-set membership of the load.
    pub allowable_load: Option<MemberOut>,
    /// Load capacity per direction (closed form t*(u)).
    pub load_capacity: Vec<CapacityOut>,
    /// Radius of the largest load ball in F0 ∩ F1.
    pub inscribed_radius: f64,
    /// The tolerable-motion polytope D0 (32): vertices, facets,
    /// r-dimensional volume.
    #[serde(rename = "d0")]
    pub motion_polytope: Option<PolytopeOut>,
    /// D = D0 ∩ D1 (33), the tolerable motions within the force limits, when
    /// they are given.
    #[serde(rename = "d")]
    pub limited_motion_polytope: Option<PolytopeOut>,
    /// The allowable-load polytope F0 ∩ F1 (37–38).
    #[serde(rename = "alp")]
    pub load_polytope: Option<PolytopeOut>,
    /// The requested slice of F0 ∩ F1.
    #[serde(rename = "alp_slice")]
    pub load_slice: Option<SliceOut>,
    /// Anything the user should know.
    pub warnings: Vec<String>,
}

fn mat(n: usize, m: &fixel_core::elastic::Mat6<f64>) -> Vec<Vec<f64>> {
    (0..n).map(|a| m[a][..n].to_vec()).collect()
}

/// Maps a core error of [`Elastic::new`] to a field-named input error.
pub fn elastic_error(e: Error, m: usize) -> ElasticError {
    match e {
        Error::NotClosed => invalid(
            "the grasp is not relatively form closed: no non-negative preload keeps every contact loaded (run `fixel closure` for an escape twist)",
        ),
        Error::Singular => invalid(
            "field `stiffness`: the system stiffness Ks = G K Gᵀ is singular to working precision (stiffnesses spanning too many orders of magnitude?)",
        ),
        Error::NonPositive { index } => invalid(format!("field `stiffness[{index}]`: must be > 0")),
        Error::NonFinite { index } => invalid(format!(
            "field `stiffness[{index}]`: must be a finite number"
        )),
        Error::Length { found, .. } => invalid(format!(
            "field `stiffness`: has {found} entries, expected {m} (one per wrench)"
        )),
        other => ElasticError::Numerical(other),
    }
}

/// Maps a preload/limit error to a field-named input error.
pub fn preload_error(e: Error, axes: &[String]) -> ElasticError {
    match e {
        Error::NegativePreload { index } => invalid(format!(
            "field `preload[{index}]`: is negative (contacts can only push)"
        )),
        Error::Unbalanced { row } => invalid(format!(
            "field `preload`: not in equilibrium: G λ0 ≠ 0 in coordinate `{}` (a preload must satisfy G λ0 = 0; use \"auto\")",
            axes.get(row).map_or("?", |s| s.as_str())
        )),
        Error::NonFinite { index } => invalid(format!("field `preload[{index}]`: must be finite")),
        Error::PreloadOverLimit { index } => invalid(format!(
            "field `force_limit[{index}]`: is below the preload of that wrench"
        )),
        Error::Length { expected, found } => invalid(format!(
            "field `preload`: has {found} entries, expected {expected} (one per wrench)"
        )),
        Error::Parameter(what) => invalid(format!("field `accuracy`: {what}")),
        other => ElasticError::Numerical(other),
    }
}

fn vec_error(e: Error, field: &str) -> ElasticError {
    match e {
        Error::OutsideSpan => invalid(format!(
            "field `{field}`: has a component outside span G: no contact force can balance it"
        )),
        Error::Length { expected, found } => invalid(format!(
            "field `{field}`: has {found} numbers, expected {expected}"
        )),
        Error::NonFinite { index } => invalid(format!("field `{field}[{index}]`: must be finite")),
        Error::Parameter(what) => invalid(format!("field `{field}`: {what}")),
        other => ElasticError::Numerical(other),
    }
}

fn poly(
    r: Result<PolytopeOut, PolyError>,
    name: &str,
    warnings: &mut Vec<String>,
) -> Option<PolytopeOut> {
    match r {
        Ok(p) => Some(p),
        Err(e) => {
            warnings.push(format!("{name} not computed: {e}"));
            None
        }
    }
}

/// The stiffnesses the analysis takes: beyond these, G K Gᵀ and its inverse
/// leave the f64 range (1e308 gave an overflowed, failed certificate).
pub const STIFFNESS_RANGE: (f64, f64) = (1e-100, 1e100);

/// The automatic preload's force bound `limit` it takes: the preload is
/// solved at unit scale and multiplied by it, and 1e308 or 5e-324 made the
/// equilibrium check of the product overflow or vanish.
pub const FORCE_RANGE: (f64, f64) = (1e-100, 1e100);

/// Refuses a stiffness outside [`STIFFNESS_RANGE`] by its index (the
/// non-positive and non-finite ones are fixel-core's to name).
fn check_stiffness_range(k: &[f64]) -> Result<(), ElasticError> {
    let (lo, hi) = STIFFNESS_RANGE;
    match k
        .iter()
        .position(|x| x.is_finite() && *x > 0.0 && !(lo..=hi).contains(x))
    {
        Some(i) => Err(invalid(format!(
            "field `stiffness[{i}]`: {} is outside {lo:e}..{hi:e} (change the force or length unit)",
            k[i]
        ))),
        None => Ok(()),
    }
}

/// Analyses an elastic grasp input.
pub fn analyse(input: &ElasticIn, normalize: bool) -> Result<Report, ElasticError> {
    let g: HostWrenches = input.grasp.wrenches(normalize)?;
    let (n, m) = (g.dim(), g.len());
    let from_contacts = input.grasp.contacts.is_some();
    let axes = axis_names(n, from_contacts);
    let k = input.stiffness.expand(m, "stiffness", "wrench")?;
    check_stiffness_range(&k)?;
    let e: HostElastic = Elastic::new(&g, &k).map_err(|e| elastic_error(e, m))?;
    let mut warnings = Vec::new();
    let limit = force_limits(input, m)?;
    let lambda0 = preload(input, &e, m, &mut warnings)?;
    let env = e
        .envelope(&lambda0, &limit, accuracy(input, n)?)
        .map_err(|er| preload_error(er, &axes))?;
    let load = input
        .wrench
        .as_ref()
        .map(|w| load_response(&e, &env, w, n, m))
        .transpose()?;
    let motion = load.as_ref().map(|l| l.motion.clone());
    let tested = input.twist.clone().or_else(|| motion.clone());
    let d_member: Option<Membership> = match &tested {
        Some(d) => {
            let field = if input.twist.is_some() {
                "twist"
            } else {
                "wrench"
            };
            Some(
                env.motion_membership(d)
                    .map_err(|er| vec_error(er, field))?,
            )
        }
        None => None,
    };
    let owners: Vec<usize> = g.owners().iter().map(|o| *o as usize).collect();
    let load_capacity = capacities(&env, &directions(input, &e, n), &owners)?;
    let sets = Sets::new(&g, &e, &lambda0, &limit);
    let polytope = |limits: bool, motion: bool, name: &str, warnings: &mut Vec<String>| {
        let h = if motion {
            sets.motion_halfspaces(limits)
        } else {
            sets.load_halfspaces(limits)
        };
        poly(sets.polytope(&h), name, warnings)
    };
    let d0 = polytope(false, true, "d0", &mut warnings);
    let d = if limit.iter().any(|x| x.is_finite()) {
        polytope(true, true, "d", &mut warnings)
    } else {
        None
    };
    let alp = polytope(true, false, "alp", &mut warnings);
    let alp_slice = match &input.slice {
        None => None,
        Some(names) => Some(slice(&sets, names, n, from_contacts, &axes)?),
    };
    Ok(Report {
        dim: n,
        rank: e.rank(),
        wrenches: m,
        axes,
        stiffness_matrix: mat(n, &e.stiffness()),
        compliance: mat(n, &e.compliance()),
        preload: lambda0.clone(),
        initial_deformation: env.initial_deformation().to_vec(),
        force_limits: limit.iter().map(|l| l.is_finite().then_some(*l)).collect(),
        response_rows: sets.a.clone(),
        effective_forces: load.as_ref().map(|l| l.effective.clone()),
        total_forces: load.as_ref().map(|l| l.total.clone()),
        motion,
        energy: load.as_ref().map(|l| l.energy),
        tested_twist: tested,
        in_tolerable_motion: d_member.map(|mb| mb.all()),
        tolerable_motion: d_member.map(MemberOut::from),
        in_allowable_load: load.as_ref().map(|l| l.in_f),
        allowable_load: load.as_ref().map(|l| l.member),
        load_capacity,
        inscribed_radius: env.inscribed_radius(),
        motion_polytope: d0,
        limited_motion_polytope: d,
        load_polytope: alp,
        load_slice: alp_slice,
        warnings,
    })
}

/// The force limits λ̄ (∞ where none is given), each > 0.
fn force_limits(input: &ElasticIn, m: usize) -> Result<Vec<f64>, ElasticError> {
    let Some(l) = &input.force_limit else {
        return Ok(vec![f64::INFINITY; m]);
    };
    let v = l.expand(m, "force_limit", "wrench")?;
    if let Some(i) = v.iter().position(|x| !(*x > 0.0)) {
        return Err(invalid(format!("field `force_limit[{i}]`: must be > 0")));
    }
    Ok(v)
}

/// The preload λ0: as given, or the "auto" max-min preload within `limit`
/// (the default, with a warning when `preload` was not given at all).
fn preload(
    input: &ElasticIn,
    e: &HostElastic,
    m: usize,
    warnings: &mut Vec<String>,
) -> Result<Vec<f64>, ElasticError> {
    match &input.preload {
        Some(PreloadIn::Forces(v)) => return Ok(v.clone()),
        Some(PreloadIn::Word(w)) if w != "auto" => {
            return Err(invalid(format!(
                "field `preload`: expected a list of forces or \"auto\", got \"{w}\""
            )));
        }
        _ => {}
    }
    let lim = input.limit.unwrap_or(1.0);
    let (lo, hi) = FORCE_RANGE;
    if !(lo..=hi).contains(&lim) {
        return Err(invalid(format!(
            "field `limit`: must be a number in {lo:e}..{hi:e}, got {lim} (change the force unit)"
        )));
    }
    if input.preload.is_none() {
        warnings.push(format!(
            "no `preload` given: using \"auto\" with limit {lim}"
        ));
    }
    let l = e.auto_preload(lim).map_err(ElasticError::AutoPreload)?;
    Ok(l[..m].to_vec())
}

/// The accuracy ellipsoid De, its weight checked to be n × n.
fn accuracy(input: &ElasticIn, n: usize) -> Result<Option<Accuracy<f64>>, ElasticError> {
    let Some(a) = &input.accuracy else {
        return Ok(None);
    };
    if a.weight.len() != n || a.weight.iter().any(|r| r.len() != n) {
        return Err(invalid(format!(
            "field `accuracy.weight`: must be {n} × {n}"
        )));
    }
    let mut w = [[0.0; 6]; 6];
    for (i, row) in a.weight.iter().enumerate() {
        w[i][..n].copy_from_slice(row);
    }
    Ok(Some(Accuracy {
        weight: w,
        bound: a.bound,
    }))
}

/// What an external load w does to the grasp.
struct LoadResponse {
    effective: Vec<f64>,
    total: Vec<f64>,
    motion: Vec<f64>,
    energy: f64,
    in_f: bool,
    member: MemberOut,
}

fn load_response(
    e: &HostElastic,
    env: &Envelope<'_, f64, CAPACITY>,
    w: &[f64],
    n: usize,
    m: usize,
) -> Result<LoadResponse, ElasticError> {
    let err = |er| vec_error(er, "wrench");
    let ls = e.effective_forces(w).map_err(err)?;
    let lt = env.forces(w).map_err(err)?;
    let motion = e.motion(w).map_err(err)?[..n].to_vec();
    let energy = e.energy(w).map_err(err)?;
    let mb = env.load_membership(w).map_err(err)?;
    Ok(LoadResponse {
        effective: ls[..m].to_vec(),
        total: lt[..m].to_vec(),
        motion,
        energy,
        in_f: mb.all(),
        member: mb.into(),
    })
}

/// The load directions of the capacity: as given, else ± every axis that
/// lies in span G.
fn directions(input: &ElasticIn, e: &HostElastic, n: usize) -> Vec<Vec<f64>> {
    if let Some(d) = &input.directions {
        return d.clone();
    }
    let mut v = Vec::new();
    for ax in 0..n {
        for s in [1.0, -1.0] {
            let mut u = vec![0.0; n];
            u[ax] = s;
            if e.motion(&u).is_ok() {
                v.push(u);
            }
        }
    }
    v
}

/// The load capacity t*(u) along each direction, with what limits it.
fn capacities(
    env: &Envelope<'_, f64, CAPACITY>,
    dirs: &[Vec<f64>],
    owners: &[usize],
) -> Result<Vec<CapacityOut>, ElasticError> {
    let mut out = Vec::with_capacity(dirs.len());
    for (i, u) in dirs.iter().enumerate() {
        let c = env
            .capacity(u)
            .map_err(|er| vec_error(er, &format!("directions[{i}]")))?;
        let (scale, wrench, limit) = match c {
            Capacity::Unbounded => (None, None, None),
            Capacity::Limited { scale, limit } => match limit {
                Limit::LiftOff { index } => (Some(scale), Some(index), Some("lift_off")),
                Limit::ForceLimit { index } => (Some(scale), Some(index), Some("force_limit")),
                Limit::Accuracy => (Some(scale), None, Some("accuracy")),
            },
        };
        out.push(CapacityOut {
            direction: u.clone(),
            scale,
            limiting_contact: wrench.map(|w| owners.get(w).copied().unwrap_or(w)),
            limiting_wrench: wrench,
            limit,
        });
    }
    Ok(out)
}

/// The requested 2-D or 3-D slice of the allowable loads, axes named as in the report.
fn slice(
    sets: &Sets<'_>,
    names: &[String],
    n: usize,
    from_contacts: bool,
    axes: &[String],
) -> Result<SliceOut, ElasticError> {
    if !(names.len() == 2 || names.len() == 3) {
        return Err(invalid("field `slice`: give two or three axis names"));
    }
    let mut idx = Vec::new();
    for (i, s) in names.iter().enumerate() {
        let a = axis_index(s, n, from_contacts).ok_or_else(|| {
            invalid(format!(
                "field `slice[{i}]`: unknown axis `{s}` (axes: {})",
                axes.join(", ")
            ))
        })?;
        if idx.contains(&a) {
            return Err(invalid(format!("field `slice[{i}]`: axis `{s}` repeated")));
        }
        idx.push(a);
    }
    sets.load_slice(&idx, true)
        .map_err(|msg| invalid(format!("field `slice`: {msg}")))
}
