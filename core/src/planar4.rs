//! The O(1) form-closure test for four frictionless planar contacts
//! (Cornellà & Suárez; ALGORITHMS.md §7.1–7.2), and the region check a
//! controller runs on four sensed contact parameters.
//!
//! ## The test
//! With `f_ν` the inward unit normals (the force directions on the part) and
//! `τ_ν = (p_ν − c) × f_ν` their torques about any reference `c`:
//!
//! * β coefficients, eqs. (1)–(2): `f_ρ = β_{ρ,hk} f_h + β_{ρ,kh} f_k`, i.e.
//!   `β_{ρ,hk} = sin(θ_ρ − θ_k) / sin(θ_h − θ_k)`,
//!   `β_{ρ,kh} = sin(θ_h − θ_ρ) / sin(θ_h − θ_k)`, computed here as ratios of
//!   cross products (no trigonometry).
//! * Γ functions, eq. (4): `Γ_ρ = β_{ρ,hk} τ_h + β_{ρ,kh} τ_k − τ_ρ`, the
//!   torque (with a minus sign) of the force-balanced combination
//!   `f_ρ − β_{ρ,hk} f_h − β_{ρ,kh} f_k`; independent of `c`.
//! * Labelling: `h, k` (the "Limited" pair) with `0 < θ_k − θ_h < π` and both
//!   other forces `i, j` (the "Infinite" pair) in the opposite cone
//!   `θ_h + π ≤ θ_ρ ≤ θ_k + π` (Lemma 1, eqs. (5)–(6)), i.e. all four β ≤ 0.
//! * Verdict, eq. (3): form closure ⟺ the forces positively span the plane and
//!   `Γ_i Γ_j < 0`.
//!
//! Proof of the equivalence (why this agrees with the LP of
//! [`crate::closure()`]): ker F of the 2 × 4 force matrix is spanned by the two
//! balanced combinations above; a kernel vector of the 3 × 4 wrench matrix is
//! `a·c_i + b·c_j` with zero torque `aΓ_i + bΓ_j = 0`; it is strictly positive
//! iff `a, b > 0` (so `Γ_iΓ_j < 0`) and its h and k coefficients
//! `−aβ_{i,hk} − bβ_{j,hk}`, `−aβ_{i,kh} − bβ_{j,kh}` are positive, which the
//! labelling guarantees for spanning forces. `Γ_ρ ≠ 0` also gives rank 3.
//!
//! ## Margin and tolerance band
//! The margin is `min(|Γ_i|, |Γ_j|)` (a length: how far either torque may move
//! before the verdict flips), positive when form closed, negated otherwise.
//! The verdict is exact in the computed numbers (strict signs). The LP calls a
//! grasp closed only when its margin t* exceeds about `3.7e-10` (f64), so the
//! two tests may disagree only inside the **tolerance band**
//! [`Planar4::marginal`]: `|margin| ≤ tol · ℓ` (ℓ the contacts' spread about
//! their centroid, at least 1) or a spanning slack `≤ tol`. The tests check
//! agreement outside the band with `tol = 1e-7` (f64) and `tol = 2e-3` (f32).
//!
//! Everything is on the stack, O(1), with no panics.

use crate::contact::Contact2;
use crate::{Error, Real};

/// Which contact plays which role in the test (indices into the input, 0..4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Labels {
    /// First of the Limited pair.
    pub h: usize,
    /// Second of the Limited pair, `0 < θ_k − θ_h < π`.
    pub k: usize,
    /// First of the Infinite pair (in the cone opposite h, k).
    pub i: usize,
    /// Second of the Infinite pair.
    pub j: usize,
}

/// The result of [`planar4`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planar4<T> {
    /// Form closure (eq. (3) with spanning forces).
    pub form_closed: bool,
    /// The four forces positively span the plane (0 ∈ int conv{f_ν}).
    pub spanning: bool,
    /// The labelling used (meaningful when `spanning`).
    pub labels: Labels,
    /// β_{ρ,hk}, β_{ρ,kh} for ρ = i (row 0) and ρ = j (row 1).
    pub beta: [[T; 2]; 2],
    /// Γ_i and Γ_j (a length, with unit normals).
    pub gamma: [T; 2],
    /// `min(|Γ_i|, |Γ_j|)`, positive iff form closed; 0 when not spanning.
    pub margin: T,
    /// The smaller h/k coefficient of `c_i + c_j` (`−β_{i,hk} − β_{j,hk}` and
    /// `−β_{i,kh} − β_{j,kh}`): positive iff the forces span; ≤ 0 otherwise.
    pub span_slack: T,
    /// Spread of the contact points about their centroid (≥ 1), the length the
    /// tolerance band of [`Planar4::marginal`] is relative to.
    pub scale: T,
}

impl<T: Real> Planar4<T> {
    /// `true` inside the documented tolerance band, where the verdict may
    /// differ from the LP's: `|margin| ≤ tol · scale` or `|span_slack| ≤ tol`.
    pub fn marginal(&self, tol: T) -> bool {
        self.span_slack.abs() <= tol || (self.spanning && self.margin.abs() <= tol * self.scale)
    }
}

#[inline]
fn cross<T: Real>(a: [T; 2], b: [T; 2]) -> T {
    a[0] * b[1] - a[1] * b[0]
}

#[inline]
fn at<X: Copy>(a: &[X; 4], i: usize) -> X {
    match i {
        0 => a[0],
        1 => a[1],
        2 => a[2],
        _ => a[3],
    }
}

/// The six unordered pairs {h, k} and their complements {i, j}.
const SPLITS: [(usize, usize, usize, usize); 6] = [
    (0, 1, 2, 3),
    (0, 2, 1, 3),
    (0, 3, 1, 2),
    (1, 2, 0, 3),
    (1, 3, 0, 2),
    (2, 3, 0, 1),
];

/// The test on four contacts (points and inward unit normals, |n| within 1e-3 of 1).
pub fn planar4<T: Real>(contacts: &[Contact2<T>; 4]) -> Result<Planar4<T>, Error> {
    let mut f = [[T::zero(); 2]; 4];
    let mut p = [[T::zero(); 2]; 4];
    for (idx, ((c, fo), po)) in contacts
        .iter()
        .zip(f.iter_mut())
        .zip(p.iter_mut())
        .enumerate()
    {
        if !(c.p.iter().chain(c.n.iter()).all(|x| x.finite())) {
            return Err(Error::NonFinite { index: idx });
        }
        let norm2 = c.n[0] * c.n[0] + c.n[1] * c.n[1];
        if norm2 == T::zero() {
            return Err(Error::ZeroNormal { index: idx });
        }
        // |n| within 1e-3 of 1, on |n|² (no square root: on a Cortex-M4F
        // libm's sqrtf is software, ~75 instructions)
        if !(norm2 >= T::c(0.999 * 0.999) && norm2 <= T::c(1.001 * 1.001)) {
            return Err(Error::NonUnitNormal { index: idx });
        }
        *fo = c.n;
        *po = c.p;
    }
    // Torques about the centroid: the smallest numbers, the least cancellation.
    let quarter = T::c(0.25);
    let cx = (p[0][0] + p[1][0] + p[2][0] + p[3][0]) * quarter;
    let cy = (p[0][1] + p[1][1] + p[2][1] + p[3][1]) * quarter;
    let mut tau = [T::zero(); 4];
    // the largest |r|², then one square root (sqrt is monotone: the same number)
    let mut spread2 = T::one();
    for ((t, pp), ff) in tau.iter_mut().zip(p.iter()).zip(f.iter()) {
        let r = [pp[0] - cx, pp[1] - cy];
        *t = cross(r, *ff);
        let r2 = r[0] * r[0] + r[1] * r[1];
        if r2 > spread2 {
            spread2 = r2;
        }
    }
    let mut out = planar4_forces(f, tau)?;
    out.scale = spread2.root();
    Ok(out)
}

/// The test on angles θ_ν of the inward normals and torques τ_ν (about any
/// one reference point), as the paper states it.
pub fn planar4_angles<T: Real>(theta: [T; 4], tau: [T; 4]) -> Result<Planar4<T>, Error> {
    let mut f = [[T::zero(); 2]; 4];
    for (idx, (fo, t)) in f.iter_mut().zip(theta.iter()).enumerate() {
        if !t.finite() {
            return Err(Error::NonFinite { index: idx });
        }
        *fo = [t.cos(), t.sin()];
    }
    planar4_forces(f, tau)
}

/// The test on force directions `f_ν` (any positive lengths: the verdict is
/// invariant under positive scaling of each contact's force; Γ and the margin
/// are lengths only for unit forces) and torques `τ_ν = (p_ν − c) × f_ν`.
pub fn planar4_forces<T: Real>(f: [[T; 2]; 4], tau: [T; 4]) -> Result<Planar4<T>, Error> {
    for (idx, (ff, t)) in f.iter().zip(tau.iter()).enumerate() {
        if !(ff[0].finite() && ff[1].finite() && t.finite()) {
            return Err(Error::NonFinite { index: idx });
        }
    }
    // Choose the labelling: D = f_h × f_k > 0 and all four β ≤ 0, the one with
    // the largest min(−β) (robust where two labellings are valid: a tie
    // happens only when two forces are antiparallel).
    let tie = T::eps() * T::c(64.0);
    let mut best: Option<(T, Labels, [[T; 2]; 2])> = None;
    for &(a, b, i, j) in SPLITS.iter() {
        let (fa, fb) = (at(&f, a), at(&f, b));
        let d0 = cross(fa, fb);
        let (h, k, d) = if d0 >= T::zero() {
            (a, b, d0)
        } else {
            (b, a, -d0)
        };
        if !(d > T::zero()) {
            continue;
        }
        let (fh, fk) = (at(&f, h), at(&f, k));
        let beta_of = |r: usize| {
            let fr = at(&f, r);
            [cross(fr, fk) / d, cross(fh, fr) / d]
        };
        let beta = [beta_of(i), beta_of(j)];
        let score = (-beta[0][0])
            .min_num(-beta[0][1])
            .min_num(-beta[1][0])
            .min_num(-beta[1][1]);
        if !score.finite() {
            continue;
        }
        if best.is_none_or(|(s, _, _)| score > s) {
            best = Some((score, Labels { h, k, i, j }, beta));
        }
    }
    let Some((_, labels, beta)) = best.filter(|(s, _, _)| *s >= -tie) else {
        // Some β is positive for every labelling (or every pair is parallel):
        // the forces lie in a closed half-plane.
        return Ok(Planar4 {
            form_closed: false,
            spanning: false,
            labels: Labels {
                h: 0,
                k: 1,
                i: 2,
                j: 3,
            },
            beta: [[T::zero(); 2]; 2],
            gamma: [T::zero(); 2],
            margin: T::zero(),
            span_slack: best.map_or(-T::one(), |(s, _, _)| s.min_num(T::zero())),
            scale: T::one(),
        });
    };
    let span_slack = (-(beta[0][0] + beta[1][0])).min_num(-(beta[0][1] + beta[1][1]));
    let spanning = span_slack > T::zero();
    let (th, tk) = (at(&tau, labels.h), at(&tau, labels.k));
    let gamma_of = |row: [T; 2], tr: T| row[0] * th + row[1] * tk - tr;
    let gi = gamma_of(beta[0], at(&tau, labels.i));
    let gj = gamma_of(beta[1], at(&tau, labels.j));
    let m = gi.abs().min_num(gj.abs());
    let form_closed = spanning && gi * gj < T::zero();
    Ok(Planar4 {
        form_closed,
        spanning,
        labels,
        beta,
        gamma: [gi, gj],
        margin: if !spanning {
            T::zero()
        } else if form_closed {
            m
        } else {
            -m
        },
        span_slack,
        scale: T::one(),
    })
}

/// One contact's region: an interval `[lo, hi]` of its parameter (an arc of a
/// closed curve when `period` is `Some(2π)`, a stretch of an edge when `None`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval<T> {
    /// Lower end.
    pub lo: T,
    /// Upper end (≥ lo).
    pub hi: T,
}

/// Four independent regions: any four contacts, one in each, form closure.
/// [`Regions4::contains`] is the O(1) check a controller runs on the sensed
/// contact parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Regions4<T> {
    /// The regions of contacts h, k, i, j (in any fixed order the caller chose).
    pub regions: [Interval<T>; 4],
    /// Period of the parameters (2π for closed curves), or `None` (edges).
    pub period: Option<T>,
}

impl<T: Real> Regions4<T> {
    /// Validates the intervals (finite, lo ≤ hi, width below the period).
    pub fn new(regions: [Interval<T>; 4], period: Option<T>) -> Result<Self, Error> {
        if let Some(per) = period {
            if !(per.finite() && per > T::zero()) {
                return Err(Error::Parameter("period must be finite and > 0"));
            }
        }
        for (idx, r) in regions.iter().enumerate() {
            if !(r.lo.finite() && r.hi.finite()) {
                return Err(Error::NonFinite { index: idx });
            }
            if !(r.lo <= r.hi) || period.is_some_and(|per| r.hi - r.lo >= per) {
                return Err(Error::Parameter(
                    "region bounds: need lo <= hi < lo + period",
                ));
            }
        }
        Ok(Regions4 { regions, period })
    }

    /// `true` when parameter `u` lies in region `r` (0..4; false for r ≥ 4 or NaN).
    pub fn contains_one(&self, r: usize, u: T) -> bool {
        let Some(iv) = self.regions.get(r) else {
            return false;
        };
        if !u.finite() {
            return false;
        }
        match self.period {
            None => iv.lo <= u && u <= iv.hi,
            Some(per) => {
                let d = u - iv.lo;
                let d = d - per * (d / per).floor();
                d <= iv.hi - iv.lo
            }
        }
    }

    /// `true` when each sensed parameter lies in its region.
    pub fn contains(&self, u: [T; 4]) -> bool {
        u.iter().enumerate().all(|(r, x)| self.contains_one(r, *x))
    }
}
