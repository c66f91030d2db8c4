//! The grasp input shared by `fixel closure`, `fixel elastic` and the planners:
//! contacts (with a contact model and frame) or raw wrenches, and its
//! conversion into fixel-core's wrench matrix with field-named errors.

use fixel_core::{ConePhase, Contact2, Contact3, ContactModel, Error, Frame, Origin, Wrenches};
use serde::{Deserialize, Serialize};

/// Wrench capacity of the host tools (see [`fixel_core::DEFAULT_CAPACITY`]).
pub const CAPACITY: usize = fixel_core::DEFAULT_CAPACITY;

/// The most wrenches one grasp may have on the host: the largest capacity
/// [`crate::rigid::analysis::analyse`] runs at (on a stack of its own).
pub const MAX_WRENCHES: usize = 4096;

/// The wrench matrix type the host uses: f64, [`CAPACITY`] wrenches.
pub type HostWrenches = Wrenches<f64, CAPACITY>;

/// Why a grasp cannot be turned into wrenches.
#[derive(Debug, Clone, PartialEq)]
pub enum GraspError {
    /// The grasp as given is wrong: the message names the field and what is wrong.
    Invalid(String),
    /// fixel-core failed on a valid grasp (a numerical failure, not the input's fault).
    Numerical(Error),
}

impl std::fmt::Display for GraspError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GraspError::Invalid(m) => f.write_str(m),
            GraspError::Numerical(e) => write!(f, "analysis failed: {e}"),
        }
    }
}

impl std::error::Error for GraspError {}

fn invalid(msg: impl Into<String>) -> GraspError {
    GraspError::Invalid(msg.into())
}

/// One contact: point and inward unit normal, 2 or 3 numbers each.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactIn {
    /// Contact point.
    pub p: Vec<f64>,
    /// Inward unit normal: the direction the contact pushes the part.
    pub n: Vec<f64>,
}

/// The contact model as written in input files:
/// `"frictionless"`, `{"coulomb": {"mu": 0.5, "edges": 8}}`,
/// `{"soft_finger": {"mu": 0.5, "edges": 8, "torsion": 0.01}}` or Dex-Net's
/// `{"soft_patch": {"mu": 0.5, "edges": 8, "radius": 0.005}}`. The 3-D
/// models take an optional `"axis": [x, y, z]`: the first cone edge leans
/// along its projection on each tangent plane (Dex-Net's phase is
/// `[1, 0, 0]`); without it, fixel's basis ([`ConePhase::Basis`]).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ModelIn {
    /// Frictionless point contacts.
    #[default]
    Frictionless,
    /// Coulomb point contacts, cone linearized by `edges` (default 8) in 3-D.
    Coulomb {
        /// Friction coefficient.
        mu: f64,
        /// Cone edges in 3-D (3..=16, default 8).
        #[serde(default = "default_edges")]
        edges: u8,
        /// Direction of the first cone edge's lean (3-D).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        axis: Option<[f64; 3]>,
    },
    /// Soft fingers (3-D only): torsion up to `torsion` × the normal force.
    SoftFinger {
        /// Friction coefficient.
        mu: f64,
        /// Cone edges (3..=16, default 8).
        #[serde(default = "default_edges")]
        edges: u8,
        /// Torsional friction coefficient (a length).
        torsion: f64,
        /// Direction of the first cone edge's lean.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        axis: Option<[f64; 3]>,
    },
    /// Dex-Net's soft fingers (3-D only): the cone plus the pure moments
    /// ±π r² μ n ([`ContactModel::SoftPatch`]).
    SoftPatch {
        /// Friction coefficient.
        mu: f64,
        /// Cone edges (3..=16, default 8).
        #[serde(default = "default_edges")]
        edges: u8,
        /// Contact patch radius r (a length; Dex-Net's default is 0.005 m).
        radius: f64,
        /// Direction of the first cone edge's lean.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        axis: Option<[f64; 3]>,
    },
}

impl ModelIn {
    /// Where the model puts the first edge of each cone.
    pub fn phase(&self) -> ConePhase<f64> {
        match *self {
            ModelIn::Coulomb { axis, .. }
            | ModelIn::SoftFinger { axis, .. }
            | ModelIn::SoftPatch { axis, .. } => axis.map_or(ConePhase::Basis, ConePhase::Axis),
            ModelIn::Frictionless => ConePhase::Basis,
        }
    }
}

/// Anything the analysis can take its wrenches from: a parsed file
/// ([`GraspIn`]) or a batch line read on the fast path ([`crate::io::batch_line::LineGrasp`]).
pub trait WrenchSource {
    /// How many wrenches it generates (for choosing a capacity).
    fn wrench_count(&self) -> usize;
    /// Builds the wrench matrix at capacity `W` (with field-named errors)
    /// and runs `f` on it where fixel-core built it: the matrix is large
    /// (`W` columns of 6), and every `Result` it were returned through
    /// would copy it once more.
    fn with_wrenches<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>) -> R,
    ) -> Result<R, GraspError>;
    /// The wrenches of the contacts in their own frame ([`centred_frame`])
    /// when the given frame's reference point is far from them, lent to `f`
    /// with both frames; `None` for raw wrenches or a frame near the contacts.
    fn with_centred<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>, Frames) -> R,
    ) -> Result<Option<R>, GraspError>;
}

/// The frame the wrenches were built in and the frame the user gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frames {
    /// The frame of the matrix lent.
    pub used: Frame<f64>,
    /// The user's frame (the one the report speaks in).
    pub user: Frame<f64>,
}

impl WrenchSource for GraspIn {
    fn wrench_count(&self) -> usize {
        GraspIn::wrench_count(self)
    }
    fn with_wrenches<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>) -> R,
    ) -> Result<R, GraspError> {
        GraspIn::with_wrenches(self, normalize, f)
    }
    fn with_centred<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>, Frames) -> R,
    ) -> Result<Option<R>, GraspError> {
        match (&self.contacts, &self.wrenches) {
            (Some(cs), None) => self.with_contacts(cs, normalize, true, f),
            _ => Ok(None),
        }
    }
}

impl WrenchSource for crate::io::batch_line::LineGrasp {
    fn wrench_count(&self) -> usize {
        crate::io::batch_line::LineGrasp::wrench_count(self)
    }
    fn with_wrenches<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>) -> R,
    ) -> Result<R, GraspError> {
        crate::io::batch_line::LineGrasp::with_wrenches(self, normalize, f)
    }
    fn with_centred<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>, Frames) -> R,
    ) -> Result<Option<R>, GraspError> {
        crate::io::batch_line::LineGrasp::with_centred(self, normalize, f)
    }
}

pub(crate) fn default_edges() -> u8 {
    8
}

impl From<ModelIn> for ContactModel<f64> {
    fn from(m: ModelIn) -> Self {
        match m {
            ModelIn::Frictionless => ContactModel::Frictionless,
            ModelIn::Coulomb { mu, edges, .. } => ContactModel::Coulomb { mu, edges },
            ModelIn::SoftFinger {
                mu, edges, torsion, ..
            } => ContactModel::SoftFinger { mu, edges, torsion },
            ModelIn::SoftPatch {
                mu, edges, radius, ..
            } => ContactModel::SoftPatch { mu, edges, radius },
        }
    }
}

/// The top-level keys of a `fixel closure` input (`description` is free
/// text for the reader; any other key is an error).
pub const GRASP_KEYS: [&str; 7] = [
    "contacts",
    "wrenches",
    "model",
    "torque_scale",
    "torque_scaling",
    "reference_point",
    "description",
];

/// A grasp as given in a file: either `contacts` (with `model`,
/// `torque_scale`, `reference_point`) or raw `wrenches`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
pub struct GraspIn {
    /// Contacts, all planar (2 numbers) or all spatial (3 numbers).
    #[serde(default)]
    pub contacts: Option<Vec<ContactIn>>,
    /// Raw wrench vectors, all of one dimension in 1..=6.
    #[serde(default)]
    pub wrenches: Option<Vec<Vec<f64>>>,
    /// Contact model (default frictionless).
    #[serde(default)]
    pub model: ModelIn,
    /// Torque length scale L (default 1): moments are divided by it.
    #[serde(default)]
    pub torque_scale: Option<f64>,
    /// Dex-Net's `torque_scaling` s: moments are multiplied by it, the
    /// same as `torque_scale` L = 1/s. Give one of the two.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_scaling: Option<f64>,
    /// Torque reference point (default the origin).
    #[serde(default)]
    pub reference_point: Option<Vec<f64>>,
}

impl GraspIn {
    /// Negates every contact normal: for grasps written with outward
    /// normals (Dex-Net's convention; fixel's normals point into the
    /// part). Raw wrenches are left as they are.
    pub fn flip_normals(&mut self) {
        for c in self.contacts.iter_mut().flatten() {
            for x in c.n.iter_mut() {
                *x = -*x;
            }
        }
    }

    /// The frame of the contacts, validated.
    pub fn frame(&self) -> Result<Frame<f64>, GraspError> {
        frame_of(
            self.torque_scale,
            self.torque_scaling,
            self.reference_point.as_deref(),
        )
    }

    /// How many wrenches the grasp generates (for choosing a capacity).
    pub fn wrench_count(&self) -> usize {
        if let Some(ws) = &self.wrenches {
            return ws.len();
        }
        let Some(cs) = &self.contacts else { return 0 };
        let spatial = cs.first().is_some_and(|c| c.p.len() == 3);
        wrench_count(self.model, spatial, cs.len())
    }

    /// Builds the wrench matrix at the host capacity. With `normalize`,
    /// contact normals are scaled to unit length first (a zero normal is
    /// still an error).
    pub fn wrenches(&self, normalize: bool) -> Result<HostWrenches, GraspError> {
        self.wrenches_in::<CAPACITY>(normalize)
    }

    /// The wrench matrix fixel analyses, one row per wrench (torque rows
    /// already divided by the torque scale): `fixel closure --wrenches`.
    pub fn wrench_rows(&self, normalize: bool) -> Result<Vec<Vec<f64>>, GraspError> {
        crate::rigid::analysis::by_capacity!(self.wrench_count(), rows_of, self, normalize)
    }

    /// [`GraspIn::wrenches`] with a chosen capacity `W` (small grasps run
    /// faster in a small capacity: less stack to clear and copy).
    pub fn wrenches_in<const W: usize>(
        &self,
        normalize: bool,
    ) -> Result<Wrenches<f64, W>, GraspError> {
        self.with_wrenches(normalize, Wrenches::clone)
    }

    /// [`WrenchSource::with_wrenches`]: the wrench matrix, with
    /// field-named errors, lent to `f`.
    pub fn with_wrenches<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>) -> R,
    ) -> Result<R, GraspError> {
        match (&self.contacts, &self.wrenches) {
            (Some(_), Some(_)) => {
                Err(invalid("give either `contacts` or `wrenches`, not both".to_string()))
            }
            (None, None) => Err(invalid(
                "missing field: give `contacts` ([{\"p\": [...], \"n\": [...]}, ...]) or `wrenches` ([[...], ...])"
                    .to_string(),
            )),
            (None, Some(ws)) => {
                let refs: Vec<&[f64]> = ws.iter().map(|w| w.as_slice()).collect();
                raw_wrenches(&refs, f)
            }
            (Some(cs), None) => self
                .with_contacts(cs, normalize, false, |g, _| f(g))?
                .ok_or(GraspError::Numerical(Error::Numerical)),
        }
    }

    /// The contacts as fixel-core's planar or spatial contacts, checked for
    /// one dimension, into [`lend_contacts`] (in their own frame with
    /// `centred`, see [`WrenchSource::with_centred`]).
    fn with_contacts<const W: usize, R>(
        &self,
        cs: &[ContactIn],
        normalize: bool,
        centred: bool,
        f: impl FnOnce(&Wrenches<f64, W>, Frames) -> R,
    ) -> Result<Option<R>, GraspError> {
        let first = cs
            .first()
            .ok_or_else(|| invalid("field `contacts`: is empty"))?;
        let dim = first.p.len();
        if dim != 2 && dim != 3 {
            return Err(invalid(format!(
                "field `contacts[0].p`: must have 2 (planar) or 3 (spatial) numbers, has {dim}"
            )));
        }
        for (i, c) in cs.iter().enumerate() {
            if c.p.len() != dim {
                return Err(invalid(format!(
                    "field `contacts[{i}].p`: has {} numbers but contacts[0].p has {dim}: all contacts must be planar or all spatial",
                    c.p.len()
                )));
            }
            if c.n.len() != dim {
                return Err(invalid(format!(
                    "field `contacts[{i}].n`: has {} numbers, expected {dim}",
                    c.n.len()
                )));
            }
        }
        let frame = self.frame()?;
        if dim == 2 {
            let v: Vec<Contact2<f64>> = cs
                .iter()
                .map(|c| Contact2 {
                    p: [c.p[0], c.p[1]],
                    n: [c.n[0], c.n[1]],
                })
                .collect();
            lend_contacts(&v, self.model, frame, normalize, centred, f)
        } else {
            let v: Vec<Contact3<f64>> = cs
                .iter()
                .map(|c| Contact3 {
                    p: [c.p[0], c.p[1], c.p[2]],
                    n: [c.n[0], c.n[1], c.n[2]],
                })
                .collect();
            lend_contacts(&v, self.model, frame, normalize, centred, f)
        }
    }
}

fn rows_of<const W: usize, S: WrenchSource>(
    src: &S,
    normalize: bool,
) -> Result<Vec<Vec<f64>>, GraspError> {
    src.with_wrenches::<W, _>(normalize, |g| {
        g.columns()
            .iter()
            .map(|w| w.get(..g.dim()).unwrap_or(&[]).to_vec())
            .collect()
    })
}

/// How many wrenches `contacts` contacts generate under `model`.
pub fn wrench_count(model: ModelIn, spatial: bool, contacts: usize) -> usize {
    let model: ContactModel<f64> = model.into();
    contacts.saturating_mul(model.wrenches_per_contact(spatial))
}

/// The torque frame from the optional `torque_scale` (L, moments divided
/// by it), `torque_scaling` (Dex-Net's s, moments multiplied by it: L =
/// 1/s) and `reference_point` inputs, validated with field-named errors.
pub fn frame_of(
    torque_scale: Option<f64>,
    torque_scaling: Option<f64>,
    reference_point: Option<&[f64]>,
) -> Result<Frame<f64>, GraspError> {
    let mut frame = Frame::default();
    let torque_scale = match (torque_scale, torque_scaling) {
        (Some(_), Some(_)) => {
            return Err(invalid(
                "fields `torque_scale` and `torque_scaling`: give one (torque_scale = 1 / torque_scaling)",
            ));
        }
        (None, Some(s)) => {
            let l = 1.0 / s;
            if !(s.is_finite() && s > 0.0 && l.is_finite()) {
                return Err(invalid(format!(
                    "field `torque_scaling`: must be a finite number > 0 whose inverse is finite, got {s}"
                )));
            }
            Some(l)
        }
        (l, None) => l,
    };
    if let Some(l) = torque_scale {
        if !(l.is_finite() && l > 0.0) {
            return Err(invalid(format!(
                "field `torque_scale`: must be a finite number > 0, got {l}"
            )));
        }
        frame.torque_scale = l;
    }
    if let Some(c) = reference_point {
        if !(c.len() == 2 || c.len() == 3) || !c.iter().all(|x| x.is_finite()) {
            return Err(invalid(
                "field `reference_point`: must be 2 or 3 finite numbers".to_string(),
            ));
        }
        for (dst, src) in frame.reference.iter_mut().zip(c) {
            *dst = *src;
        }
    }
    Ok(frame)
}

/// `n` scaled to unit length (a zero or non-finite normal is left as it is,
/// for fixel-core to reject).
fn unit<const D: usize>(n: [f64; D]) -> [f64; D] {
    let l = n.iter().map(|x| x * x).sum::<f64>().sqrt();
    if l > 0.0 && l.is_finite() {
        n.map(|x| x / l)
    } else {
        n
    }
}

/// Planar ([`Contact2`]) or spatial ([`Contact3`]) contacts: what the one
/// wrench builder, [`contact_wrenches`], needs of each.
pub trait Contact: Copy {
    /// The contact with its normal scaled to unit length (a zero or non-finite
    /// normal is left as it is, for fixel-core to reject).
    fn normalized(self) -> Self;
    /// The normal as given.
    fn normal(&self) -> &[f64];
    /// The contact point.
    fn point(&self) -> &[f64];
    /// fixel-core's wrench matrix of these contacts.
    fn wrenches<const W: usize>(
        cs: &[Self],
        model: ModelIn,
        frame: Frame<f64>,
    ) -> Result<Wrenches<f64, W>, Error>;
}

impl Contact for Contact2<f64> {
    fn normalized(self) -> Self {
        Contact2 {
            p: self.p,
            n: unit(self.n),
        }
    }
    fn normal(&self) -> &[f64] {
        &self.n
    }
    fn point(&self) -> &[f64] {
        &self.p
    }
    fn wrenches<const W: usize>(
        cs: &[Self],
        model: ModelIn,
        frame: Frame<f64>,
    ) -> Result<Wrenches<f64, W>, Error> {
        Wrenches::from_planar(cs, model.into(), frame)
    }
}

impl Contact for Contact3<f64> {
    fn normalized(self) -> Self {
        Contact3 {
            p: self.p,
            n: unit(self.n),
        }
    }
    fn normal(&self) -> &[f64] {
        &self.n
    }
    fn point(&self) -> &[f64] {
        &self.p
    }
    fn wrenches<const W: usize>(
        cs: &[Self],
        model: ModelIn,
        frame: Frame<f64>,
    ) -> Result<Wrenches<f64, W>, Error> {
        Wrenches::from_spatial_phased(cs, model.into(), frame, model.phase())
    }
}

/// A reference point farther from the contacts than this many times their
/// spread (RMS distance from their centroid) makes the torque rows of G
/// nearly combinations of its force rows: the verdict is then taken in the
/// contacts' own frame ([`centred_frame`]).
pub const FAR_REFERENCE: f64 = 1024.0;

/// The contacts' own frame, reference point at their centroid and torque
/// scale their spread, when `user`'s reference point is more than
/// [`FAR_REFERENCE`] spreads away; `None` otherwise (or when the contacts
/// have no spread or non-finite points, which the matrix's checks report).
pub fn centred_frame<C: Contact>(
    cs: &[C],
    user: Frame<f64>,
) -> Result<Option<Frame<f64>>, GraspError> {
    let Some(first) = cs.first() else {
        return Ok(None);
    };
    let dim = first.point().len();
    let n = cs.len() as f64;
    let mut c = [0.0f64; 3];
    for p in cs {
        for (ck, x) in c.iter_mut().zip(p.point()) {
            *ck += x / n;
        }
    }
    // max-norms first, so that neither the spread nor the size overflows
    // or underflows for coordinates near the ends of the float range
    let off = |p: &C| {
        p.point()
            .iter()
            .zip(&c)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let reach = cs.iter().map(off).fold(0.0, f64::max);
    let size = cs
        .iter()
        .flat_map(|p| p.point().iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    if !(reach.is_finite() && size.is_finite()) {
        return Ok(None);
    }
    // coincident contacts are a grasp; contacts one or two ulps apart are
    // distinct points whose geometry the coordinates no longer hold
    if reach > 0.0 && !(reach > LOST_DIGITS * f64::EPSILON * size) {
        return Err(invalid(format!(
            "field `contacts`: the contacts are {size:.3e} from the origin but at most {reach:.3e} apart: their coordinates cannot tell them apart (move the part near the origin)"
        )));
    }
    let away = user
        .reference
        .iter()
        .zip(&c)
        .take(dim)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    // The spread is at least reach / √n (the farthest contact alone), so a
    // reference nearer than FAR_REFERENCE times that (less a margin far
    // above the rounding of either side) is not far: the common case skips
    // the spread's pass and its divisions, with the same answer.
    if away <= FAR_REFERENCE * reach / n.sqrt() * (1.0 - 1e-6) {
        return Ok(None);
    }
    let spread = reach
        * (cs
            .iter()
            .map(|p| {
                p.point()
                    .iter()
                    .zip(&c)
                    .map(|(x, y)| ((x - y) / reach).powi(2))
                    .sum::<f64>()
            })
            .sum::<f64>()
            / n)
            .sqrt();
    if !(spread > 0.0 && spread.is_finite() && away > FAR_REFERENCE * spread) {
        return Ok(None);
    }
    Ok(Some(Frame {
        reference: c,
        torque_scale: spread,
    }))
}

/// Distinct contacts no more than this many ulps of their coordinates apart
/// cannot be told apart: the grasp's geometry is lost to rounding in the
/// input, and it is refused rather than analysed.
pub const LOST_DIGITS: f64 = 2.0;

/// [`contact_wrenches`] in the user's frame, or with `centred` in the
/// contacts' own frame when the user's is far from them (else `None`), lent
/// to `f` with both frames.
pub(crate) fn lend_contacts<C: Contact, const W: usize, R>(
    cs: &[C],
    model: ModelIn,
    user: Frame<f64>,
    normalize: bool,
    centred: bool,
    f: impl FnOnce(&Wrenches<f64, W>, Frames) -> R,
) -> Result<Option<R>, GraspError> {
    let used = if centred {
        match centred_frame(cs, user)? {
            Some(c) => c,
            None => return Ok(None),
        }
    } else {
        user
    };
    contact_wrenches(cs, model, used, normalize, |g| f(g, Frames { used, user })).map(Some)
}

/// An escape twist (v, ω) computed in `frames.used` as the same rigid
/// motion in `frames.user`: v moves with the reference point,
/// v_user = v + ω × (c_user − c_used), and the twist is scaled to unit
/// length in the user frame's dual coordinates (v, L ω), as fixel-core gives it.
pub fn twist_in_user_frame(t: &[f64], frames: Frames) -> Vec<f64> {
    let (cu, cn) = (frames.user.reference, frames.used.reference);
    let d = [cu[0] - cn[0], cu[1] - cn[1], cu[2] - cn[2]];
    let mut out = t.to_vec();
    let l = frames.user.torque_scale;
    let origin = match t.len() {
        3 => {
            let w = t[2];
            out[0] += -w * d[1];
            out[1] += w * d[0];
            Origin::Planar
        }
        6 => {
            let w = [t[3], t[4], t[5]];
            out[0] += w[1] * d[2] - w[2] * d[1];
            out[1] += w[2] * d[0] - w[0] * d[2];
            out[2] += w[0] * d[1] - w[1] * d[0];
            Origin::Spatial
        }
        _ => return out,
    };
    let rot = origin.rotational();
    let norm = out
        .iter()
        .enumerate()
        .map(|(k, x)| {
            if rot.contains(&k) {
                (x * l) * (x * l)
            } else {
                x * x
            }
        })
        .sum::<f64>()
        .sqrt();
    if norm > 0.0 {
        out.iter_mut().for_each(|x| *x /= norm);
    }
    out
}

/// The wrenches of planar or spatial contacts (normals scaled first with
/// `normalize`), with field-named errors, lent to `f`.
pub fn contact_wrenches<C: Contact, const W: usize, R>(
    cs: &[C],
    model: ModelIn,
    frame: Frame<f64>,
    normalize: bool,
    f: impl FnOnce(&Wrenches<f64, W>) -> R,
) -> Result<R, GraspError> {
    let res = if normalize {
        let v: Vec<C> = cs.iter().map(|c| c.normalized()).collect();
        C::wrenches(&v, model, frame)
    } else {
        C::wrenches(cs, model, frame)
    };
    lend(&res, f, |e| {
        contact_error(e, |i| cs.get(i).map(|c| c.normal().to_vec()))
    })
}

/// Raw wrench vectors into the wrench matrix, with field-named errors,
/// lent to `f`.
pub fn raw_wrenches<const W: usize, R>(
    rows: &[&[f64]],
    f: impl FnOnce(&Wrenches<f64, W>) -> R,
) -> Result<R, GraspError> {
    lend(&Wrenches::from_raw(rows), f, |e| {
        core_input_error(e, "wrenches")
    })
}

/// `f` of the matrix fixel-core built, or its error named by `name`. The
/// matrix is only borrowed: it stays in the caller's frame, where
/// fixel-core wrote it.
fn lend<const W: usize, R>(
    res: &Result<Wrenches<f64, W>, Error>,
    f: impl FnOnce(&Wrenches<f64, W>) -> R,
    name: impl FnOnce(Error) -> GraspError,
) -> Result<R, GraspError> {
    match res {
        Ok(g) => Ok(f(g)),
        Err(e) => Err(name(*e)),
    }
}

/// A contact-conversion error, naming the contact; `normal(i)` gives the
/// normal of contact i as given (for the length in the message).
fn contact_error(e: Error, normal: impl Fn(usize) -> Option<Vec<f64>>) -> GraspError {
    match e {
        Error::NonUnitNormal { index } => {
            let l = normal(index)
                .map(|n| n.iter().map(|x| x * x).sum::<f64>().sqrt())
                .unwrap_or(f64::NAN);
            invalid(format!(
                "field `contacts[{index}].n`: not a unit vector (length {l}); give a unit normal or pass --normalize"
            ))
        }
        e => core_input_error(e, "contacts"),
    }
}

/// Turns a fixel-core validation error into a field-named input error.
pub fn core_input_error(e: Error, field: &str) -> GraspError {
    match e {
        Error::NonFinite { index } => invalid(format!(
            "field `{field}[{index}]`: a number is NaN or infinite"
        )),
        Error::ZeroNormal { index } => invalid(format!(
            "field `{field}[{index}].n`: the normal has zero length"
        )),
        Error::Dimension {
            index,
            expected,
            found,
        } => invalid(format!(
            "field `{field}[{index}]`: has {found} numbers, expected {expected} (all wrenches must have one dimension in 1..=6)"
        )),
        Error::TooMany { given, capacity } => invalid(format!(
            "field `{field}`: {given} wrenches would be generated, the capacity is {capacity}"
        )),
        Error::Empty => invalid(format!("field `{field}`: is empty")),
        Error::Parameter(what) => invalid(format!("field `model`: {what}")),
        Error::SoftFingerInPlane => {
            invalid("field `model`: soft_finger needs 3-D contacts".to_string())
        }
        other => GraspError::Numerical(other),
    }
}
