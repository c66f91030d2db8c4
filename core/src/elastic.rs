//! Elastic grasps and fixtures: system stiffness, effective forces, preload,
//! tolerable motions and allowable loads (Xiong, Ding & Wang 2002, §4–5,
//! eqs 18–39; ALGORITHMS.md §2.6–2.9 with its errata).
//!
//! ## Model
//! Each wrench `g_i` (column i of G, n × m) is a frictionless contact backed
//! by a linear spring of stiffness `k_i > 0` (one stiffness per wrench; with a
//! linearized friction cone each edge is its own spring). K = diag(k_i).
//! The grasp must be relatively form closed ([`crate::closure()`]), so that a
//! non-negative preload in equilibrium exists.
//!
//! ## Sign convention (fixel's inward normals)
//! * `g_i` is the wrench contact i applies **on the part** per unit force
//!   (normals point into the part), its force is `λ_i ≥ 0`.
//! * An **external load** `w` is the wrench everything else (gravity, a
//!   cutting tool) applies on the part. Equilibrium is `G λ + w = 0`, i.e.
//!
//!   > **G λ = −w.**
//!
//! * The part's small motion is a twist `d` in dual coordinates (`w·d` is
//!   power; for contacts built in a [`crate::Frame`] with torque scale L,
//!   `d = (v, ω·L)`, for raw wrenches `d` is the dual vector itself).
//!   `g_i·d > 0` moves the part away from contact i, so contact i is
//!   **compressed** by `ε_i = −g_i·d` and pushes with `λ_i = λ0_i + k_i ε_i`.
//!
//! Virtual work then gives `Ks d = w` with the system stiffness
//! `Ks = G K Gᵀ` (23): the part moves along the load (`w·d = wᵀKs⁻¹w > 0`).
//! Hence
//!
//! * motion (24): `d = Ks⁻¹ w`;
//! * effective forces (25): `λs = −K Gᵀ Ks⁻¹ w = A w`, with
//!   **`A = −K Gᵀ Ks⁻¹`**, the minimum-energy solution of `G λs = −w`;
//! * energy (26): `½ wᵀKs⁻¹w = ½ εᵀKε = ½ λsᵀK⁻¹λs = ½ dᵀKs d`.
//!
//! Xiong et al. use outer normals, `P_i = −g_i`, and write `Gλ = w`, `Gᵀd = ε`:
//! with their G equal to −(ours) these are the same equations. So `Ks` is the
//! paper's, `A` here is the paper's `K Gᵀ Ks⁻¹`, and the paper's
//! `ε0 + Gᵀd` reads `ε0 − Gᵀd` here.
//!
//! ## Preload and the tolerable sets
//! A preload `λ0 ≥ 0` with `G λ0 = 0` (28) compresses the springs by
//! `ε0 = K⁻¹λ0` (29; the paper's §5.3 step (4) misprints `Ks⁻¹λ0`). With force
//! limits `λ̄` (deformation limits `ε̄ = K⁻¹λ̄`), an accuracy weight E
//! (n × n, on twists) and bound `ε_e`, [`Envelope`] tests
//!
//! * twists: D0 = {ε0 − Gᵀd ≥ 0} (32, no contact lifts off),
//!   D1 = {ε0 − Gᵀd ≤ ε̄} (strength), De = {dᵀEd ≤ ε_e²} (34, accuracy),
//!   D = D0 ∩ D1 ∩ De (35);
//! * loads: F0 = {λ0 + A w ≥ 0} (37), F1 = {λ0 + A w ≤ λ̄} (38),
//!   Fe = {wᵀKs⁻ᵀ E Ks⁻¹ w ≤ ε_e²} (the dimensionally consistent form of
//!   (39): Fe = Ks De), F = F0 ∩ F1 ∩ Fe; F = Ks D (Prop. 8).
//!
//! The sets are closed and the inequalities are evaluated in floating point
//! without a tolerance.
//!
//! ## Rank-deficient grasps (relative form closure)
//! When rank G = r < n the contacts restrain the part only in L = span G.
//! Everything is computed in the r orthonormal coordinates of L that
//! [`crate::linalg::span`] gives (the same projection as [`crate::closure()`]),
//! so `Ks` is r × r and invertible, and results are reported in the original
//! n coordinates: the stiffness is `G K Gᵀ` (rank r), the compliance its
//! Moore–Penrose pseudo-inverse, motions lie in span G (the free motions in
//! ker Gᵀ are not determined by the contacts and are reported as 0), and a
//! load with a component outside span G (relative residual above
//! eps^(2/3)·10) is [`Error::OutsideSpan`]: no contact force balances it.
//! Twists given to [`Elastic::deformation`] or [`Envelope::motion_membership`]
//! may have components in ker Gᵀ: they deform no contact (but count in De).

use crate::closure::{closure_of_qr, projected};
use crate::linalg::{MAX_SQ, Qr, Span, dot, invert};
use crate::lp::{Columns, MAX_ROWS, Outcome, minimize};
use crate::real::Tol;
use crate::wrench::{MAX_DIM, Wrenches};
use crate::{Error, Real};

/// A square matrix of wrench (or twist) space, row-major; only the leading
/// n × n (or r × r) block is used.
pub type Mat6<T> = [[T; MAX_DIM]; MAX_DIM];

/// An elastic grasp (G, K): stiffness, compliance and the response matrix A,
/// stored on the stack (about `14·W + 110` scalars).
#[derive(Clone, Debug)]
pub struct Elastic<T, const W: usize> {
    dim: usize,
    len: usize,
    basis: Span<T>,
    /// Columns of G in the r coordinates of span G.
    gr: [[T; MAX_DIM]; W],
    k: [T; W],
    /// Ks in span coordinates (r × r).
    ks: Mat6<T>,
    /// Ks⁻¹ in span coordinates (r × r), symmetric.
    compliance: Mat6<T>,
    /// Row i of A = −K Gᵀ Ks⁻¹ in span coordinates (r entries).
    response: [[T; MAX_DIM]; W],
    /// Largest wrench norm, for tolerances.
    scale: T,
    /// The closure margin's forces λ° (Σλ° = 1), seeds of the preload LP.
    margin_forces: [T; W],
}

/// Terms of [`Envelope::capacity`] within this many units of rounding
/// (`T::eps()`) of the least one are tied: the limit named is the first.
pub const TIE: f64 = 256.0;

/// Why a load stops being allowed along a direction (see [`Envelope::capacity`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// The force of wrench `index` drops to 0: the contact lifts off (F0).
    LiftOff {
        /// Index of the wrench.
        index: usize,
    },
    /// The force of wrench `index` reaches its limit λ̄ (F1).
    ForceLimit {
        /// Index of the wrench.
        index: usize,
    },
    /// The motion leaves the accuracy ellipsoid De (Fe).
    Accuracy,
}

/// Load capacity along a direction `u`: the loads `t·u` are allowed
/// (inside F) exactly for `0 ≤ t ≤ scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Capacity<T> {
    /// No limit is ever reached: every `t·u`, t ≥ 0, is allowed (explicitly
    /// infinite capacity, never a large number). For a relatively form-closed
    /// grasp this cannot happen in exact arithmetic: no d ≠ 0 in span G has
    /// Gᵀd ≤ 0, so along every load direction some contact unloads and its
    /// lift-off bounds t even with infinite force limits. The variant keeps
    /// the type total: it is returned only if every term is infinite in
    /// floating point (e.g. Au underflows to 0).
    Unbounded,
    /// The largest allowed multiple of `u` and the first limit it reaches
    /// (ties go to the lowest wrench index, contacts before accuracy).
    Limited {
        /// t*(u) ≥ 0, in multiples of `u` (normalize `u` for force units).
        scale: T,
        /// What is reached at `scale`.
        limit: Limit,
    },
}

/// Which of the tolerable sets a twist (D0, D1, De) or load (F0, F1, Fe) lies in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Membership {
    /// D0 / F0: every contact force stays ≥ 0 (no contact lifts off).
    pub loaded: bool,
    /// D1 / F1: every contact force stays ≤ its limit λ̄ (deformation ≤ ε̄).
    pub within_limits: bool,
    /// De / Fe: the motion stays in the accuracy ellipsoid (`true` when no
    /// accuracy bound was given).
    pub accurate: bool,
}

impl Membership {
    /// In D (or F): all three conditions hold.
    pub fn all(&self) -> bool {
        self.loaded && self.within_limits && self.accurate
    }
}

/// The positioning-accuracy requirement De = {dᵀEd ≤ bound²} (34).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accuracy<T> {
    /// The weight E on twists (n × n leading block, symmetric positive
    /// semi-definite; symmetry and a non-negative diagonal are checked).
    pub weight: Mat6<T>,
    /// ε_e ≥ 0.
    pub bound: T,
}

impl<T: Real, const W: usize> Elastic<T, W> {
    /// The elastic grasp of wrenches `g` with per-wrench stiffnesses `k`
    /// (`k.len() == g.len()`, each finite and > 0).
    ///
    /// Errors: [`Error::Empty`], [`Error::Length`], [`Error::NonFinite`] /
    /// [`Error::NonPositive`] (index of the bad stiffness), [`Error::NotClosed`]
    /// when G is not relatively form closed, [`Error::Singular`] when
    /// Ks = G K Gᵀ (in span coordinates) has a pivot below 1000·eps times its
    /// largest entry (e.g. stiffnesses spanning more than ~1/(1000 eps)),
    /// [`Error::Numerical`] on overflow.
    pub fn new(g: &Wrenches<T, W>, k: &[T]) -> Result<Self, Error> {
        let n = g.dim();
        let m = g.len();
        if m == 0 {
            return Err(Error::Empty);
        }
        if k.len() != m {
            return Err(Error::Length {
                expected: m,
                found: k.len(),
            });
        }
        let mut kk = [T::zero(); W];
        for (i, (dst, src)) in kk.iter_mut().zip(k.iter()).enumerate() {
            if !src.finite() {
                return Err(Error::NonFinite { index: i });
            }
            if !(*src > T::zero()) {
                return Err(Error::NonPositive { index: i });
            }
            *dst = *src;
        }
        let qr = Qr::<T, W>::new(g.columns(), n);
        let closed = closure_of_qr(g, &qr)?;
        let basis = qr.span();
        if !closed.is_relatively_closed() {
            return Err(Error::NotClosed);
        }
        let margin_forces = closed.forces.unwrap_or([T::zero(); W]);
        let r = basis.rank;
        let gr = projected(g, &basis);
        // Ks = Σ k_i g_i g_iᵀ in span coordinates.
        let mut ks = [[T::zero(); MAX_DIM]; MAX_DIM];
        for (col, ki) in gr.iter().zip(kk.iter()).take(m) {
            for (row, ca) in ks.iter_mut().zip(col.iter()).take(r) {
                let f = *ca * *ki;
                for (x, cb) in row.iter_mut().zip(col.iter()).take(r) {
                    *x += f * *cb;
                }
            }
        }
        if !ks.iter().flatten().all(|x| x.finite()) {
            return Err(Error::Numerical);
        }
        // Ks⁻¹ column by column (linalg::solve, partial pivoting).
        let mut sq = [[T::zero(); MAX_SQ]; MAX_SQ];
        for (dst, src) in sq.iter_mut().zip(ks.iter()).take(r) {
            for (d, s) in dst.iter_mut().zip(src.iter()).take(r) {
                *d = *s;
            }
        }
        let rel = T::eps() * T::c(1e3);
        let (sq_inv, _) = invert(r, sq, rel).ok_or(Error::Singular)?;
        let mut inv = [[T::zero(); MAX_DIM]; MAX_DIM];
        for (dst, src) in inv.iter_mut().zip(sq_inv.iter()).take(r) {
            for (d, x) in dst.iter_mut().zip(src.iter()).take(r) {
                *d = *x;
            }
        }
        let mut compliance = [[T::zero(); MAX_DIM]; MAX_DIM];
        let half = T::c(0.5);
        for a in 0..r {
            for b in 0..r {
                let x = half * (at(&inv, a, b) + at(&inv, b, a));
                if let Some(slot) = compliance.get_mut(a).and_then(|row| row.get_mut(b)) {
                    *slot = x;
                }
            }
            if !(at(&compliance, a, a) > T::zero()) {
                return Err(Error::Singular);
            }
        }
        if !compliance.iter().flatten().all(|x| x.finite()) {
            return Err(Error::Singular);
        }
        let mut response = [[T::zero(); MAX_DIM]; W];
        for ((out, col), ki) in response.iter_mut().zip(gr.iter()).zip(kk.iter()).take(m) {
            let c = mat_vec(r, &compliance, col);
            for (o, x) in out.iter_mut().zip(c.iter()).take(r) {
                *o = -*ki * *x;
            }
        }
        let scale = g
            .columns()
            .iter()
            .map(|c| dot(n, c, c).root())
            .fold(T::zero(), |a, x| a.max(x));
        Ok(Elastic {
            dim: n,
            len: m,
            basis,
            gr,
            k: kk,
            ks,
            compliance,
            response,
            scale,
            margin_forces,
        })
    }

    /// The grasp with one more contact: a supplementary support with wrench
    /// `p` (n entries, in span G) and stiffness `k` (§2.9 step 7), by the
    /// Sherman–Morrison rank-1 update of the compliance,
    ///
    /// (Ks + k p pᵀ)⁻¹ = Ks⁻¹ − k c cᵀ / (1 + k pᵀc),  c = Ks⁻¹ p,
    ///
    /// and of the response rows, A_i⁺ = A_i + k_i (k / (1 + k pᵀc)) (g_iᵀc) c
    /// (O(m r + r²), no refactorization: what a controller can run per
    /// what-if support). The result equals [`Elastic::new`] on the extended
    /// wrench matrix up to rounding. Adding a wrench in span G keeps the grasp
    /// relatively form closed (−p ∈ L = R\[G\]) and keeps its rank.
    ///
    /// Errors: [`Error::TooMany`] when the capacity W is full,
    /// [`Error::Length`] / [`Error::NonFinite`] for a bad `p`,
    /// [`Error::OutsideSpan`] when `p` leaves span G (the rank would change:
    /// build a new grasp), [`Error::NonFinite`] / [`Error::NonPositive`]
    /// (index m) for a bad `k`, [`Error::Singular`] if the update's
    /// denominator is not a finite positive number.
    pub fn with_support(&self, p: &[T], k: T) -> Result<Self, Error> {
        let m = self.len;
        if m >= W {
            return Err(Error::TooMany {
                given: m + 1,
                capacity: W,
            });
        }
        if !k.finite() {
            return Err(Error::NonFinite { index: m });
        }
        if !(k > T::zero()) {
            return Err(Error::NonPositive { index: m });
        }
        let pr = self.reduce(p)?;
        let r = self.rank();
        let c = mat_vec(r, &self.compliance, &pr);
        let denom = T::one() + k * dot(r, &pr, &c);
        if !(denom.finite() && denom > T::zero()) {
            return Err(Error::Singular);
        }
        let f = k / denom;
        let mut out = self.clone();
        for (a, ca) in c.iter().enumerate().take(r) {
            for (b, cb) in c.iter().enumerate().take(r) {
                if let Some(x) = out.compliance.get_mut(a).and_then(|row| row.get_mut(b)) {
                    *x -= f * *ca * *cb;
                }
                if let (Some(x), Some(pa), Some(pb)) = (
                    out.ks.get_mut(a).and_then(|row| row.get_mut(b)),
                    pr.get(a),
                    pr.get(b),
                ) {
                    *x += k * *pa * *pb;
                }
            }
        }
        for ((row, g), ki) in out
            .response
            .iter_mut()
            .zip(self.gr.iter())
            .zip(self.k.iter())
            .take(m)
        {
            let s = *ki * f * dot(r, g, &c);
            for (x, cj) in row.iter_mut().zip(c.iter()).take(r) {
                *x += s * *cj;
            }
        }
        let newc = mat_vec(r, &out.compliance, &pr);
        let slot = out.response.get_mut(m).ok_or(Error::Numerical)?;
        for (x, cj) in slot.iter_mut().zip(newc.iter()).take(r) {
            *x = -k * *cj;
        }
        *out.gr.get_mut(m).ok_or(Error::Numerical)? = pr;
        *out.k.get_mut(m).ok_or(Error::Numerical)? = k;
        *out.margin_forces.get_mut(m).ok_or(Error::Numerical)? = T::zero();
        let pn = self.basis.lift(self.dim, &pr);
        out.scale = self.scale.max(dot(self.dim, &pn, &pn).root());
        out.len = m + 1;
        if !out.compliance.iter().flatten().all(|x| x.finite()) {
            return Err(Error::Numerical);
        }
        Ok(out)
    }

    /// Wrench-space dimension n.
    pub fn dim(&self) -> usize {
        self.dim
    }
    /// Number of wrenches m.
    pub fn len(&self) -> usize {
        self.len
    }
    /// `true` when there are no wrenches (never, for a constructed grasp).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Rank r of G: the dimension in which the part is elastically restrained.
    pub fn rank(&self) -> usize {
        self.basis.rank
    }
    /// The stiffnesses k_i.
    pub fn stiffnesses(&self) -> &[T] {
        self.k.get(..self.len).unwrap_or(&[])
    }

    /// The system stiffness Ks = G K Gᵀ (23), n × n in the original
    /// coordinates (rank r).
    pub fn stiffness(&self) -> Mat6<T> {
        self.to_original(&self.ks)
    }

    /// The compliance Ks⁻¹ (n × n; for r < n the pseudo-inverse of Ks, which
    /// maps loads in span G to motions in span G).
    pub fn compliance(&self) -> Mat6<T> {
        self.to_original(&self.compliance)
    }

    /// Row `i` of the response matrix A = −K Gᵀ Ks⁻¹ (n entries, original
    /// coordinates): the force change of wrench i per unit load, `λs_i = A_i·w`.
    /// `None` when `i ≥ m`.
    pub fn response(&self, i: usize) -> Option<[T; MAX_DIM]> {
        if i >= self.len {
            return None;
        }
        self.response.get(i).map(|a| self.basis.lift(self.dim, a))
    }

    /// The motion d = Ks⁻¹ w (24) of the part under the external load `w`
    /// (n entries), in span G.
    pub fn motion(&self, w: &[T]) -> Result<[T; MAX_DIM], Error> {
        let wr = self.reduce(w)?;
        Ok(self
            .basis
            .lift(self.dim, &mat_vec(self.rank(), &self.compliance, &wr)))
    }

    /// The effective forces λs = A w = −K Gᵀ Ks⁻¹ w (25): the contact force
    /// changes that balance the load, `G λs = −w`, with the least spring
    /// energy ½ λsᵀK⁻¹λs among all solutions. Entries past m are 0.
    pub fn effective_forces(&self, w: &[T]) -> Result<[T; W], Error> {
        let wr = self.reduce(w)?;
        Ok(self.apply(&wr))
    }

    /// The elastic energy ½ wᵀKs⁻¹w (26) stored under the load `w`.
    pub fn energy(&self, w: &[T]) -> Result<T, Error> {
        let wr = self.reduce(w)?;
        let d = mat_vec(self.rank(), &self.compliance, &wr);
        Ok(T::c(0.5) * dot(self.rank(), &wr, &d))
    }

    /// The compressions ε = −Gᵀd of the contacts under the twist `d`
    /// (n entries; components in ker Gᵀ compress nothing). Entries past m are 0.
    pub fn deformation(&self, d: &[T]) -> Result<[T; W], Error> {
        let d = read_vec(self.dim, d)?;
        let dr = self.basis.project(self.dim, &d);
        let mut out = [T::zero(); W];
        for (o, g) in out.iter_mut().zip(self.gr.iter()).take(self.len) {
            *o = -dot(self.rank(), g, &dr);
        }
        Ok(out)
    }

    /// The initial deformation ε0 = K⁻¹λ0 (29) of a preload (length m, finite;
    /// not checked for equilibrium: see [`Elastic::check_preload`]).
    pub fn initial_deformation(&self, preload: &[T]) -> Result<[T; W], Error> {
        let l0 = self.read_forces(preload)?;
        let mut out = [T::zero(); W];
        for ((o, l), k) in out
            .iter_mut()
            .zip(l0.iter())
            .zip(self.k.iter())
            .take(self.len)
        {
            *o = *l / *k;
        }
        Ok(out)
    }

    /// Checks that `preload` is an admissible inner force (28): length m,
    /// finite ([`Error::NonFinite`]), `λ0 ≥ 0` ([`Error::NegativePreload`] with
    /// the first negative index) and `G λ0 = 0` ([`Error::Unbalanced`] with the
    /// worst wrench coordinate) up to `10·(m+1)·eps^(2/3)` times the scale
    /// Σ|λ0_i|‖g_i‖ of the sum.
    pub fn check_preload(&self, preload: &[T]) -> Result<(), Error> {
        let l0 = self.read_forces(preload)?;
        if let Some(i) = l0.iter().take(self.len).position(|x| *x < T::zero()) {
            return Err(Error::NegativePreload { index: i });
        }
        let n = self.dim;
        let mut res = [T::zero(); MAX_DIM];
        let mut mag = T::zero();
        for (g, l) in self.gr.iter().zip(l0.iter()).take(self.len) {
            let g = self.basis.lift(n, g);
            mag += *l * dot(n, &g, &g).root();
            for (x, gi) in res.iter_mut().zip(g.iter()) {
                *x += *l * *gi;
            }
        }
        let tol = Tol::lp::<T>() * (T::c(10.0) * (T::count(self.len) + T::one())) * mag;
        let mut worst = None;
        let mut worst_val = tol;
        for (row, x) in res.iter().enumerate().take(n) {
            if !(x.abs() <= worst_val) {
                worst = Some(row);
                worst_val = x.abs();
            }
        }
        match worst {
            Some(row) => Err(Error::Unbalanced { row }),
            None => Ok(()),
        }
    }

    /// The preload in ker G ∩ {0 ≤ λ ≤ limit} that maximizes min_i λ_i
    /// (Xiong §4.2 leaves λ0 free for a complex grasp; ALGORITHMS.md §2.6).
    ///
    /// **Formulation.** By homogeneity it is `limit` times the solution of
    /// P: max t s.t. Gλ = 0, t ≤ λ_i ≤ 1. The shortcut of scaling the closure
    /// margin's λ (max min λ/Σλ) to max λ = limit is **not** optimal: it
    /// maximizes min λ/Σλ, while P maximizes min λ/max λ, and the two differ
    /// whenever the margin LP's optimal face is not a single point. Example:
    /// 1-D wrenches (1, 1, −1, −3): the margin LP ends at the vertex
    /// λ = (3, 1, 1, 1)/6, which scales to (1, ⅓, ⅓, ⅓)·limit, whereas P has
    /// λ = (1, 1, ½, ½)·limit. (The shortcut is exact for simplex grasps,
    /// whose kernel is one ray.)
    ///
    /// P has 2m bounds, too many rows for [`crate::lp`] (≤ 8). It is solved
    /// exactly by column generation with r rows: write `x = 1 − λ ≥ 0` as a
    /// non-negative combination of subset indicators, `x = Σ_S ν_S 1_S`;
    /// then P is `1 − min Σν_S s.t. Σ_S ν_S (G 1_S) = G 1, ν ≥ 0` (every
    /// feasible λ gives such ν from the level sets of x with Σν = max x
    /// = 1 − min λ, and every ν gives λ with min λ ≥ 1 − Σν). The column of
    /// most negative reduced cost `1 − Σ_{i∈S} yᵀg_i` is S = {i : yᵀg_i > 0}
    /// for the duals y, so each round is one [`crate::lp::minimize`] call and
    /// stops when no column prices out (LP optimality over all 2^m subsets).
    ///
    /// The master starts from the column G 1 and the level sets of the
    /// scaled closure-margin solution (so the first round already matches the
    /// shortcut, and is optimal when the kernel cone is one ray).
    ///
    /// Errors: [`Error::Parameter`] unless `limit` is finite and > 0,
    /// [`Error::IterationLimit`] when the 48 stored columns (seeds included)
    /// run out, [`Error::Numerical`] if the result fails
    /// [`Elastic::check_preload`].
    pub fn auto_preload(&self, limit: T) -> Result<[T; W], Error> {
        if !(limit.finite() && limit > T::zero()) {
            return Err(Error::Parameter("preload limit must be finite and > 0"));
        }
        let r = self.rank();
        let m = self.len;
        let gr = self.gr.get(..m).ok_or(Error::Numerical)?;
        // Sums of wrenches carry rounding noise of order eps·Σ‖g_i‖; entries
        // below it are zeroed so that the LP does not pivot on noise (for
        // G 1 = 0, as in a balanced simplex grasp, the answer is λ = 1).
        let noise = T::eps() * (T::c(16.0) * T::count(m)) * self.scale;
        let mut set = LevelSets {
            r,
            count: 0,
            cols: [[T::zero(); MAX_DIM]; PRELOAD_ROUNDS],
            masks: [[false; W]; PRELOAD_ROUNDS],
        };
        let mut all = [false; W];
        all.iter_mut().take(m).for_each(|x| *x = true);
        let b = set.add(gr, all, noise).ok_or(Error::Numerical)?;
        // Seed with the level sets of the closure margin's λ° scaled to
        // max = 1 (x° = 1 − λ°/max λ°): then the first LP is at least as good
        // as the scaling shortcut, and optimal when ker G ∩ R^m_+ is one ray.
        self.seed(&mut set, gr, noise);
        let tol = Tol::lp::<T>();
        let basis = loop {
            let (basis, y) = match minimize(&set, b.get(..r).ok_or(Error::Numerical)?)? {
                Outcome::Optimal { basis, duals, .. } => (basis, duals),
                _ => return Err(Error::Numerical),
            };
            let mut y6 = [T::zero(); MAX_DIM];
            for (a, x) in y6.iter_mut().zip(y.iter()).take(r) {
                *a = *x;
            }
            let thr = Tol::lp::<T>() * dot(r, &y6, &y6).root() * self.scale;
            let mut reduced = T::one();
            let mut mag = T::one();
            let mut mask = [false; W];
            for (g, mk) in gr.iter().zip(mask.iter_mut()) {
                let v = dot(r, &y6, g);
                mag += v.abs();
                if v > thr {
                    reduced -= v;
                    *mk = true;
                }
            }
            if reduced >= -tol * mag {
                break basis;
            }
            // A subset already present would mean the LP's duals are off by
            // more than the pricing tolerance: stop there (optimal to working precision).
            if set.masks.iter().take(set.count).any(|k| *k == mask) {
                break basis;
            }
            if set.add(gr, mask, noise).is_none() {
                return Err(Error::IterationLimit);
            }
        };
        let mut out = [T::zero(); W];
        for (i, o) in out.iter_mut().enumerate().take(m) {
            let mut x = T::zero();
            for (k, mk) in set.masks.iter().enumerate().take(set.count) {
                if mk.get(i).copied().unwrap_or(false) {
                    x += basis.value(k);
                }
            }
            *o = (T::one() - x).max(T::zero()) * limit;
        }
        self.check_preload(out.get(..m).ok_or(Error::Numerical)?)
            .map_err(|_| Error::Numerical)?;
        Ok(out)
    }

    /// The tolerable sets for a preload `λ0` (checked by
    /// [`Elastic::check_preload`]), force limits `λ̄` (length m, each ≥ λ0_i;
    /// `+∞` means no limit; [`Error::PreloadOverLimit`] otherwise) and an
    /// optional accuracy requirement ([`Error::Parameter`] if it is not
    /// finite, symmetric to 1e-6 relative, with a non-negative diagonal and
    /// bound ≥ 0).
    pub fn envelope(
        &self,
        preload: &[T],
        force_limit: &[T],
        accuracy: Option<Accuracy<T>>,
    ) -> Result<Envelope<'_, T, W>, Error> {
        self.check_preload(preload)?;
        let lambda0 = self.read_forces(preload)?;
        if force_limit.len() != self.len {
            return Err(Error::Length {
                expected: self.len,
                found: force_limit.len(),
            });
        }
        let mut limit = [T::zero(); W];
        let mut eps_limit = [T::zero(); W];
        let mut eps0 = [T::zero(); W];
        for (i, ((((lim, el), e0), src), l0)) in limit
            .iter_mut()
            .zip(eps_limit.iter_mut())
            .zip(eps0.iter_mut())
            .zip(force_limit.iter())
            .zip(lambda0.iter())
            .enumerate()
        {
            if !(src.finite() || *src > T::zero()) {
                return Err(Error::NonFinite { index: i });
            }
            if !(*src >= *l0) {
                return Err(Error::PreloadOverLimit { index: i });
            }
            let k = self.k.get(i).copied().unwrap_or(T::one());
            *lim = *src;
            *el = *src / k;
            *e0 = *l0 / k;
        }
        if let Some(acc) = &accuracy {
            validate_accuracy(self.dim, acc)?;
        }
        Ok(Envelope {
            elastic: self,
            lambda0,
            limit,
            eps0,
            eps_limit,
            accuracy,
        })
    }

    /// Adds the level sets {i : x°_i ≥ v} of x° = 1 − λ°/max λ° (λ° the
    /// closure margin's forces) for each distinct positive value v, when
    /// there are at most half the column budget of them.
    fn seed(&self, set: &mut LevelSets<T, W>, gr: &[[T; MAX_DIM]], noise: T) {
        let m = self.len;
        let forces = self.margin_forces.get(..m).unwrap_or(&[]);
        let top = forces.iter().fold(T::zero(), |a, x| a.max(*x));
        if !(top > T::zero()) {
            return;
        }
        let x = |i: usize| T::one() - forces.get(i).copied().unwrap_or(top) / top;
        // Distinct positive values, from the largest down (selection, O(m²)).
        let mut above = T::c(2.0);
        for _ in 0..PRELOAD_ROUNDS / 2 {
            let next = (0..m)
                .map(x)
                .filter(|v| *v > T::zero() && *v < above)
                .fold(None, |b: Option<T>, v| Some(b.map_or(v, |b| b.max(v))));
            let Some(v) = next else { return };
            let mut mask = [false; W];
            for (i, mk) in mask.iter_mut().enumerate().take(m) {
                *mk = x(i) >= v;
            }
            if set.add(gr, mask, noise).is_none() {
                return;
            }
            above = v;
        }
    }

    /// λs = A w for `wr` in span coordinates.
    fn apply(&self, wr: &[T; MAX_DIM]) -> [T; W] {
        let mut out = [T::zero(); W];
        for (o, a) in out.iter_mut().zip(self.response.iter()).take(self.len) {
            *o = dot(self.rank(), a, wr);
        }
        out
    }

    /// Validates a load (length n, finite, in span G) and returns its span coordinates.
    fn reduce(&self, w: &[T]) -> Result<[T; MAX_DIM], Error> {
        let n = self.dim;
        let w = read_vec(n, w)?;
        let wr = self.basis.project(n, &w);
        if self.rank() < n {
            let back = self.basis.lift(n, &wr);
            let mut res = T::zero();
            for (a, b) in w.iter().zip(back.iter()).take(n) {
                res += (*a - *b) * (*a - *b);
            }
            let norm = dot(n, &w, &w).root();
            if !(res.root() <= Tol::lp::<T>() * T::c(10.0) * norm) {
                return Err(Error::OutsideSpan);
            }
        }
        Ok(wr)
    }

    /// Validates a per-wrench force vector (length m, finite).
    fn read_forces(&self, f: &[T]) -> Result<[T; W], Error> {
        if f.len() != self.len {
            return Err(Error::Length {
                expected: self.len,
                found: f.len(),
            });
        }
        let mut out = [T::zero(); W];
        for (i, (o, x)) in out.iter_mut().zip(f.iter()).enumerate() {
            if !x.finite() {
                return Err(Error::NonFinite { index: i });
            }
            *o = *x;
        }
        Ok(out)
    }

    /// Q_r M Q_rᵀ: an r × r matrix of span coordinates in the original n coordinates.
    fn to_original(&self, mr: &Mat6<T>) -> Mat6<T> {
        let n = self.dim;
        let r = self.rank();
        let mut out = [[T::zero(); MAX_DIM]; MAX_DIM];
        for (a, qa) in self.basis.q.iter().enumerate().take(r) {
            for (b, qb) in self.basis.q.iter().enumerate().take(r) {
                let x = at(mr, a, b);
                if x == T::zero() {
                    continue;
                }
                for (row, qp) in out.iter_mut().zip(qa.iter()).take(n) {
                    for (o, qq) in row.iter_mut().zip(qb.iter()).take(n) {
                        *o += *qp * x * *qq;
                    }
                }
            }
        }
        out
    }
}

/// An elastic grasp with a preload, force limits and an optional accuracy
/// requirement: the tolerable motions D (32–35), the allowable loads F
/// (36–39), load capacity and inscribed radius. Built by [`Elastic::envelope`].
#[derive(Clone, Debug)]
pub struct Envelope<'a, T, const W: usize> {
    elastic: &'a Elastic<T, W>,
    lambda0: [T; W],
    limit: [T; W],
    eps0: [T; W],
    eps_limit: [T; W],
    accuracy: Option<Accuracy<T>>,
}

impl<T: Real, const W: usize> Envelope<'_, T, W> {
    /// The preload λ0.
    pub fn preload(&self) -> &[T] {
        self.lambda0.get(..self.elastic.len).unwrap_or(&[])
    }
    /// The initial deformation ε0 = K⁻¹λ0 (29).
    pub fn initial_deformation(&self) -> &[T] {
        self.eps0.get(..self.elastic.len).unwrap_or(&[])
    }
    /// The deformation limits ε̄ = K⁻¹λ̄.
    pub fn deformation_limit(&self) -> &[T] {
        self.eps_limit.get(..self.elastic.len).unwrap_or(&[])
    }

    /// The total contact forces λ0 + A w (27) under the load `w`.
    pub fn forces(&self, w: &[T]) -> Result<[T; W], Error> {
        let mut l = self.elastic.effective_forces(w)?;
        for (x, l0) in l.iter_mut().zip(self.lambda0.iter()).take(self.elastic.len) {
            *x += *l0;
        }
        Ok(l)
    }

    /// Membership of the twist `d` (n entries) in D0, D1, De (32–35):
    /// total compression ε0 − Gᵀd ≥ 0, ≤ ε̄, and dᵀEd ≤ ε_e².
    pub fn motion_membership(&self, d: &[T]) -> Result<Membership, Error> {
        let e = self.elastic;
        let eps = e.deformation(d)?;
        let dv = read_vec(e.dim, d)?;
        let mut loaded = true;
        let mut within_limits = true;
        for ((x, e0), el) in eps
            .iter()
            .zip(self.eps0.iter())
            .zip(self.eps_limit.iter())
            .take(e.len)
        {
            let total = *e0 + *x;
            loaded &= total >= T::zero();
            within_limits &= total <= *el;
        }
        Ok(Membership {
            loaded,
            within_limits,
            accurate: self.accurate(&dv),
        })
    }

    /// Membership of the load `w` (n entries, in span G) in F0, F1, Fe
    /// (36–39): λ0 + A w ≥ 0, ≤ λ̄, and d(w)ᵀE d(w) ≤ ε_e² with d(w) = Ks⁻¹w.
    pub fn load_membership(&self, w: &[T]) -> Result<Membership, Error> {
        let e = self.elastic;
        let wr = e.reduce(w)?;
        let ls = e.apply(&wr);
        let mut loaded = true;
        let mut within_limits = true;
        for ((x, l0), lim) in ls
            .iter()
            .zip(self.lambda0.iter())
            .zip(self.limit.iter())
            .take(e.len)
        {
            let total = *l0 + *x;
            loaded &= total >= T::zero();
            within_limits &= total <= *lim;
        }
        let accurate = match &self.accuracy {
            None => true,
            Some(_) => {
                let d = e.basis.lift(e.dim, &mat_vec(e.rank(), &e.compliance, &wr));
                self.accurate(&d)
            }
        };
        Ok(Membership {
            loaded,
            within_limits,
            accurate,
        })
    }

    /// Load capacity along the load direction `u` (n entries, nonzero, in
    /// span G): the largest t with t·u ∈ F, in closed form (O(m r)):
    ///
    /// t*(u) = min_i { λ0_i / max(0, −(Au)_i), (λ̄_i − λ0_i) / max(0, (Au)_i) },
    ///
    /// (x/0 = ∞), and with an accuracy bound also ε_e / √(d(u)ᵀE d(u)).
    /// [`Capacity::Unbounded`] when every term is infinite (see there). The
    /// scale is the least term; the limit named is the first term (lowest
    /// wrench index, wrenches before accuracy) within [`TIE`] of it, so
    /// that limits tied by symmetry do not swap with the last bits of the
    /// arithmetic.
    pub fn capacity(&self, u: &[T]) -> Result<Capacity<T>, Error> {
        let e = self.elastic;
        let ur = e.reduce(u)?;
        if !ur.iter().take(e.rank()).any(|x| *x != T::zero()) {
            return Err(Error::Parameter("load direction must be nonzero"));
        }
        let au = e.apply(&ur);
        let accuracy = self.accuracy.as_ref().and_then(|acc| {
            let d = e.basis.lift(e.dim, &mat_vec(e.rank(), &e.compliance, &ur));
            let q = quad(e.dim, &acc.weight, &d);
            (q > T::zero()).then(|| acc.bound / q.root())
        });
        let terms = || {
            au.iter()
                .zip(self.lambda0.iter())
                .zip(self.limit.iter())
                .take(e.len)
                .enumerate()
                .filter_map(|(i, ((a, l0), lim))| {
                    if *a < T::zero() {
                        Some((*l0 / -*a, Limit::LiftOff { index: i }))
                    } else if *a > T::zero() {
                        Some(((*lim - *l0) / *a, Limit::ForceLimit { index: i }))
                    } else {
                        None
                    }
                })
                .chain(accuracy.map(|t| (t, Limit::Accuracy)))
                .filter(|(t, _)| t.finite())
        };
        let Some(scale) = terms().map(|(t, _)| t).reduce(|a, b| a.min(b)) else {
            return Ok(Capacity::Unbounded);
        };
        let tied = scale + scale.abs() * T::eps() * T::c(TIE);
        let limit = terms()
            .find(|(t, _)| *t <= tied)
            .map_or(Limit::Accuracy, |(_, l)| l);
        Ok(Capacity::Limited { scale, limit })
    }

    /// Radius of the largest ball of loads about w = 0 inside F0 ∩ F1 (the
    /// allowable load polytope; De/Fe is not included), Euclidean in the wrench
    /// coordinates of span G: min_i min(λ0_i, λ̄_i − λ0_i) / ‖A_i‖ over the
    /// wrenches with A_i ≠ 0.
    pub fn inscribed_radius(&self) -> T {
        let e = self.elastic;
        let mut best: Option<T> = None;
        for ((a, l0), lim) in e
            .response
            .iter()
            .zip(self.lambda0.iter())
            .zip(self.limit.iter())
            .take(e.len)
        {
            let norm = dot(e.rank(), a, a).root();
            if norm > T::zero() {
                let x = l0.min(*lim - *l0) / norm;
                best = Some(best.map_or(x, |b| b.min(x)));
            }
        }
        best.unwrap_or(T::zero())
    }

    fn accurate(&self, d: &[T; MAX_DIM]) -> bool {
        match &self.accuracy {
            None => true,
            Some(acc) => quad(self.elastic.dim, &acc.weight, d) <= acc.bound * acc.bound,
        }
    }
}

/// Column-generation rounds (and stored columns) of [`Elastic::auto_preload`].
const PRELOAD_ROUNDS: usize = 48;

/// The level-set master LP of [`Elastic::auto_preload`]: columns G 1_S
/// (span coordinates), cost 1, with their subsets S.
struct LevelSets<T, const W: usize> {
    r: usize,
    count: usize,
    cols: [[T; MAX_DIM]; PRELOAD_ROUNDS],
    masks: [[bool; W]; PRELOAD_ROUNDS],
}

impl<T: Real, const W: usize> LevelSets<T, W> {
    /// Appends the column of subset `mask`; returns it, or `None` when full.
    fn add(&mut self, gr: &[[T; MAX_DIM]], mask: [bool; W], noise: T) -> Option<[T; MAX_DIM]> {
        let mut col = [T::zero(); MAX_DIM];
        for (g, _) in gr.iter().zip(mask.iter()).filter(|(_, k)| **k) {
            for (c, gi) in col.iter_mut().zip(g.iter()).take(self.r) {
                *c += *gi;
            }
        }
        denoise(&mut col, noise);
        *self.cols.get_mut(self.count)? = col;
        *self.masks.get_mut(self.count)? = mask;
        self.count += 1;
        Some(col)
    }
}

impl<T: Real, const W: usize> Columns<T> for LevelSets<T, W> {
    fn rows(&self) -> usize {
        self.r
    }
    fn cols(&self) -> usize {
        self.count
    }
    fn column(&self, j: usize, out: &mut [T; MAX_ROWS]) {
        if let Some(c) = self.cols.get(j) {
            for (o, x) in out.iter_mut().zip(c.iter()).take(self.r) {
                *o = *x;
            }
        }
    }
    fn cost(&self, _j: usize) -> T {
        T::one()
    }
}

/// Zeroes the entries at or below `noise` in magnitude.
fn denoise<T: Real, const N: usize>(v: &mut [T; N], noise: T) {
    for x in v.iter_mut() {
        if x.abs() <= noise {
            *x = T::zero();
        }
    }
}

/// Entry (a, b) of a matrix (0 outside).
#[inline]
fn at<T: Real>(m: &Mat6<T>, a: usize, b: usize) -> T {
    m.get(a)
        .and_then(|row| row.get(b))
        .copied()
        .unwrap_or(T::zero())
}

/// M x on the leading k × k block.
fn mat_vec<T: Real>(k: usize, m: &Mat6<T>, x: &[T; MAX_DIM]) -> [T; MAX_DIM] {
    let mut out = [T::zero(); MAX_DIM];
    for (o, row) in out.iter_mut().zip(m.iter()).take(k) {
        *o = dot(k, row, x);
    }
    out
}

/// xᵀ M x on the leading n × n block.
fn quad<T: Real>(n: usize, m: &Mat6<T>, x: &[T; MAX_DIM]) -> T {
    dot(n, x, &mat_vec(n, m, x))
}

/// A vector of exactly n finite entries, padded to 6.
fn read_vec<T: Real>(n: usize, v: &[T]) -> Result<[T; MAX_DIM], Error> {
    if v.len() != n {
        return Err(Error::Length {
            expected: n,
            found: v.len(),
        });
    }
    let mut out = [T::zero(); MAX_DIM];
    for (i, (o, x)) in out.iter_mut().zip(v.iter()).enumerate() {
        if !x.finite() {
            return Err(Error::NonFinite { index: i });
        }
        *o = *x;
    }
    Ok(out)
}

fn validate_accuracy<T: Real>(n: usize, acc: &Accuracy<T>) -> Result<(), Error> {
    if !(acc.bound.finite() && acc.bound >= T::zero()) {
        return Err(Error::Parameter("accuracy bound must be finite and >= 0"));
    }
    let mut mx = T::zero();
    for a in 0..n {
        for b in 0..n {
            let x = at(&acc.weight, a, b);
            if !x.finite() {
                return Err(Error::Parameter("accuracy weight must be finite"));
            }
            mx = mx.max(x.abs());
        }
    }
    for a in 0..n {
        if at(&acc.weight, a, a) < T::zero() {
            return Err(Error::Parameter(
                "accuracy weight must have a non-negative diagonal",
            ));
        }
        for b in 0..a {
            if (at(&acc.weight, a, b) - at(&acc.weight, b, a)).abs() > T::c(1e-6) * mx {
                return Err(Error::Parameter("accuracy weight must be symmetric"));
            }
        }
    }
    Ok(())
}
