//! Contact wrenches: the columns of the grasp matrix G.
//!
//! A contact at point `p` with inward unit normal `n` (see [`crate::contact`])
//! pushing with unit force along a direction `f` applies the wrench
//!
//! * in 3-D: `w = [f ; (p − c) × f / L]` (6 numbers: force, then moment),
//! * in the plane: `w = [f_x, f_y, ((p − c) × f)_z / L]` (3 numbers),
//!
//! where `c` is the torque **reference point** and `L` the torque **length
//! scale** of the [`Frame`]. Closure verdicts and the margin t* do not depend
//! on `c` or `L`; the epsilon metric, the volume measure and singular values do,
//! so reports state both. Raw wrenches of any dimension 1..=6 are taken as given.

use crate::contact::{ConePhase, Contact2, Contact3, ContactModel, cross, tangent_angle};
use crate::{Error, Real};

/// Largest wrench-space dimension.
pub const MAX_DIM: usize = 6;

/// Where torques are taken about, and in which length unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame<T> {
    /// Torque reference point `c` (the z entry is ignored for planar contacts).
    pub reference: [T; 3],
    /// Torque length scale `L` > 0: moments are divided by it so that all
    /// wrench coordinates share the unit of force.
    pub torque_scale: T,
}

impl<T: Real> Default for Frame<T> {
    /// The papers' frame: torques about the origin, `L = 1`.
    fn default() -> Self {
        Frame {
            reference: [T::zero(); 3],
            torque_scale: T::one(),
        }
    }
}

impl<T: Real> Frame<T> {
    fn validate(&self) -> Result<(), Error> {
        if !self.reference.iter().all(|x| x.finite()) {
            return Err(Error::Parameter("reference point must be finite"));
        }
        if !(self.torque_scale.finite() && self.torque_scale > T::zero()) {
            return Err(Error::Parameter("torque_scale must be finite and > 0"));
        }
        Ok(())
    }
}

/// What the wrenches were built from, so that twists can be reported in
/// physical units.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Planar contacts: wrench `(f_x, f_y, m_z/L)`, twist `(v_x, v_y, ω_z)`.
    Planar,
    /// Spatial contacts: wrench `(f, m/L)`, twist `(v, ω)`.
    Spatial,
    /// Raw wrench vectors: the twist is the dual vector `d` with `w·d`.
    Raw,
}

impl Origin {
    /// The rotational (torque, or angular velocity) entries of a wrench or
    /// twist of this origin: `2..3` planar, `3..6` spatial, none raw.
    pub fn rotational(self) -> core::ops::Range<usize> {
        match self {
            Origin::Planar => 2..3,
            Origin::Spatial => 3..6,
            Origin::Raw => 0..0,
        }
    }
}

/// A set of at most `W` wrenches of one dimension: the grasp matrix G, one
/// column per wrench, stored on the stack.
#[derive(Clone, Debug)]
pub struct Wrenches<T, const W: usize> {
    dim: usize,
    len: usize,
    cols: [[T; MAX_DIM]; W],
    owner: [u16; W],
    origin: Origin,
    torque_scale: T,
    /// The largest lever arm |p − c| (or torsion length) of the contacts:
    /// the scale of the torques before the division by L, and so of their
    /// rounding (0 for raw wrenches).
    reach: T,
}

impl<T: Real, const W: usize> Wrenches<T, W> {
    /// An empty set of the given dimension (1..=6), for raw wrenches pushed one by one.
    pub fn new(dim: usize) -> Result<Self, Error> {
        if dim == 0 || dim > MAX_DIM {
            return Err(Error::Dimension {
                index: 0,
                expected: MAX_DIM,
                found: dim,
            });
        }
        Ok(Wrenches {
            dim,
            len: 0,
            cols: [[T::zero(); MAX_DIM]; W],
            owner: [0; W],
            origin: Origin::Raw,
            torque_scale: T::one(),
            reach: T::zero(),
        })
    }

    /// Raw wrenches, all of one dimension in 1..=6 (as the papers state their
    /// examples, e.g. Xiong's planar P1..P4).
    pub fn from_raw(wrenches: &[&[T]]) -> Result<Self, Error> {
        let first = wrenches.first().ok_or(Error::Empty)?;
        if wrenches.len() > W {
            return Err(Error::TooMany {
                given: wrenches.len(),
                capacity: W,
            });
        }
        let mut set = Self::new(first.len())?;
        for w in wrenches {
            set.push_raw(w)?;
        }
        Ok(set)
    }

    /// Appends one raw wrench; its owner (contact index) is its own index.
    pub fn push_raw(&mut self, w: &[T]) -> Result<(), Error> {
        let index = self.len;
        if w.len() != self.dim {
            return Err(Error::Dimension {
                index,
                expected: self.dim,
                found: w.len(),
            });
        }
        if !w.iter().all(|x| x.finite()) {
            return Err(Error::NonFinite { index });
        }
        let mut col = [T::zero(); MAX_DIM];
        for (c, x) in col.iter_mut().zip(w.iter()) {
            *c = *x;
        }
        self.push_col(col, index)
    }

    fn push_col(&mut self, col: [T; MAX_DIM], owner: usize) -> Result<(), Error> {
        let slot = self.cols.get_mut(self.len).ok_or(Error::TooMany {
            given: self.len + 1,
            capacity: W,
        })?;
        *slot = col;
        if let Some(o) = self.owner.get_mut(self.len) {
            *o = u16::try_from(owner).unwrap_or(u16::MAX);
        }
        self.len += 1;
        Ok(())
    }

    /// Wrenches of planar contacts under a contact model, in the given frame.
    pub fn from_planar(
        contacts: &[Contact2<T>],
        model: ContactModel<T>,
        frame: Frame<T>,
    ) -> Result<Self, Error> {
        model.validate(false)?;
        frame.validate()?;
        if model.is_spatial_only() {
            return Err(Error::SoftFingerInPlane);
        }
        if contacts.is_empty() {
            return Err(Error::Empty);
        }
        let needed = contacts
            .len()
            .saturating_mul(model.wrenches_per_contact(false));
        if needed > W || contacts.len() > usize::from(u16::MAX) {
            return Err(Error::TooMany {
                given: needed,
                capacity: W.min(usize::from(u16::MAX)),
            });
        }
        let mut set = Self::new(3)?;
        set.origin = Origin::Planar;
        set.torque_scale = frame.torque_scale;
        let l = frame.torque_scale;
        let [cx, cy, _] = frame.reference;
        for (i, c) in contacts.iter().enumerate() {
            let n = check_normal(i, &c.p, &c.n)?;
            let (rx, ry) = (c.p[0] - cx, c.p[1] - cy);
            set.reach = set.reach.max_num(rx.abs()).max_num(ry.abs());
            let mut push = |fx: T, fy: T| {
                let mut col = [T::zero(); MAX_DIM];
                col[0] = fx;
                col[1] = fy;
                col[2] = per_scale(rx * fy - ry * fx, l);
                set.push_col(col, i)
            };
            match model {
                ContactModel::Coulomb { mu, .. } if mu > T::zero() => {
                    let (tx, ty) = (-n[1], n[0]);
                    push(n[0] + mu * tx, n[1] + mu * ty)?;
                    push(n[0] - mu * tx, n[1] - mu * ty)?;
                }
                _ => push(n[0], n[1])?,
            }
        }
        Ok(set)
    }

    /// Wrenches of spatial contacts under a contact model, in the given
    /// frame, with fixel's cone phase ([`ConePhase::Basis`]).
    pub fn from_spatial(
        contacts: &[Contact3<T>],
        model: ContactModel<T>,
        frame: Frame<T>,
    ) -> Result<Self, Error> {
        Self::from_spatial_phased(contacts, model, frame, ConePhase::Basis)
    }

    /// [`Wrenches::from_spatial`] with the friction cones' first edges
    /// placed by `phase` (e.g. Dex-Net's, along the object's x axis).
    pub fn from_spatial_phased(
        contacts: &[Contact3<T>],
        model: ContactModel<T>,
        frame: Frame<T>,
        phase: ConePhase<T>,
    ) -> Result<Self, Error> {
        model.validate(true)?;
        frame.validate()?;
        phase.validate()?;
        if contacts.is_empty() {
            return Err(Error::Empty);
        }
        let needed = contacts
            .len()
            .saturating_mul(model.wrenches_per_contact(true));
        if needed > W || contacts.len() > usize::from(u16::MAX) {
            return Err(Error::TooMany {
                given: needed,
                capacity: W.min(usize::from(u16::MAX)),
            });
        }
        let mut set = Self::new(6)?;
        set.origin = Origin::Spatial;
        set.torque_scale = frame.torque_scale;
        let l = frame.torque_scale;
        let c0 = frame.reference;
        for (i, c) in contacts.iter().enumerate() {
            let n = check_normal(i, &c.p, &c.n)?;
            let n = [n[0], n[1], n.get(2).copied().unwrap_or(T::zero())];
            let r = [c.p[0] - c0[0], c.p[1] - c0[1], c.p[2] - c0[2]];
            set.reach = r.iter().fold(set.reach, |m, x| m.max_num(x.abs()));
            let patch = match model {
                ContactModel::SoftPatch { mu, radius, .. } if radius > T::zero() => {
                    Some(T::c(core::f64::consts::PI) * radius * radius * mu)
                }
                _ => None,
            };
            if let ContactModel::SoftFinger { torsion, .. } = model {
                set.reach = set.reach.max_num(torsion.abs());
            }
            if let Some(g) = patch {
                set.reach = set.reach.max_num(g);
            }
            let mut push = |f: [T; 3], extra: [T; 3]| {
                let m = cross(r, f);
                let col = [
                    f[0],
                    f[1],
                    f[2],
                    per_scale(m[0] + extra[0], l),
                    per_scale(m[1] + extra[1], l),
                    per_scale(m[2] + extra[2], l),
                ];
                set.push_col(col, i)
            };
            let zero = [T::zero(); 3];
            let (mu, edges, torsion) = match model {
                ContactModel::Frictionless => (T::zero(), 0, None),
                ContactModel::Coulomb { mu, edges } => (mu, edges, None),
                ContactModel::SoftFinger { mu, edges, torsion } => (mu, edges, Some(torsion)),
                ContactModel::SoftPatch { mu, edges, .. } => (mu, edges, None),
            };
            if mu > T::zero() {
                let (t1, t2) = phase.basis(n);
                for j in 0..edges {
                    let (ca, sa) = tangent_angle::<T>(edges, j);
                    let f = [
                        n[0] + mu * (ca * t1[0] + sa * t2[0]),
                        n[1] + mu * (ca * t1[1] + sa * t2[1]),
                        n[2] + mu * (ca * t1[2] + sa * t2[2]),
                    ];
                    push(f, zero)?;
                }
            } else {
                push(n, zero)?;
            }
            if let Some(g) = torsion {
                push(n, [g * n[0], g * n[1], g * n[2]])?;
                push(n, [-g * n[0], -g * n[1], -g * n[2]])?;
            }
            if let (Some(g), true) = (patch, mu > T::zero()) {
                // pure moments: no force, so no lever-arm term
                let m = [g * n[0], g * n[1], g * n[2]];
                let col = |s: T| {
                    [
                        T::zero(),
                        T::zero(),
                        T::zero(),
                        per_scale(s * m[0], l),
                        per_scale(s * m[1], l),
                        per_scale(s * m[2], l),
                    ]
                };
                set.push_col(col(T::one()), i)?;
                set.push_col(col(-T::one()), i)?;
            }
        }
        Ok(set)
    }

    /// Wrench-space dimension n (3 planar, 6 spatial, or the raw dimension).
    pub fn dim(&self) -> usize {
        self.dim
    }
    /// Number of wrenches m.
    pub fn len(&self) -> usize {
        self.len
    }
    /// `true` when there are no wrenches.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// What the wrenches were built from.
    pub fn origin(&self) -> Origin {
        self.origin
    }
    /// Torque length scale L of the frame the wrenches were built in (1 for raw).
    pub fn torque_scale(&self) -> T {
        self.torque_scale
    }
    /// The wrenches, each padded with zeros to 6 entries (only the first `dim` matter).
    pub fn columns(&self) -> &[[T; MAX_DIM]] {
        self.cols.get(..self.len).unwrap_or(&[])
    }
    /// For each wrench, the index of the contact that generated it.
    pub fn owners(&self) -> &[u16] {
        self.owner.get(..self.len).unwrap_or(&[])
    }

    /// A copy with the torque rows of contact wrenches multiplied by the
    /// power of two nearest L / reach (exactly), then the whole matrix by one
    /// power of two into range ([`Wrenches::uniformly_scaled`]), and the row
    /// factors; `None` when neither is needed (L within 2^±[`ROW_SLACK`] of
    /// the lever arms, entries within 2^±64 of 1). The torques are then those of a torque scale equal to the lever
    /// arms, whatever L the user chose (1e-300 or 1e300): closure verdicts,
    /// ranks, margins and forces do not change under this scaling
    /// (D G λ = 0 ⇔ G λ = 0), while the rank and LP tolerances, relative to
    /// the largest entry, then see the torques. The factor comes from the
    /// geometry, not from the torques' size: torques that are rounding noise
    /// (every contact through the reference point, as on a sphere) must stay
    /// noise, never become directions the contacts resist.
    pub(crate) fn equilibrated(&self) -> Option<(Self, [T; MAX_DIM])> {
        let mut scales = [T::one(); MAX_DIM];
        let torques = self.torque_factor().map(|s| {
            let mut out = self.clone();
            for k in self.rotational() {
                if let Some(x) = scales.get_mut(k) {
                    *x = s;
                }
            }
            for c in out.cols.iter_mut().take(self.len) {
                for (x, s) in c.iter_mut().zip(scales.iter()) {
                    *x *= *s;
                }
            }
            out
        });
        // then the whole matrix into range, as [`Wrenches::uniformly_scaled`]
        let (out, u) = match torques {
            Some(t) => match t.uniformly_scaled() {
                Some(scaled) => scaled,
                None => (t, T::one()),
            },
            None => self.uniformly_scaled()?,
        };
        for x in &mut scales {
            *x *= u;
        }
        Some((out, scales))
    }

    /// The power of two nearest L / reach, when it is farther than
    /// 2^±[`ROW_SLACK`] from 1 (see [`Wrenches::equilibrated`]).
    fn torque_factor(&self) -> Option<T> {
        if self.rotational().is_empty() {
            return None;
        }
        // In T: on a Cortex-M4F an f64 quotient is a software division
        // (≈ 120 instructions). In f32 the quotient is the f64 one rounded
        // (double rounding through 53 ≥ 2·24 + 2 bits is innocuous), so the
        // factor is the same; the slack test sees T's quotient.
        let ratio = self.reach / self.torque_scale;
        if !(ratio > T::zero() && ratio.finite()) {
            return None;
        }
        let (_, e) = ratio.frexp();
        if (-ROW_SLACK..=ROW_SLACK).contains(&(e - 1)) {
            return None;
        }
        Some(pow2_near_inverse(ratio))
    }

    /// A copy of G times one power of two c that brings its largest entry
    /// into [1, 2), and c; `None` when that entry lies within 2^±64 of 1.
    /// Uniform scaling keeps every measure in proportion (ε, σ by c, the
    /// volume by c^r), so entries near the ends of the float range (1e±300)
    /// are analysed without overflow or underflow.
    pub(crate) fn uniformly_scaled(&self) -> Option<(Self, T)> {
        // The largest |entry| and its exponent, in T: on a Cortex-M4F every
        // f64 step is software. (Entries are finite, so a plain comparison
        // is an exact max.)
        let mx = self
            .columns()
            .iter()
            .flat_map(|c| c.iter().take(self.dim))
            .fold(T::zero(), |m, x| {
                let a = x.abs();
                if a > m { a } else { m }
            });
        let (_, e) = mx.frexp();
        if !(mx > T::zero() && mx.finite()) || (-64..=64).contains(&(e - 1)) {
            return None;
        }
        let c = pow2_near_inverse(mx);
        let mut out = self.clone();
        for col in out.cols.iter_mut().take(self.len) {
            for x in col.iter_mut() {
                *x *= c;
            }
        }
        Some((out, c))
    }

    /// The escape twist of G from one of D G (`scales` = D, from
    /// [`Wrenches::equilibrated`]): the dual d of D G gives D d for G,
    /// normalized to unit length in dual coordinates as [`Wrenches::twist_from_dual`] expects.
    pub(crate) fn unscaled_twist(&self, t: [T; MAX_DIM], scales: &[T; MAX_DIM]) -> [T; MAX_DIM] {
        // back to the dual of D G (undo the /L), then d = D d'
        let mut d = self.dual_from_twist(t);
        for (x, s) in d.iter_mut().zip(scales.iter()) {
            *x *= *s;
        }
        let norm = d.iter().fold(T::zero(), |a, x| a + *x * *x).root();
        if norm > T::zero() {
            for x in &mut d {
                *x /= norm;
            }
        }
        self.twist_from_dual(d)
    }

    /// The inverse of [`Wrenches::twist_from_dual`].
    fn dual_from_twist(&self, t: [T; MAX_DIM]) -> [T; MAX_DIM] {
        let mut d = t;
        for k in self.rotational() {
            if let Some(x) = d.get_mut(k) {
                *x *= self.torque_scale;
            }
        }
        d
    }

    /// The rotational (torque) entries of a wrench.
    fn rotational(&self) -> core::ops::Range<usize> {
        self.origin.rotational()
    }

    /// Converts a dual vector `d` (with `w·d` the power of wrench `w`) into a
    /// physical twist: moment entries divided by nothing, rotational entries
    /// divided by L, so that `n·(v + ω × (p − c)) = w·d`.
    pub(crate) fn twist_from_dual(&self, d: [T; MAX_DIM]) -> [T; MAX_DIM] {
        let l = self.torque_scale;
        let mut t = d;
        for k in self.rotational() {
            if let Some(x) = t.get_mut(k) {
                *x /= l;
            }
        }
        t
    }
}

/// The power of two 2^k with x·2^k in [1, 2) (exact scaling), or 1 where
/// x is not a positive finite number or 2^k is not representable in T.
pub(crate) fn pow2_near_inverse<T: Real>(x: T) -> T {
    if !(x > T::zero() && x.finite()) {
        return T::one();
    }
    let (_, e) = x.frexp();
    let s = T::one().ldexp(1 - e);
    if s.finite() && s > T::zero() {
        s
    } else {
        T::one()
    }
}

/// Torques whose torque scale is within 2^±20 of their lever arms need no
/// rescaling for the closure tolerances (see [`crate::analyze`]).
pub const ROW_SLACK: i32 = 20;

/// Validates a contact's numbers and normal; returns the normal scaled to
/// unit length and padded to 3. A normal within 1e-3 of unit length is a
/// direction rounded in the writing (0.7071, 0.7071): its length carries no
/// meaning, so it must not scale the wrench (and the epsilon with it).
/// A moment `m` in units of the torque scale `l`: `m / l`, without the
/// division at the default scale 1 (`m / 1` is `m` exactly, so the result
/// is the same; a batch of frictionless grasps spends about 3 % of its time
/// in these divisions otherwise).
#[inline]
fn per_scale<T: Real>(m: T, l: T) -> T {
    if l == T::c(1.0) { m } else { m / l }
}

fn check_normal<T: Real>(index: usize, p: &[T], n: &[T]) -> Result<[T; 3], Error> {
    if !p.iter().chain(n.iter()).all(|x| x.finite()) {
        return Err(Error::NonFinite { index });
    }
    let norm2 = n.iter().fold(T::zero(), |a, x| a + *x * *x);
    if norm2 == T::zero() {
        return Err(Error::ZeroNormal { index });
    }
    let norm = norm2.root();
    if (norm - T::one()).abs() > T::c(1e-3) {
        return Err(Error::NonUnitNormal { index });
    }
    let mut out = [T::zero(); 3];
    for (o, x) in out.iter_mut().zip(n.iter()) {
        *o = *x / norm;
    }
    Ok(out)
}
