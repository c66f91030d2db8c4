//! A small, bounded, dense LP solver on stack arrays.
//!
//! Solves `min cᵀx  s.t.  A x = b,  x ≥ 0` for at most [`MAX_ROWS`] equality
//! rows and any number of columns, which are read through [`Columns`] (so the
//! grasp matrix is never copied into a tableau). It is a two-phase revised
//! simplex method with an explicit basis inverse (at most 7 × 7), Dantzig
//! pricing that falls back to Bland's rule on degenerate streaks (so it cannot
//! cycle), a fresh refactorization before every verdict, and a hard iteration
//! bound: hitting it is [`Error::IterationLimit`], never a guess.
//!
//! Both outcomes come with the dual vector `y`, the certificate the closure
//! test turns into an escape twist:
//! * optimal: `c_j − yᵀa_j ≥ 0` for every column and `bᵀy` = optimum;
//! * infeasible (Farkas): `yᵀa_j ≤ 0` for every column and `bᵀy > 0`.

use crate::linalg::{MAX_SQ, invert};
use crate::real::Tol;
use crate::{Error, Real};

/// Largest number of equality rows (the basis is inverted as a
/// [`MAX_SQ`]-sized system: a 6-D wrench space plus one normalization row).
pub const MAX_ROWS: usize = MAX_SQ;

/// The constraint matrix, column by column.
pub trait Columns<T: Real> {
    /// Number of rows (≤ [`MAX_ROWS`]).
    fn rows(&self) -> usize;
    /// Number of columns (variables).
    fn cols(&self) -> usize;
    /// Writes column `j` (entries 0..rows) into `out`.
    fn column(&self, j: usize, out: &mut [T; MAX_ROWS]);
    /// Objective coefficient of column `j`.
    fn cost(&self, j: usize) -> T;
    /// yᵀ a_j over the first `rows` entries, for pricing. The default builds
    /// the column; a matrix held column-major can skip that copy (pricing
    /// reads every column on every iteration), but must add the terms in
    /// row order so that the result does not change.
    fn dot(&self, j: usize, y: &[T; MAX_ROWS]) -> T {
        let mut col = [T::zero(); MAX_ROWS];
        self.column(j, &mut col);
        y.iter()
            .zip(col.iter())
            .take(self.rows())
            .fold(T::zero(), |s, (a, b)| s + *a * *b)
    }
}

/// A basic solution: which columns are basic, at which values.
#[derive(Clone, Copy, Debug)]
pub struct Basis<T> {
    /// Number of rows.
    pub rows: usize,
    /// Column index of each basic variable; `usize::MAX` marks an artificial
    /// left in the basis at zero (a redundant row).
    pub cols: [usize; MAX_ROWS],
    /// Values of the basic variables.
    pub values: [T; MAX_ROWS],
}

impl<T: Real> Basis<T> {
    /// Value of column `j` in this solution (0 when non-basic).
    pub fn value(&self, j: usize) -> T {
        self.cols
            .iter()
            .zip(self.values.iter())
            .take(self.rows)
            .find(|(c, _)| **c == j)
            .map_or(T::zero(), |(_, v)| *v)
    }
}

/// How an LP ended.
#[derive(Clone, Copy, Debug)]
pub enum Outcome<T> {
    /// An optimal basic solution, its objective value and the duals.
    Optimal {
        /// The solution.
        basis: Basis<T>,
        /// cᵀx.
        objective: T,
        /// Optimal duals: c_j − yᵀa_j ≥ 0 for all j.
        duals: [T; MAX_ROWS],
    },
    /// No x ≥ 0 solves A x = b; `farkas` has yᵀa_j ≤ 0 for all j and bᵀy > 0.
    Infeasible {
        /// The Farkas certificate.
        farkas: [T; MAX_ROWS],
    },
    /// The objective is unbounded below.
    Unbounded,
}

const ARTIFICIAL: usize = usize::MAX;

struct Simplex<'a, T: Real, C: Columns<T>> {
    a: &'a C,
    /// ±1 per row: rows with negative b are negated, so that b ≥ 0
    sign: [T; MAX_ROWS],
    rows: usize,
    /// basis inverse, row-major
    binv: [[T; MAX_ROWS]; MAX_ROWS],
    /// basic column of each row; artificial i is ARTIFICIAL - i
    basis: [usize; MAX_ROWS],
    xb: [T; MAX_ROWS],
    b: [T; MAX_ROWS],
    tol: T,
    iters: usize,
    max_iters: usize,
    /// No pivot since the last [`Simplex::refactor`]: B⁻¹ and x_B are fresh.
    fresh: bool,
}

fn is_art(j: usize) -> bool {
    j > ARTIFICIAL - MAX_ROWS
}

impl<'a, T: Real, C: Columns<T>> Simplex<'a, T, C> {
    /// Replaces the artificials left in the basis after phase 1 by
    /// structural columns where one has a nonzero entry in their row (the
    /// largest, above the tolerance); the others stay, at zero, on
    /// redundant rows.
    fn drive_out_artificials(&mut self) {
        for p in 0..self.rows {
            if !self.basis.get(p).is_some_and(|j| is_art(*j)) {
                continue;
            }
            let row = self.binv.get(p).copied().unwrap_or([T::zero(); MAX_ROWS]);
            let mut found = None;
            let mut best = self.tol;
            for j in 0..self.a.cols() {
                if self.in_basis(j) {
                    continue;
                }
                let c = self.column(j);
                let v = row
                    .iter()
                    .zip(c.iter())
                    .take(self.rows)
                    .fold(T::zero(), |acc, (a, b)| acc + *a * *b);
                if v.abs() > best {
                    best = v.abs();
                    found = Some(j);
                }
            }
            if let Some(q) = found {
                let alpha = self.ftran(&self.column(q));
                self.pivot(p, q, &alpha);
            }
        }
    }

    /// Puts `start` in the basis (see [`minimize_from`]), or leaves the
    /// all-artificial basis when that start is not a feasible basis.
    fn crash(&mut self, start: &[usize]) {
        let k = start.len().min(self.rows);
        let fits = start.iter().all(|j| *j < self.a.cols())
            && start
                .iter()
                .enumerate()
                .all(|(i, j)| !start.iter().take(i).any(|p| p == j));
        if k == 0 || !fits {
            return;
        }
        let (basis, binv, xb) = (self.basis, self.binv, self.xb);
        for (slot, j) in self.basis.iter_mut().zip(start.iter()).take(k) {
            *slot = *j;
        }
        let feasible =
            self.refactor().is_ok() && self.xb.iter().take(self.rows).all(|x| *x >= -self.tol);
        if feasible {
            for x in self.xb.iter_mut().take(self.rows) {
                *x = x.max_num(T::zero());
            }
        } else {
            (self.basis, self.binv, self.xb) = (basis, binv, xb);
        }
    }

    fn column(&self, j: usize) -> [T; MAX_ROWS] {
        let mut out = [T::zero(); MAX_ROWS];
        if is_art(j) {
            if let Some(x) = out.get_mut(ARTIFICIAL - j) {
                *x = T::one();
            }
        } else {
            self.a.column(j, &mut out);
            for (o, s) in out.iter_mut().zip(self.sign.iter()) {
                *o *= *s;
            }
        }
        out
    }

    fn phase_cost(&self, j: usize, phase1: bool) -> T {
        match (phase1, is_art(j)) {
            (true, true) => T::one(),
            (true, false) => T::zero(),
            (false, true) => T::zero(),
            (false, false) => self.a.cost(j),
        }
    }

    /// y = c_Bᵀ B⁻¹
    fn duals(&self, phase1: bool) -> [T; MAX_ROWS] {
        let mut y = [T::zero(); MAX_ROWS];
        for (k, row) in self.binv.iter().enumerate().take(self.rows) {
            let cb = self.phase_cost(self.basis.get(k).copied().unwrap_or(0), phase1);
            if cb != T::zero() {
                for (yi, bi) in y.iter_mut().zip(row.iter()).take(self.rows) {
                    *yi += cb * *bi;
                }
            }
        }
        y
    }

    /// B⁻¹ a
    fn ftran(&self, a: &[T; MAX_ROWS]) -> [T; MAX_ROWS] {
        let mut out = [T::zero(); MAX_ROWS];
        for (o, row) in out.iter_mut().zip(self.binv.iter()).take(self.rows) {
            *o = row
                .iter()
                .zip(a.iter())
                .take(self.rows)
                .fold(T::zero(), |s, (x, y)| s + *x * *y);
        }
        out
    }

    /// Rebuilds B⁻¹ and x_B from the basis columns.
    fn refactor(&mut self) -> Result<(), Error> {
        let r = self.rows;
        let mut bm = [[T::zero(); MAX_SQ]; MAX_SQ];
        // bm[row][k] = column basis[k]
        for k in 0..r {
            let col = self.column(self.basis.get(k).copied().unwrap_or(0));
            for (i, v) in col.iter().enumerate().take(r) {
                if let Some(slot) = bm.get_mut(i).and_then(|row| row.get_mut(k)) {
                    *slot = *v;
                }
            }
        }
        let (inv, _) = invert(r, bm, T::eps() * T::c(16.0)).ok_or(Error::Numerical)?;
        for (dst, src) in self.binv.iter_mut().zip(inv.iter()).take(r) {
            for (d, x) in dst.iter_mut().zip(src.iter()).take(r) {
                *d = *x;
            }
        }
        let b = self.b;
        self.xb = self.ftran(&b);
        self.fresh = true;
        Ok(())
    }

    fn pivot(&mut self, p: usize, q: usize, alpha: &[T; MAX_ROWS]) {
        let ap = alpha.get(p).copied().unwrap_or(T::one());
        let Some(prow) = self.binv.get(p).copied() else {
            return;
        };
        let prow: [T; MAX_ROWS] =
            core::array::from_fn(|i| prow.get(i).copied().unwrap_or(T::zero()) / ap);
        let xp = self.xb.get(p).copied().unwrap_or(T::zero()) / ap;
        for i in 0..self.rows {
            let ai = alpha.get(i).copied().unwrap_or(T::zero());
            if i == p {
                if let Some(row) = self.binv.get_mut(i) {
                    *row = prow;
                }
                if let Some(x) = self.xb.get_mut(i) {
                    *x = xp;
                }
            } else if ai != T::zero() {
                if let Some(row) = self.binv.get_mut(i) {
                    for (x, y) in row.iter_mut().zip(prow.iter()) {
                        *x -= ai * *y;
                    }
                }
                if let Some(x) = self.xb.get_mut(i) {
                    *x -= ai * xp;
                    if *x < T::zero() && *x > -self.tol {
                        *x = T::zero();
                    }
                }
            }
        }
        if let Some(slot) = self.basis.get_mut(p) {
            *slot = q;
        }
        self.fresh = false;
    }

    fn in_basis(&self, j: usize) -> bool {
        self.basis.iter().take(self.rows).any(|b| *b == j)
    }

    /// Pricing: the column with the most negative reduced cost below
    /// −tol (in Bland mode the first one), skipping basic columns and the
    /// one that just left.
    #[inline]
    fn entering(
        &self,
        phase1: bool,
        y: &[T; MAX_ROWS],
        just_left: usize,
        bland: bool,
    ) -> Option<usize> {
        let mut entering = None;
        let mut best = -self.tol;
        // (y ⊙ sign)ᵀ a_j = yᵀ (sign ⊙ a_j): each term the same product, negated exactly
        let ys: [T; MAX_ROWS] = core::array::from_fn(|i| {
            y.get(i).copied().unwrap_or(T::zero()) * self.sign.get(i).copied().unwrap_or(T::one())
        });
        for j in 0..self.a.cols() {
            if j == just_left {
                continue;
            }
            // structural columns only: phase 1 costs them 0
            let c = if phase1 { T::zero() } else { self.a.cost(j) };
            let d = c - self.a.dot(j, &ys);
            // a basic column's reduced cost is 0 up to rounding: the scan
            // of the basis runs only for the rare column that beats `best`
            if d < best && !self.in_basis(j) {
                entering = Some(j);
                if bland {
                    break;
                }
                best = d;
            }
        }
        entering
    }

    /// Ratio test in Harris' two passes: the step may take each basic
    /// value `relax` below zero; within that bound the largest pivot leaves
    /// (in Bland mode the smallest basic column index, so that it cannot
    /// cycle). A tiny pivot, from a column nearly parallel to a basic one
    /// (near-duplicate wrenches), is then never taken while a larger one
    /// is eligible: it would make the basis nearly singular. Returns the
    /// leaving row and its pivot, or `None` (unbounded).
    #[inline]
    fn leaving(&self, alpha: &[T; MAX_ROWS], relax: T, bland: bool) -> Option<(usize, T)> {
        let xb_of = |i: usize| self.xb.get(i).copied().unwrap_or(T::zero()).max(T::zero());
        let mut bound: Option<T> = None;
        for i in 0..self.rows {
            let ai = alpha.get(i).copied().unwrap_or(T::zero());
            if ai > self.tol {
                let r = (xb_of(i) + relax) / ai;
                bound = Some(bound.map_or(r, |b| b.min_num(r)));
            }
        }
        let mut leave: Option<(usize, T)> = None;
        for i in 0..self.rows {
            let ai = alpha.get(i).copied().unwrap_or(T::zero());
            if ai > self.tol && bound.is_some_and(|b| xb_of(i) / ai <= b) {
                let better = match leave {
                    None => true,
                    Some((p, ap)) => {
                        if bland {
                            self.basis.get(i) < self.basis.get(p)
                        } else {
                            ai > ap
                        }
                    }
                };
                if better {
                    leave = Some((i, ai));
                }
            }
        }
        leave
    }

    /// Runs simplex iterations on the current phase until optimal or unbounded.
    /// Returns `Ok(true)` when optimal, `Ok(false)` when unbounded.
    fn run(&mut self, phase1: bool) -> Result<bool, Error> {
        let mut degenerate_streak = 0usize;
        let mut since_refactor = 0usize;
        // The column that left at the last pivot has reduced cost −d_q/α_p > 0:
        // it cannot re-enter at once in exact arithmetic. When rounding says it
        // can (a nearly singular basis, near-duplicate wrenches), taking it
        // would start a 2-cycle, so it is not priced until the next pivot.
        let mut just_left = usize::MAX;
        // Harris' relaxation: a feasibility tolerance on the basic values,
        // which are on the scale of b (self.tol is on the scale of A).
        let relax = Tol::lp::<T>()
            * self
                .b
                .iter()
                .take(self.rows)
                .fold(T::zero(), |m, x| m.max_num(x.abs()));
        loop {
            if self.iters >= self.max_iters {
                return Err(Error::IterationLimit);
            }
            let y = self.duals(phase1);
            let bland = degenerate_streak > 2 * self.rows + 2;
            let entering = self.entering(phase1, &y, just_left, bland);
            let Some(q) = entering else {
                // Verify optimality on a fresh factorization before answering.
                if since_refactor == 0 {
                    return Ok(true);
                }
                self.refactor()?;
                since_refactor = 0;
                continue;
            };
            let alpha = self.ftran(&self.column(q));
            let leave = self.leaving(&alpha, relax, bland);
            let Some((p, ap)) = leave else {
                return Ok(false);
            };
            let ratio = self
                .xb
                .get(p)
                .copied()
                .unwrap_or(T::zero())
                .max_num(T::zero())
                / ap;
            if ratio <= self.tol {
                degenerate_streak += 1;
            } else {
                degenerate_streak = 0;
            }
            just_left = self.basis.get(p).copied().unwrap_or(usize::MAX);
            self.pivot(p, q, &alpha);
            self.iters += 1;
            since_refactor += 1;
            if since_refactor >= 32 {
                self.refactor()?;
                since_refactor = 0;
            }
        }
    }
}

/// The largest |entry| of A and b (1 when all are zero), which scales the
/// tolerances; an error naming the first column with a non-finite entry.
fn data_scale<T: Real, C: Columns<T>>(a: &C, b: &[T]) -> Result<T, Error> {
    let rows = a.rows();
    let mut scale = T::zero();
    let mut col = [T::zero(); MAX_ROWS];
    for j in 0..a.cols() {
        a.column(j, &mut col);
        for x in col.iter().take(rows) {
            if !x.finite() {
                return Err(Error::NonFinite { index: j });
            }
            scale = scale.max_num(x.abs());
        }
    }
    for x in b {
        scale = scale.max_num(x.abs());
    }
    Ok(if scale > T::zero() { scale } else { T::one() })
}

/// Solves `min cᵀx s.t. A x = b, x ≥ 0`. Rows with negative `b` are negated
/// internally (the duals returned refer to the rows as given).
pub fn minimize<T: Real, C: Columns<T>>(a: &C, b: &[T]) -> Result<Outcome<T>, Error> {
    minimize_from(a, b, &[])
}

/// [`minimize`] from a crash basis: `start[k]` becomes the basic column of
/// row k (the other rows keep their artificials). Phase 1 then skips the
/// pivots that would bring those columns in; the closure LP's start is the
/// QR's pivot columns, a basic solution at zero (see `closure`). A start
/// that is singular, repeats a column or is not feasible (some basic value
/// below −tol) is dropped for the all-artificial one, so the outcome is
/// [`minimize`]'s in kind, whatever the start.
pub fn minimize_from<T: Real, C: Columns<T>>(
    a: &C,
    b: &[T],
    start: &[usize],
) -> Result<Outcome<T>, Error> {
    let rows = a.rows();
    if rows == 0 || rows > MAX_ROWS || b.len() != rows {
        return Err(Error::Dimension {
            index: 0,
            expected: MAX_ROWS,
            found: rows,
        });
    }
    let scale = data_scale(a, b)?;
    let mut sign = [T::one(); MAX_ROWS];
    let mut bb = [T::zero(); MAX_ROWS];
    for ((s, bi), x) in sign.iter_mut().zip(bb.iter_mut()).zip(b.iter()) {
        if *x < T::zero() {
            *s = -T::one();
        }
        *bi = *x * *s;
    }
    let mut binv = [[T::zero(); MAX_ROWS]; MAX_ROWS];
    let mut basis = [0usize; MAX_ROWS];
    for i in 0..rows {
        if let Some(row) = binv.get_mut(i) {
            if let Some(x) = row.get_mut(i) {
                *x = T::one();
            }
        }
        if let Some(bs) = basis.get_mut(i) {
            *bs = ARTIFICIAL - i;
        }
    }
    let mut s = Simplex {
        a,
        sign,
        rows,
        binv,
        basis,
        xb: bb,
        b: bb,
        tol: Tol::lp::<T>() * scale,
        iters: 0,
        max_iters: 64 + 16 * (rows + a.cols()),
        fresh: true,
    };
    s.crash(start);
    // Phase 1: minimize the sum of artificials.
    s.run(true)?;
    let infeas = s
        .basis
        .iter()
        .zip(s.xb.iter())
        .take(rows)
        .filter(|(j, _)| is_art(**j))
        .fold(T::zero(), |acc, (_, x)| acc + *x);
    if infeas > s.tol {
        let y = s.duals(true);
        // y for the phase-1 objective has c_j - yᵀa_j >= 0, i.e. yᵀa_j <= 0 for
        // structural columns, and bᵀy = infeasibility > 0. Undo the row signs.
        let farkas = core::array::from_fn(|i| {
            y.get(i).copied().unwrap_or(T::zero()) * sign.get(i).copied().unwrap_or(T::one())
        });
        return Ok(Outcome::Infeasible { farkas });
    }
    s.drive_out_artificials();
    if !s.fresh {
        s.refactor()?;
    }
    // Phase 2 (remaining artificials stay at zero: their rows are redundant).
    if !s.run(false)? {
        return Ok(Outcome::Unbounded);
    }
    let y = s.duals(false);
    let duals = core::array::from_fn(|i| {
        y.get(i).copied().unwrap_or(T::zero()) * sign.get(i).copied().unwrap_or(T::one())
    });
    let mut basis = Basis {
        rows,
        cols: [0; MAX_ROWS],
        values: [T::zero(); MAX_ROWS],
    };
    let mut objective = T::zero();
    for k in 0..rows {
        let j = s.basis.get(k).copied().unwrap_or(ARTIFICIAL);
        let v = s.xb.get(k).copied().unwrap_or(T::zero()).max_num(T::zero());
        if let (Some(c), Some(x)) = (basis.cols.get_mut(k), basis.values.get_mut(k)) {
            *c = if is_art(j) { ARTIFICIAL } else { j };
            *x = v;
        }
        if !is_art(j) {
            objective += a.cost(j) * v;
        }
    }
    Ok(Outcome::Optimal {
        basis,
        objective,
        duals,
    })
}
