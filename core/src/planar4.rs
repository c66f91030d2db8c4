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

/// The higher-scoring of two labellings, the first on a tie (as a scan in
/// split order keeps the first best). A score of −∞ marks no labelling.
#[inline(always)]
fn better<T: Real>(a: (T, u8), b: (T, u8)) -> (T, u8) {
    if b.0 > a.0 { b } else { a }
}

/// The six cross products `f_u × f_v` of four force directions: each
/// split's β numerators and D are among them (up to sign, which is exact),
/// so the six labellings are scored without recomputing any.
struct Crosses<T> {
    /// `f_0×f_1, f_0×f_2, f_0×f_3, f_1×f_2, f_1×f_3, f_2×f_3`.
    c: [T; 6],
}

impl<T: Real> Crosses<T> {
    /// The products, or an error when one overflows (forces of finite but
    /// huge length: the test is invariant under scaling them down).
    #[inline(always)]
    fn of(f: &[[T; 2]; 4]) -> Result<Self, Error> {
        let c = [
            cross(f[0], f[1]),
            cross(f[0], f[2]),
            cross(f[0], f[3]),
            cross(f[1], f[2]),
            cross(f[1], f[3]),
            cross(f[2], f[3]),
        ];
        if c.iter().all(|x| x.finite()) {
            Ok(Crosses { c })
        } else {
            Err(Error::Parameter(
                "force directions so long that their cross products overflow",
            ))
        }
    }

    /// The split {h, k} = {A, B}, {i, j} = {I, J}, number `id` of six: its
    /// score min(−β) and code `2·id` (h = A, k = B) or `2·id + 1` (h and k
    /// swapped so that D = f_h × f_k > 0); a score of −∞ when D is 0 or
    /// the score is not finite. Small codes, not [`Labels`], travel through
    /// the comparisons: on the Cortex-M4F moving four `usize`s per split
    /// cost more than scoring it.
    #[inline(always)]
    fn split<const A: usize, const B: usize, const I: usize, const J: usize>(
        &self,
        id: u8,
    ) -> (T, u8) {
        let none = (T::c(f64::NEG_INFINITY), 0);
        let d0 = self.get(A, B);
        let (h, k, d, code) = if d0 >= T::zero() {
            (A, B, d0, 2 * id)
        } else {
            (B, A, -d0, 2 * id + 1)
        };
        if !(d > T::zero()) {
            return none;
        }
        // min(−β) = min(−numerator) / D: dividing by D > 0 is monotone in
        // rounding too, so this is the four quotients' minimum, bit for bit,
        // for one division instead of four. The products are finite
        // ([`Crosses::of`] checked), so a plain comparison is `min_num`.
        let min = |a: T, b: T| if a < b { a } else { b };
        let score = min(
            min(-self.get(I, k), -self.get(h, I)),
            min(-self.get(J, k), -self.get(h, J)),
        ) / d;
        if score.finite() { (score, code) } else { none }
    }

    /// `f_u × f_v` (0 for u = v or an index past 3); inlined with constant
    /// indices, a read of a fixed slot.
    #[inline(always)]
    fn get(&self, u: usize, v: usize) -> T {
        let (lo, hi, sign) = if u < v {
            (u, v, T::one())
        } else {
            (v, u, -T::one())
        };
        let slot = match (lo, hi) {
            (0, 1) => 0,
            (0, 2) => 1,
            (0, 3) => 2,
            (1, 2) => 3,
            (1, 3) => 4,
            (2, 3) => 5,
            _ => return T::zero(),
        };
        sign * self.c.get(slot).copied().unwrap_or(T::zero())
    }

    /// The labelling of a split's code (see [`Crosses::split`]) and its β,
    /// each arm with constant indices (a runtime labelling would pick the
    /// products by index: more instructions on the Cortex-M4F than the
    /// arms' flash).
    #[inline(always)]
    fn labelled(&self, code: u8) -> (Labels, [[T; 2]; 2]) {
        match code {
            0 => self.beta::<0, 1, 2, 3>(),
            1 => self.beta::<1, 0, 2, 3>(),
            2 => self.beta::<0, 2, 1, 3>(),
            3 => self.beta::<2, 0, 1, 3>(),
            4 => self.beta::<0, 3, 1, 2>(),
            5 => self.beta::<3, 0, 1, 2>(),
            6 => self.beta::<1, 2, 0, 3>(),
            7 => self.beta::<2, 1, 0, 3>(),
            8 => self.beta::<1, 3, 0, 2>(),
            9 => self.beta::<3, 1, 0, 2>(),
            10 => self.beta::<2, 3, 0, 1>(),
            _ => self.beta::<3, 2, 0, 1>(),
        }
    }

    /// β_{ρ,hk} = (f_ρ × f_k) / D and β_{ρ,kh} = (f_h × f_ρ) / D, D = f_h × f_k,
    /// for ρ = i (row 0) and ρ = j (row 1).
    #[inline(always)]
    fn beta<const H: usize, const K: usize, const I: usize, const J: usize>(
        &self,
    ) -> (Labels, [[T; 2]; 2]) {
        let d = self.get(H, K);
        let row = |r: usize| [self.get(r, K) / d, self.get(H, r) / d];
        let l = Labels {
            h: H,
            k: K,
            i: I,
            j: J,
        };
        (l, [row(I), row(J)])
    }
}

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
    for (idx, ((t, pp), ff)) in tau.iter_mut().zip(p.iter()).zip(f.iter()).enumerate() {
        let r = [pp[0] - cx, pp[1] - cy];
        *t = cross(r, *ff);
        if !t.finite() {
            return Err(Error::NonFinite { index: idx });
        }
        let r2 = r[0] * r[0] + r[1] * r[1];
        if r2 > spread2 {
            spread2 = r2;
        }
    }
    let mut out = test(f, tau)?;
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
/// Non-finite input is [`Error::NonFinite`]; forces so long that a cross
/// product `f_u × f_v` overflows are [`Error::Parameter`] (scale them down).
pub fn planar4_forces<T: Real>(f: [[T; 2]; 4], tau: [T; 4]) -> Result<Planar4<T>, Error> {
    for (idx, (ff, t)) in f.iter().zip(tau.iter()).enumerate() {
        if !(ff[0].finite() && ff[1].finite() && t.finite()) {
            return Err(Error::NonFinite { index: idx });
        }
    }
    test(f, tau)
}

/// [`planar4_forces`] on inputs already known finite ([`planar4`] checks
/// its contacts and torques itself). Inlined, so that [`planar4`] builds
/// the report in place: returned through a second call it was copied
/// twice (75 instructions on the Cortex-M4F).
#[inline(always)]
fn test<T: Real>(f: [[T; 2]; 4], tau: [T; 4]) -> Result<Planar4<T>, Error> {
    // Choose the labelling: D = f_h × f_k > 0 and all four β ≤ 0, the one with
    // the largest min(−β) (robust where two labellings are valid: a tie
    // happens only when two forces are antiparallel).
    let tie = T::eps() * T::c(64.0);
    let x = Crosses::of(&f)?;
    // The six splits, each with constant indices: the cross products are
    // then read from fixed slots (a loop over the splits would pick them
    // by runtime index, half the test's instructions on the Cortex-M4F).
    let mut best = x.split::<0, 1, 2, 3>(0);
    best = better(best, x.split::<0, 2, 1, 3>(1));
    best = better(best, x.split::<0, 3, 1, 2>(2));
    best = better(best, x.split::<1, 2, 0, 3>(3));
    best = better(best, x.split::<1, 3, 0, 2>(4));
    best = better(best, x.split::<2, 3, 0, 1>(5));
    let best = (best.0 > T::c(f64::NEG_INFINITY)).then_some(best);
    let best = best.map(|(s, code)| {
        let (l, beta) = x.labelled(code);
        (s, l, beta)
    });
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
