//! Contacts and contact models.
//!
//! **Normal convention (the one convention of all of fixel):** a contact's
//! normal `n` is the unit vector along which the contact pushes the part, that
//! is the part's *inward* surface normal at the contact point. A frictionless
//! contact can apply any force `λ n` with `λ ≥ 0`.

use crate::Real;

/// A contact on a planar part: point `p` and inward unit normal `n`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact2<T> {
    /// Contact point.
    pub p: [T; 2],
    /// Inward unit normal (direction of the force on the part).
    pub n: [T; 2],
}

/// A contact on a spatial part: point `p` and inward unit normal `n`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact3<T> {
    /// Contact point.
    pub p: [T; 3],
    /// Inward unit normal (direction of the force on the part).
    pub n: [T; 3],
}

/// How a contact transmits force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactModel<T> {
    /// A frictionless point contact: one wrench per contact.
    Frictionless,
    /// A Coulomb point contact with friction coefficient `mu`. In 3-D the cone
    /// is linearized by `edges` (3..=16) edges *on* the cone (an inscribed
    /// pyramid, so the analysis is conservative); each edge is `n + mu·t_j`,
    /// with the normal component 1. In the plane the cone has exactly two
    /// edges, `n ± mu·t`, and `edges` is ignored.
    Coulomb {
        /// Friction coefficient, finite and ≥ 0.
        mu: T,
        /// Number of cone edges in 3-D.
        edges: u8,
    },
    /// A soft finger (3-D only): the Coulomb pyramid plus a torsional moment
    /// about the normal of at most `torsion · f_n` (`torsion` is a length, the
    /// torsional friction coefficient). Linearized as the `edges` cone edges
    /// plus the two wrenches `[n; (r×n ± torsion·n)/L]`.
    SoftFinger {
        /// Friction coefficient, finite and ≥ 0.
        mu: T,
        /// Number of cone edges (3..=16).
        edges: u8,
        /// Torsional friction coefficient (a length), finite and ≥ 0.
        torsion: T,
    },
    /// Dex-Net's soft finger (3-D only): the Coulomb pyramid plus two pure
    /// moments `[0; ±π r² μ n / L]` per contact, the torsion of a contact
    /// patch of radius `radius`. Unlike [`ContactModel::SoftFinger`] the
    /// moment does not grow with the normal force (Dex-Net's
    /// `PointGraspMetrics3D.grasp_matrix`).
    SoftPatch {
        /// Friction coefficient, finite and ≥ 0.
        mu: T,
        /// Number of cone edges (3..=16).
        edges: u8,
        /// Contact patch radius (a length), finite and ≥ 0.
        radius: T,
    },
}

/// Where the first edge of each linearized 3-D friction cone points (the
/// cone's phase). Verdicts and margins of a fine cone hardly depend on it,
/// but epsilon does, so another tool's numbers are reproduced only with its phase.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum ConePhase<T> {
    /// fixel's basis: the first edge leans along the unit tangent
    /// perpendicular to the coordinate axis on which `n` is smallest.
    #[default]
    Basis,
    /// The first edge leans along the projection of this direction on the
    /// tangent plane (Dex-Net: the object's x axis, `[1, 0, 0]`). Where the
    /// direction is within about 1e-14 rad of the normal, fixel's basis.
    Axis([T; 3]),
}

impl<T: Real> ContactModel<T> {
    /// Number of wrenches one contact generates in the given dimension (2 or 3).
    pub fn wrenches_per_contact(&self, spatial: bool) -> usize {
        match *self {
            ContactModel::Frictionless => 1,
            ContactModel::Coulomb { mu, edges } => {
                if mu == T::zero() {
                    1
                } else if spatial {
                    usize::from(edges)
                } else {
                    2
                }
            }
            ContactModel::SoftFinger { mu, edges, .. } => {
                if mu == T::zero() {
                    3
                } else {
                    usize::from(edges) + 2
                }
            }
            ContactModel::SoftPatch { mu, edges, radius } => {
                if mu == T::zero() {
                    1
                } else if radius == T::zero() {
                    usize::from(edges)
                } else {
                    usize::from(edges) + 2
                }
            }
        }
    }

    /// Checks the parameters: `mu`, `torsion` finite and ≥ 0, `edges` in
    /// 3..=16 (3-D only: a planar cone always has two edges).
    pub fn validate(&self, spatial: bool) -> Result<(), crate::Error> {
        let ok_mu = |mu: T| mu.finite() && mu >= T::zero();
        match *self {
            ContactModel::Frictionless => Ok(()),
            ContactModel::Coulomb { mu, edges } => {
                if !ok_mu(mu) {
                    return Err(crate::Error::Parameter("mu must be finite and >= 0"));
                }
                if spatial && !(3..=MAX_EDGES).contains(&edges) {
                    return Err(crate::Error::Parameter("edges must lie in 3..=16"));
                }
                Ok(())
            }
            ContactModel::SoftFinger { mu, edges, torsion } => {
                if !ok_mu(mu) {
                    return Err(crate::Error::Parameter("mu must be finite and >= 0"));
                }
                if !(torsion.finite() && torsion >= T::zero()) {
                    return Err(crate::Error::Parameter("torsion must be finite and >= 0"));
                }
                if !(3..=MAX_EDGES).contains(&edges) {
                    return Err(crate::Error::Parameter("edges must lie in 3..=16"));
                }
                Ok(())
            }
            ContactModel::SoftPatch { mu, edges, radius } => {
                if !ok_mu(mu) {
                    return Err(crate::Error::Parameter("mu must be finite and >= 0"));
                }
                if !(radius.finite() && radius >= T::zero()) {
                    return Err(crate::Error::Parameter("radius must be finite and >= 0"));
                }
                if !(3..=MAX_EDGES).contains(&edges) {
                    return Err(crate::Error::Parameter("edges must lie in 3..=16"));
                }
                Ok(())
            }
        }
    }

    /// `true` for the models that exist only for 3-D contacts.
    pub fn is_spatial_only(&self) -> bool {
        matches!(
            self,
            ContactModel::SoftFinger { .. } | ContactModel::SoftPatch { .. }
        )
    }
}

impl<T: Real> ConePhase<T> {
    /// Checks that an axis is finite and not zero.
    pub fn validate(&self) -> Result<(), crate::Error> {
        match self {
            ConePhase::Basis => Ok(()),
            ConePhase::Axis(a) => {
                let len2 = a.iter().fold(T::zero(), |s, x| s + *x * *x);
                if a.iter().all(|x| x.finite()) && len2 > T::zero() && len2.finite() {
                    Ok(())
                } else {
                    Err(crate::Error::Parameter(
                        "cone axis must be finite and non-zero",
                    ))
                }
            }
        }
    }

    /// The tangent basis (t1, t2) at unit normal `n`, t1 × t2 = n, with t1
    /// where this phase puts the first edge.
    pub(crate) fn basis(&self, n: [T; 3]) -> ([T; 3], [T; 3]) {
        if let ConePhase::Axis(a) = *self {
            let an = a[0] * n[0] + a[1] * n[1] + a[2] * n[2];
            let t = [a[0] - an * n[0], a[1] - an * n[1], a[2] - an * n[2]];
            let len = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).root();
            let size = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).root();
            if len > T::c(64.0) * T::eps() * size {
                let t1 = [t[0] / len, t[1] / len, t[2] / len];
                return (t1, cross(n, t1));
            }
        }
        tangent_basis(n)
    }
}

/// Largest number of edges of a linearized friction cone.
pub const MAX_EDGES: u8 = 16;

/// cos and sin of 2π/k for k = 0..=16 (entries 0..2 unused), so that building
/// a cone costs no trigonometry (the Cortex-M4F has no hardware for it).
const ROOTS: [(f64, f64); 17] = {
    let mut t = [(1.0, 0.0); 17];
    // Values of cos(2π/k), sin(2π/k), written out (const fn cannot call cos).
    t[3] = (-0.5, 0.8660254037844386);
    t[4] = (0.0, 1.0);
    t[5] = (0.30901699437494745, 0.9510565162951535);
    t[6] = (0.5, 0.8660254037844386);
    t[7] = (0.6234898018587336, 0.7818314824680298);
    t[8] = (
        core::f64::consts::FRAC_1_SQRT_2,
        core::f64::consts::FRAC_1_SQRT_2,
    );
    t[9] = (0.766044443118978, 0.6427876096865393);
    t[10] = (0.8090169943749475, 0.5877852522924731);
    t[11] = (0.8412535328311812, 0.5406408174555976);
    t[12] = (0.8660254037844386, 0.5);
    t[13] = (0.8854560256532099, 0.4647231720437685);
    t[14] = (0.9009688679024191, 0.4338837391175581);
    t[15] = (0.9135454576426009, 0.40673664307580015);
    t[16] = (0.9238795325112867, 0.3826834323650898);
    t
};

/// [`ROOTS`] rounded to f32 at compile time.
// Evaluated by the compiler: an index out of range would be a compile
// error, never a panic at run time.
#[allow(clippy::indexing_slicing)]
const ROOTS_F32: [(f32, f32); 17] = {
    let mut t = [(1.0f32, 0.0f32); 17];
    let mut k = 0;
    while k < 17 {
        t[k] = (ROOTS[k].0 as f32, ROOTS[k].1 as f32);
        k += 1;
    }
    t
};

/// The `j`-th of `k` unit directions in the tangent plane: (cos 2πj/k, sin 2πj/k),
/// by repeated rotation in T (no trigonometry). In f32 the rotation and its
/// constants are f32 (the Cortex-M4F has no double-precision hardware: an
/// f64 step is a software call).
pub(crate) fn tangent_angle<T: Real>(k: u8, j: u8) -> (T, T) {
    let k = usize::from(k);
    // a constant branch, as in [`crate::real::Tol`]
    let (c, s) = if T::eps().to_f64() < 1e-10 {
        let (c, s) = ROOTS.get(k).copied().unwrap_or((1.0, 0.0));
        (T::c(c), T::c(s))
    } else {
        let (c, s) = ROOTS_F32.get(k).copied().unwrap_or((1.0, 0.0));
        (T::c(f64::from(c)), T::c(f64::from(s)))
    };
    let (mut x, mut y) = (T::one(), T::zero());
    for _ in 0..j {
        let nx = x * c - y * s;
        y = x * s + y * c;
        x = nx;
    }
    (x, y)
}

/// An orthonormal tangent basis (t1, t2) of a unit normal `n`, with t1 × t2 = n.
/// Deterministic: t1 is perpendicular to the coordinate axis along which `n`
/// is smallest.
pub fn tangent_basis<T: Real>(n: [T; 3]) -> ([T; 3], [T; 3]) {
    let [x, y, z] = n;
    let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
    // a = axis of the smallest component; t1 = normalize(a × n)
    let a = if ax <= ay && ax <= az {
        [T::one(), T::zero(), T::zero()]
    } else if ay <= az {
        [T::zero(), T::one(), T::zero()]
    } else {
        [T::zero(), T::zero(), T::one()]
    };
    let t = cross(a, n);
    let len = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).root();
    let t1 = [t[0] / len, t[1] / len, t[2] / len];
    let t2 = cross(n, t1);
    (t1, t2)
}

/// The 3-D cross product.
#[inline]
pub(crate) fn cross<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
