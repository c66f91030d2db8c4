//! Small dense linear algebra on stack arrays, sized for wrench spaces (n ≤ 6).
//!
//! nalgebra's decompositions want compile-time dimensions; here n is known only
//! at run time (1..=6) and m is a const-generic capacity, and we need an
//! explicit, documented rank tolerance. So the two kernels the closure test
//! needs are written out: a column-pivoted Householder QR (rank and an
//! orthonormal basis of span G) and Gaussian elimination with partial pivoting
//! (one elimination, [`solve`] and [`invert`], for the determinant, solution
//! and inverse of at most 7 × 7 systems).

use crate::Real;
use crate::real::Tol;
use crate::wrench::MAX_DIM;
use core::cell::Cell;

/// Largest square system solved here: the augmented simplex matrix [G; 1ᵀ] of a 6-D grasp.
pub const MAX_SQ: usize = MAX_DIM + 1;

/// The column space of G (n × m): its rank r and an orthonormal basis of
/// R^n whose first r columns span range(G) and whose last n − r span its
/// orthogonal complement, ker Gᵀ.
#[derive(Clone, Copy, Debug)]
pub struct Span<T> {
    /// Numerical rank of G.
    pub rank: usize,
    /// `q[k]` is the k-th orthonormal basis vector (only the first n entries matter).
    pub q: [[T; MAX_DIM]; MAX_DIM],
}

impl<T: Real> Span<T> {
    /// Coordinates of a vector of R^n in the first `rank` basis vectors: Q_rᵀ x.
    pub fn project(&self, n: usize, x: &[T; MAX_DIM]) -> [T; MAX_DIM] {
        let mut out = [T::zero(); MAX_DIM];
        for (o, q) in out.iter_mut().zip(self.q.iter()).take(self.rank) {
            *o = dot(n, q, x);
        }
        out
    }
    /// The vector of R^n with coordinates `y` in the first `rank` basis vectors: Q_r y.
    pub fn lift(&self, n: usize, y: &[T; MAX_DIM]) -> [T; MAX_DIM] {
        let mut out = [T::zero(); MAX_DIM];
        for (q, yk) in self.q.iter().zip(y.iter()).take(self.rank) {
            for (o, qi) in out.iter_mut().zip(q.iter()).take(n) {
                *o += *qi * *yk;
            }
        }
        out
    }
}

/// Dot product of the first `n` entries.
#[inline]
pub fn dot<T: Real>(n: usize, a: &[T; MAX_DIM], b: &[T; MAX_DIM]) -> T {
    let mut s = T::zero();
    for (x, y) in a.iter().zip(b.iter()).take(n) {
        s += *x * *y;
    }
    s
}

/// Rank and orthonormal basis of the span of `cols` (each of dimension `n`),
/// by Householder QR with column pivoting ([`Qr`]). A remaining column norm
/// at or below `64·eps·max(n, m)·‖largest column‖` counts as zero.
pub fn span<T: Real, const W: usize>(cols: &[[T; MAX_DIM]], n: usize) -> Span<T> {
    Qr::<T, W>::new(cols, n).span()
}

/// The column-pivoted Householder QR of G (n × m), G P = Q R, kept whole so
/// that the closure test, the simplex analysis and the singular values share
/// one factorization: R's columns are G's columns in coordinates of L\[G\]
/// (what [`Span::project`] computes), its triangle gives G̃⁻¹ for a simplex
/// grasp, and R Rᵀ has the eigenvalues of G Gᵀ.
///
/// All kernels run on full [`MAX_DIM`]-row columns: the rows n..6 of the
/// padded wrenches are exact zeros, so they change no sum, and fixed-length
/// loops compile without bounds checks.
#[derive(Clone, Copy, Debug)]
pub struct Qr<T, const W: usize> {
    n: usize,
    m: usize,
    rank: usize,
    /// The largest column norm ‖w_j‖ (the scale of the rank tolerance).
    scale: T,
    /// Column k is Qᵀ w_{perm[k]}: rows 0..rank are R (upper trapezoidal,
    /// exact zeros below the diagonal), rows rank..n the residual that
    /// counted as zero.
    r: [[T; MAX_DIM]; W],
    /// `perm[k]`: the wrench in pivot position k.
    perm: [usize; W],
    /// Householder vectors v_k (zero in rows < k), H_k = I − 2 v vᵀ / (vᵀv).
    v: [[T; MAX_DIM]; MAX_DIM],
    /// vᵀv of each Householder vector.
    vtv: [T; MAX_DIM],
}

impl<T: Real, const W: usize> Qr<T, W> {
    /// Factors the first min(len, W) columns, of dimension `n` (≤ 6; entries
    /// n..6 must be zero, as [`crate::Wrenches`] pads them). The pivot is the
    /// first remaining column of largest norm in rows k..n (norms downdated
    /// step to step, so a near-tie within √eps may go either way); the
    /// factorization stops when that column's exactly summed norm is at or
    /// below `64·eps·max(n, m)·scale`.
    pub fn new(cols: &[[T; MAX_DIM]], n: usize) -> Self {
        let n = n.min(MAX_DIM);
        let m = cols.len().min(W);
        let mut qr = Qr {
            n,
            m,
            rank: 0,
            scale: T::zero(),
            r: [[T::zero(); MAX_DIM]; W],
            perm: [0; W],
            v: [[T::zero(); MAX_DIM]; MAX_DIM],
            vtv: [T::zero(); MAX_DIM],
        };
        // Squared norms (s_j, e_j) of the columns in rows k..n: s_j is
        // downdated after each step (s_j ← s_j − r_kj², as LAPACK's xLAQP2
        // does) instead of recomputed; e_j is the last exactly summed value,
        // and when cancellation has eaten all but √eps of it the sum is redone.
        let mut sq = [(T::zero(), T::zero()); W];
        for (j, (((dst, src), p), s)) in
            qr.r.iter_mut()
                .zip(cols.iter())
                .zip(qr.perm.iter_mut())
                .zip(sq.iter_mut())
                .enumerate()
        {
            *dst = *src;
            *p = j;
            let e = partial_sq(src, 0);
            *s = (e, e);
        }
        let mut f = Factor {
            a: qr.r.get_mut(..m).unwrap_or(&mut []),
            perm: qr.perm.get_mut(..m).unwrap_or(&mut []),
            sq: sq.get_mut(..m).unwrap_or(&mut []),
            scale: T::zero(),
            tol_factor: Tol::rank::<T>() * T::count(n.max(m)),
            recompute_below: Tol::sqrt_eps::<T>(),
        };
        for (k, (vk, vtvk)) in qr.v.iter_mut().zip(qr.vtv.iter_mut()).enumerate().take(n) {
            // The step's row loops run over rows k..6 only (the skipped rows
            // of v are exact zeros, so no sum changes). By default there are
            // six inlined copies with constant k, whose loops have fixed
            // length (a third fewer instructions in the host's QR); the
            // `compact` feature takes one copy with k at run time (2.7 KB
            // less flash on a Cortex-M4F, ~400 more instructions a QR).
            let step = if cfg!(feature = "compact") {
                f.step(k)
            } else {
                match k {
                    0 => f.step(0),
                    1 => f.step(1),
                    2 => f.step(2),
                    3 => f.step(3),
                    4 => f.step(4),
                    _ => f.step(5),
                }
            };
            if k == 0 {
                qr.scale = f.scale;
            }
            let Some((v, vtv)) = step else { break };
            *vk = v;
            *vtvk = vtv;
            qr.rank = k + 1;
        }
        qr
    }

    /// Numerical rank r.
    pub fn rank(&self) -> usize {
        self.rank
    }
    /// Dimension n of the columns.
    pub fn dim(&self) -> usize {
        self.n
    }
    /// Number of columns m.
    pub fn len(&self) -> usize {
        self.m
    }
    /// `true` when there are no columns.
    pub fn is_empty(&self) -> bool {
        self.m == 0
    }
    /// The largest column norm.
    pub fn scale(&self) -> T {
        self.scale
    }
    /// The reduced columns Qᵀ w in pivot order (column k is wrench `perm()[k]`).
    pub fn pivoted(&self) -> &[[T; MAX_DIM]] {
        self.r.get(..self.m).unwrap_or(&[])
    }
    /// The pivot order: entry k is the wrench in pivot position k.
    pub fn perm(&self) -> &[usize] {
        self.perm.get(..self.m).unwrap_or(&[])
    }

    /// The columns in coordinates of the span's first `rank` basis
    /// vectors, in the original order: column j is R's column of wrench j
    /// with rows `rank..` (the residual that counted as zero) set to zero.
    pub fn coordinates(&self) -> [[T; MAX_DIM]; W] {
        let mut out = [[T::zero(); MAX_DIM]; W];
        for (col, j) in self.pivoted().iter().zip(self.perm()) {
            if let Some(o) = out.get_mut(*j) {
                for (x, y) in o.iter_mut().zip(col.iter()).take(self.rank) {
                    *x = *y;
                }
            }
        }
        out
    }

    /// Q x = H_0 H_1 … H_{r−1} x.
    pub fn apply_q(&self, mut x: [T; MAX_DIM]) -> [T; MAX_DIM] {
        for (v, vtv) in self.v.iter().zip(self.vtv.iter()).take(self.rank).rev() {
            if *vtv > T::zero() {
                reflect_from(v, *vtv, &mut x, 0);
            }
        }
        x
    }

    /// The vector of R^n with coordinates `y` in the first `rank` basis
    /// vectors of Q: Q_r y (the same as [`Span::lift`]).
    pub fn lift(&self, y: &[T; MAX_DIM]) -> [T; MAX_DIM] {
        let x = core::array::from_fn(|i| {
            if i < self.rank {
                y.get(i).copied().unwrap_or(T::zero())
            } else {
                T::zero()
            }
        });
        self.apply_q(x)
    }

    /// The k-th column of Q (a unit vector; for k ≥ rank, in ker Gᵀ).
    pub fn basis_vector(&self, k: usize) -> [T; MAX_DIM] {
        self.apply_q(core::array::from_fn(|i| {
            if i == k { T::one() } else { T::zero() }
        }))
    }

    /// The rank and the explicit basis Q.
    pub fn span(&self) -> Span<T> {
        let mut q = [[T::zero(); MAX_DIM]; MAX_DIM];
        for (j, qj) in q.iter_mut().enumerate().take(self.n) {
            *qj = self.basis_vector(j);
        }
        Span { rank: self.rank, q }
    }

    /// c² R Rᵀ (n × n, zero beyond): c² Qᵀ G Gᵀ Q, with the eigenvalues of
    /// c² G Gᵀ. A power of two `c` near 1 / [`Qr::scale`] keeps the squares
    /// from overflowing or underflowing for wrenches of any magnitude. Each
    /// entry is the sum over the columns in pivot order; only the upper
    /// triangle is summed and then mirrored (entry (j, i) has the same terms).
    pub fn gram(&self, c: T) -> [[T; MAX_DIM]; MAX_DIM] {
        let mut g = [[T::zero(); MAX_DIM]; MAX_DIM];
        for col in self.pivoted() {
            for (i, (row, ci)) in g.iter_mut().zip(col.iter()).enumerate() {
                let (Some(row), Some(cj)) = (row.get_mut(i..), col.get(i..)) else {
                    continue;
                };
                for (e, cj) in row.iter_mut().zip(cj.iter()) {
                    *e += (c * *ci) * (c * *cj);
                }
            }
        }
        let upper = g;
        for (i, row) in g.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate().take(i) {
                *e = upper
                    .get(j)
                    .and_then(|r| r.get(i))
                    .copied()
                    .unwrap_or(T::zero());
            }
        }
        g
    }
}

/// The state of [`Qr::new`] between Householder steps: the columns (pivot
/// order), the pivot order, the squared partial norms, and the rank test.
struct Factor<'a, T> {
    a: &'a mut [[T; MAX_DIM]],
    perm: &'a mut [usize],
    sq: &'a mut [(T, T)],
    /// ‖w_j‖ of the first pivot (set at step 0).
    scale: T,
    tol_factor: T,
    recompute_below: T,
}

impl<T: Real> Factor<'_, T> {
    /// Householder step `k`: pivots the first column (k..m) of largest
    /// downdated norm into place k, and unless its exactly summed norm is at
    /// or below `tol_factor·scale` reflects it onto α e_k and applies the
    /// reflection to the later columns (rows k..6), downdating their norms.
    /// Returns the Householder vector and its vᵀv, or `None` to stop.
    #[inline(always)]
    fn step(&mut self, k: usize) -> Option<([T; MAX_DIM], T)> {
        let mut best = T::zero();
        let mut piv = None;
        for (j, (s, _)) in self.sq.get(k..).unwrap_or(&[]).iter().enumerate() {
            if *s > best {
                best = *s;
                piv = Some(k + j);
            }
        }
        let piv = piv?;
        swap(self.a, k, piv);
        swap(self.perm, k, piv);
        swap(self.sq, k, piv);
        let (col, rest) = self.a.get_mut(k..)?.split_first_mut()?;
        // The pivot's own norm is summed exactly (at k = 0 it already is):
        // it sets alpha and the rank decision.
        let pivot_sq = if k == 0 { best } else { partial_sq(col, k) };
        let norm = pivot_sq.root();
        if k == 0 {
            self.scale = norm;
        }
        if norm <= self.tol_factor * self.scale {
            return None;
        }
        // Householder vector for column k, rows k..n; H_k col = alpha e_k.
        let xk = col.get(k).copied().unwrap_or(T::zero());
        let alpha = if xk >= T::zero() { -norm } else { norm };
        let mut v = [T::zero(); MAX_DIM];
        for (i, (vi, ci)) in v.iter_mut().zip(col.iter_mut()).enumerate() {
            if i == k {
                *vi = *ci - alpha;
                *ci = alpha;
            } else if i > k {
                *vi = *ci;
                *ci = T::zero();
            }
        }
        // vᵀv = ‖x‖² − 2·alpha·x_k + alpha² = 2·norm·(norm + |x_k|).
        let vtv = T::c(2.0) * norm * (norm + xk.abs());
        if vtv > T::zero() {
            let downdate = self.sq.get_mut(k + 1..).unwrap_or(&mut []);
            for (colj, (s, e)) in rest.iter_mut().zip(downdate.iter_mut()) {
                reflect_from(&v, vtv, colj, k);
                let rkj = colj.get(k).copied().unwrap_or(T::zero());
                *s -= rkj * rkj;
                if *s <= self.recompute_below * *e {
                    *s = colj
                        .get(k + 1..)
                        .unwrap_or(&[])
                        .iter()
                        .fold(T::zero(), |acc, x| acc + *x * *x);
                    *e = *s;
                }
            }
        }
        Some((v, vtv))
    }
}

/// Σ_{i ≥ k} x_i², the squared norm of rows k..6.
#[inline(always)]
fn partial_sq<T: Real>(x: &[T; MAX_DIM], k: usize) -> T {
    x.get(k..)
        .unwrap_or(&[])
        .iter()
        .fold(T::zero(), |acc, v| acc + *v * *v)
}

/// x ← (I − 2 v vᵀ / vᵀv) x for a Householder vector zero in rows < k
/// (those rows of x are left as they are: the sums skip only zero terms;
/// k = 0 reflects the whole vector).
///
/// The division stays in the loop on purpose: taking β = 2 / vᵀv once per
/// vector was 5 % faster, but its different rounding sent one grasp of
/// near-duplicate wrenches in `tests/closure_oracle.rs` (duplicates #475)
/// to a nearly singular LP basis and an `Error::Numerical`.
#[inline(always)]
fn reflect_from<T: Real>(v: &[T; MAX_DIM], vtv: T, x: &mut [T; MAX_DIM], k: usize) {
    let (Some(v), Some(x)) = (v.get(k..), x.get_mut(k..)) else {
        return;
    };
    let s = v
        .iter()
        .zip(x.iter())
        .fold(T::zero(), |acc, (a, b)| acc + *a * *b);
    let f = T::c(2.0) * s / vtv;
    for (xi, vi) in x.iter_mut().zip(v.iter()) {
        *xi -= f * *vi;
    }
}

/// Solves the k × k system `a x = b` (row-major `a[row][col]`) by Gaussian
/// elimination with partial pivoting. Returns `(x, det)`, or `None` when a
/// pivot is at or below `rel_tol` times the largest entry of `a` (singular
/// to working precision).
pub fn solve<T: Real>(
    k: usize,
    a: [[T; MAX_SQ]; MAX_SQ],
    b: [T; MAX_SQ],
    rel_tol: T,
) -> Option<([T; MAX_SQ], T)> {
    let rhs = b.map(|x| [x]);
    let (x, det) = eliminate(k, a, rhs, rel_tol)?;
    Some((x.map(|[x]| x), det))
}

/// Inverts the k × k matrix `a` (row-major) by the elimination of [`solve`]
/// with the identity as right-hand side. Returns `(a⁻¹, det a)`, or `None`
/// when a pivot is at or below `rel_tol` times the largest entry (singular
/// to working precision).
pub fn invert<T: Real>(
    k: usize,
    a: [[T; MAX_SQ]; MAX_SQ],
    rel_tol: T,
) -> Option<([[T; MAX_SQ]; MAX_SQ], T)> {
    let eye: [[T; MAX_SQ]; MAX_SQ] = core::array::from_fn(|i| {
        core::array::from_fn(|j| if i == j { T::one() } else { T::zero() })
    });
    eliminate(k, a, eye, rel_tol)
}

/// The one dense solver of fixel-core: Gaussian elimination with partial
/// pivoting of the k × k system `a X = B` for `R` right-hand-side columns,
/// then back substitution. Returns `(X, det a)`, or `None` when a pivot is at
/// or below `rel_tol` times the largest entry of `a`.
fn eliminate<T: Real, const R: usize>(
    k: usize,
    mut a: [[T; MAX_SQ]; MAX_SQ],
    mut b: [[T; R]; MAX_SQ],
    rel_tol: T,
) -> Option<([[T; R]; MAX_SQ], T)> {
    let k = k.min(MAX_SQ);
    let mut amax = T::zero();
    for row in a.get(..k)? {
        for x in row.get(..k)? {
            amax = amax.max(x.abs());
        }
    }
    if amax == T::zero() {
        return None;
    }
    let tol = rel_tol * amax;
    let mut det = T::one();
    // Loops run over sub-slices (`get(c..k)`), not `take(k).skip(c)`
    // chains: the same operations in the same order, a third of the
    // instructions (the LP inverts its basis several times per solve).
    for c in 0..k {
        let p = pivot_row(&a, k, c, tol)?;
        if p != c {
            swap(&mut a, p, c);
            swap(&mut b, p, c);
            det = -det;
        }
        let prow = *a.get(c)?;
        let pb = *b.get(c)?;
        let piv = *prow.get(c)?;
        det *= piv;
        let ptail = prow.get(c..k)?;
        let rows = a.get_mut(c + 1..k)?.iter_mut();
        for (row, br) in rows.zip(b.get_mut(c + 1..k)?.iter_mut()) {
            let f = *row.get(c)? / piv;
            if f != T::zero() {
                for (x, y) in row.get_mut(c..k)?.iter_mut().zip(ptail) {
                    *x -= f * *y;
                }
                for (x, y) in br.iter_mut().zip(pb.iter()) {
                    *x -= f * *y;
                }
            }
        }
    }
    back_substitute(k, &a, b).map(|x| (x, det))
}

/// Back substitution of the upper-triangular k × k `u` for `R` columns of `b`.
fn back_substitute<T: Real, const R: usize>(
    k: usize,
    u: &[[T; MAX_SQ]; MAX_SQ],
    b: [[T; R]; MAX_SQ],
) -> Option<[[T; R]; MAX_SQ]> {
    let mut x = [[T::zero(); R]; MAX_SQ];
    for r in (0..k).rev() {
        let row = u.get(r)?;
        let mut s = *b.get(r)?;
        let (done, later) = x.split_at_mut(r + 1);
        for (a, xc) in row.get(r + 1..k)?.iter().zip(later.iter()) {
            for (si, xi) in s.iter_mut().zip(xc.iter()) {
                *si -= *a * *xi;
            }
        }
        let d = *row.get(r)?;
        *done.last_mut()? = s.map(|v| v / d);
    }
    Some(x)
}

/// Swaps two entries without a panic path (out-of-range indices do nothing).
#[inline]
pub fn swap<E: Copy>(a: &mut [E], i: usize, j: usize) {
    // in place through two disjoint borrows: copying the entries out and
    // back cost two memcpy calls per swap on a Cortex-M4F
    let (lo, hi) = (i.min(j), i.max(j));
    if lo == hi || hi >= a.len() {
        return;
    }
    let (head, tail) = a.split_at_mut(hi);
    if let (Some(x), Some(y)) = (head.get_mut(lo), tail.first_mut()) {
        core::mem::swap(x, y);
    }
}

/// Eigenvalues of the symmetric n × n block (n ≤ 6) of `a`, in descending
/// order: Householder reduction to tridiagonal form, then the implicit QL
/// method with Wilkinson-type shifts (eigenvalues only; Golub & Van Loan
/// §8.3, EISPACK tql1). At most 30 QL iterations per eigenvalue (2–3 are
/// typical); hitting the bound is [`crate::Error::IterationLimit`]. Written
/// here rather than taken from nalgebra because nalgebra's `SymmetricEigen`
/// keeps panic paths in a linked firmware image.
pub fn symmetric_eigenvalues<T: Real>(
    n: usize,
    a: [[T; MAX_DIM]; MAX_DIM],
) -> Result<[T; MAX_DIM], crate::Error> {
    let n = n.min(MAX_DIM);
    let (mut d, mut e) = tridiagonalize(n, a);
    tridiagonal_ql(
        Cell::from_mut(d.get_mut(..n).unwrap_or(&mut [])).as_slice_of_cells(),
        Cell::from_mut(e.get_mut(..n).unwrap_or(&mut [])).as_slice_of_cells(),
    )?;
    // Descending insertion sort of the n entries.
    for i in 1..n {
        let mut j = i;
        while j > 0 {
            let (Some(x), Some(y)) = (d.get(j - 1).copied(), d.get(j).copied()) else {
                break;
            };
            if x >= y {
                break;
            }
            swap(&mut d, j - 1, j);
            j -= 1;
        }
    }
    Ok(d)
}

/// The smallest and largest eigenvalue of the symmetric n × n block (n ≤ 6)
/// of `a`, as `(min, max)`: the tridiagonal form of
/// [`symmetric_eigenvalues`], then Laguerre's method on its characteristic
/// polynomial from outside the Gershgorin interval. For a polynomial with
/// real roots, Laguerre's iterates from above the largest root (below the
/// smallest) move monotonically to it, cubically for a simple root; a
/// cluster of roots slows it to a linear rate, so after [`LAGUERRE_STEPS`]
/// steps the full QL iteration decides instead (the same values to rounding).
pub fn extreme_eigenvalues<T: Real>(
    n: usize,
    a: [[T; MAX_DIM]; MAX_DIM],
) -> Result<(T, T), crate::Error> {
    let n = n.min(MAX_DIM);
    let (mut d, mut e) = tridiagonalize(n, a);
    let (Some(dn), Some(en)) = (d.get(..n), e.get(..n)) else {
        return Ok((T::zero(), T::zero()));
    };
    // Gershgorin interval [lo, hi] and its scale.
    let mut lo = T::zero();
    let mut hi = T::zero();
    let mut scale = T::zero();
    let mut prev = T::zero();
    for (k, (dk, ek)) in dn.iter().zip(en.iter()).enumerate() {
        let radius = prev.abs() + ek.abs();
        if k == 0 {
            lo = *dk - radius;
            hi = *dk + radius;
        } else {
            lo = lo.min(*dk - radius);
            hi = hi.max(*dk + radius);
        }
        scale = scale.max(dk.abs() + radius);
        prev = *ek;
    }
    if !(scale > T::zero()) {
        return Ok((T::zero(), T::zero()));
    }
    let margin = T::eps() * T::c(8.0) * scale;
    let e2: [T; MAX_DIM] = core::array::from_fn(|k| {
        let x = en.get(k).copied().unwrap_or(T::zero());
        x * x
    });
    let mut dd = [T::zero(); MAX_DIM];
    for (x, y) in dd.iter_mut().zip(dn.iter()) {
        *x = *y;
    }
    let (max, min) = match n {
        1 => laguerre_pair::<T, 1>(&dd, &e2, hi + margin, lo - margin),
        2 => laguerre_pair::<T, 2>(&dd, &e2, hi + margin, lo - margin),
        3 => laguerre_pair::<T, 3>(&dd, &e2, hi + margin, lo - margin),
        4 => laguerre_pair::<T, 4>(&dd, &e2, hi + margin, lo - margin),
        5 => laguerre_pair::<T, 5>(&dd, &e2, hi + margin, lo - margin),
        _ => laguerre_pair::<T, 6>(&dd, &e2, hi + margin, lo - margin),
    };
    if let (Some(min), Some(max)) = (min, max) {
        return Ok((min, max));
    }
    tridiagonal_ql(
        Cell::from_mut(d.get_mut(..n).unwrap_or(&mut [])).as_slice_of_cells(),
        Cell::from_mut(e.get_mut(..n).unwrap_or(&mut [])).as_slice_of_cells(),
    )?;
    let ev = d.get(..n).unwrap_or(&[]);
    let min = ev.iter().copied().fold(hi, |a, x| a.min(x));
    let max = ev.iter().copied().fold(lo, |a, x| a.max(x));
    Ok((min, max))
}

/// Laguerre steps per extreme eigenvalue before the QL iteration takes over
/// (a simple root takes 3–7 from the Gershgorin bound).
pub const LAGUERRE_STEPS: usize = 12;

/// The roots of f(x) = det(T − x I) next to `above`, which lies above all
/// roots, and next to `below`, which lies below all of them: (largest,
/// smallest), each by Laguerre's method on the leading N × N block of the
/// tridiagonal matrix with diagonal `d` and squared subdiagonal `e2`
/// (e2[k] = e_k², k + 1 < N; N a constant, so that the pivot loop unrolls).
///
/// The two iterations are independent, and each is one long chain of
/// divisions, so they run in lockstep: every step evaluates both in one
/// pivot loop, and the processor overlaps the two chains. A root stops
/// moving when it is found (each iterate is exactly what it would be
/// alone); a root not found after [`LAGUERRE_STEPS`] steps, or after a
/// non-finite step, is `None`.
///
/// f is evaluated through the pivots q_k = d_k − x − e2_{k−1}/q_{k−1} of
/// T − x I (no overflow), with G = f′/f = Σ q_k′/q_k and
/// H = G² − f″/f = Σ (q_k′/q_k)² − q_k″/q_k.
fn laguerre_pair<T: Real, const N: usize>(
    d: &[T; MAX_DIM],
    e2: &[T; MAX_DIM],
    above: T,
    below: T,
) -> (Option<T>, Option<T>) {
    let n = T::c(N as f64);
    // Root 0 from above (moving down), root 1 from below (moving up).
    let mut x = [above, below];
    let mut found: [Option<T>; 2] = [None, None];
    let mut live = [true, true];
    for _ in 0..LAGUERRE_STEPS {
        let mut sums = [PivotSums::<T>::new(); 2];
        let mut e2_prev = T::zero();
        for (dk, e2k) in d.iter().zip(e2.iter()).take(N) {
            for (sum, &xi) in sums.iter_mut().zip(x.iter()) {
                sum.add_pivot(*dk - xi, e2_prev);
            }
            e2_prev = *e2k;
        }
        for ((((live, found), xi), sum), upward) in live
            .iter_mut()
            .zip(found.iter_mut())
            .zip(x.iter_mut())
            .zip(sums.iter())
            .zip([false, true])
        {
            if !*live {
                continue;
            }
            let (done, root) = laguerre_update(n, *xi, sum.zero, sum.g, sum.h, upward);
            match root {
                Some(root) if done => *found = Some(root),
                Some(next) => *xi = next,
                None => {}
            }
            *live = !done;
        }
        if live == [false, false] {
            break;
        }
    }
    let [max, min] = found;
    (max, min)
}

/// The pivot recurrence of [`laguerre_pair`] at one x, pivot by pivot: of
/// the previous pivot q, inv = 1/q, r = q′/q, rr = r², s = q″/q (one
/// division per pivot), and the running sums G = Σ r and H = Σ (rr − s).
#[derive(Clone, Copy)]
struct PivotSums<T> {
    inv: T,
    r: T,
    rr: T,
    s: T,
    g: T,
    h: T,
    /// A pivot was zero: x is a root of a leading block, which outside the
    /// spectrum of T means of T itself (interlacing).
    zero: bool,
}

impl<T: Real> PivotSums<T> {
    fn new() -> Self {
        PivotSums {
            inv: T::one(),
            r: T::zero(),
            rr: T::zero(),
            s: T::zero(),
            g: T::zero(),
            h: T::zero(),
            zero: false,
        }
    }

    /// The next pivot q_k = (d_k − x) − e2_{k−1}/q_{k−1}, with
    /// t = e2_{k−1}/q_{k−1}: q_k′ = t·r − 1 and q_k″ = t·(s − 2·rr).
    #[inline(always)]
    fn add_pivot(&mut self, d_minus_x: T, e2_prev: T) {
        let t = e2_prev * self.inv;
        let qk = d_minus_x - t;
        let qkp = t * self.r - T::one();
        let qkpp = t * (self.s - T::c(2.0) * self.rr);
        self.zero |= qk == T::zero();
        self.inv = T::one() / qk;
        self.r = qkp * self.inv;
        self.rr = self.r * self.r;
        self.s = qkpp * self.inv;
        self.g += self.r;
        self.h += self.rr - self.s;
    }
}

/// One Laguerre step from `x` with G = `g` and H = `h` (of the degree-`n`
/// polynomial), moving `upward` or down: `(true, Some(root))` when x or the
/// step's end is the root, `(false, Some(next))` to go on from `next`,
/// `(true, None)` on a non-finite step.
#[inline(always)]
fn laguerre_update<T: Real>(n: T, x: T, zero: bool, g: T, h: T, upward: bool) -> (bool, Option<T>) {
    if zero {
        return (true, Some(x));
    }
    let disc = ((n - T::one()) * (n * h - g * g)).max(T::zero()).root();
    let den = if g >= T::zero() { g + disc } else { g - disc };
    let xn = x - n / den;
    if !xn.finite() {
        return (true, None);
    }
    let moved = if upward { xn > x } else { xn < x };
    if !moved {
        return (true, Some(x));
    }
    if (x - xn).abs() <= T::eps() * xn.abs() {
        return (true, Some(xn));
    }
    (false, Some(xn))
}

/// The implicit QL method on the symmetric tridiagonal matrix with
/// diagonal `d` and subdiagonal `e` (e[i] the entry (i + 1, i), the last
/// entry unused): the eigenvalues overwrite `d`, unsorted. Cells let the
/// sweeps walk neighbouring entries in pairs (`windows(2)`) without indexing.
fn tridiagonal_ql<T: Real>(d: &[Cell<T>], e: &[Cell<T>]) -> Result<(), crate::Error> {
    let n = d.len();
    for l in 0..n {
        let mut iter = 0;
        // m ≥ l: the first negligible subdiagonal entry (the block l..=m splits off).
        while let (Some(dl), Some(el)) = (d.get(l..), e.get(l..)) {
            let m = l + dl
                .windows(2)
                .zip(el.iter())
                .position(|(w, ei)| match w {
                    [a, b] => ei.get().abs() <= T::eps() * (a.get().abs() + b.get().abs()),
                    _ => true,
                })
                .unwrap_or(dl.len().saturating_sub(1));
            if m == l {
                break;
            }
            iter += 1;
            if iter > 30 {
                return Err(crate::Error::IterationLimit);
            }
            let (Some(ds), Some(es)) = (d.get(l..=m), e.get(l..=m)) else {
                break;
            };
            let (Some(d0), Some(d1), Some(dm), Some(e0), Some(em)) =
                (ds.first(), ds.get(1), ds.last(), es.first(), es.last())
            else {
                break;
            };
            // Wilkinson-type shift from the leading 2 × 2 block.
            let el = e0.get();
            let mut g = (d1.get() - d0.get()) / (T::c(2.0) * el);
            let r = (g * g + T::one()).root();
            let sr = if g >= T::zero() { r } else { -r };
            g = dm.get() - d0.get() + el / (g + sr);
            let (mut s, mut c, mut p) = (T::one(), T::one(), T::zero());
            let mut underflow = false;
            // Givens rotations chase the bulge from (m, m−1) up to (l + 1, l).
            for (dw, ew) in ds.windows(2).rev().zip(es.windows(2).rev()) {
                let ([di, di1], [ei, ei1]) = (dw, ew) else {
                    break;
                };
                let f = s * ei.get();
                let b = c * ei.get();
                let r = (f * f + g * g).root();
                ei1.set(r);
                if r == T::zero() {
                    di1.set(di1.get() - p);
                    em.set(T::zero());
                    underflow = true;
                    break;
                }
                s = f / r;
                c = g / r;
                let gg = di1.get() - p;
                let r = (di.get() - gg) * s + T::c(2.0) * c * b;
                p = s * r;
                di1.set(gg + p);
                g = c * r - b;
            }
            if underflow {
                continue;
            }
            d0.set(d0.get() - p);
            e0.set(g);
            em.set(T::zero());
        }
    }
    Ok(())
}

/// Householder reduction of the symmetric n × n block of `a` to tridiagonal
/// form: the diagonal d and the subdiagonal e (e[k] = entry (k + 1, k), zero
/// from n − 1 on). Step k reflects rows and columns k+1..n with
/// H = I − β v vᵀ: A ← H A H = A − v wᵀ − w vᵀ, with p = β A v and
/// w = p − (β pᵀv / 2) v. The kernels run on the full 6 × 6 array, with
/// zeros outside the block, and only the trailing block k+1..n is updated
/// (v and w vanish elsewhere).
// Out of line: inlined into `analyze` it measured ~90 more instructions per call.
#[inline(never)]
fn tridiagonalize<T: Real>(n: usize, a: [[T; MAX_DIM]; MAX_DIM]) -> ([T; MAX_DIM], [T; MAX_DIM]) {
    let mut a = a;
    if n < MAX_DIM {
        for (i, row) in a.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                if i >= n || j >= n {
                    *x = T::zero();
                }
            }
        }
    }
    let mut d = [T::zero(); MAX_DIM];
    let mut e = [T::zero(); MAX_DIM];
    for (k, (dk, ek)) in d.iter_mut().zip(e.iter_mut()).enumerate().take(n) {
        // The loops run over the trailing block k+1..6 only (v and w vanish
        // elsewhere, so no sum changes): six inlined copies with constant k
        // by default, one with k at run time under `compact` (as in
        // [`Qr::new`]).
        (*dk, *ek) = if cfg!(feature = "compact") {
            tridiagonal_step(&mut a, n, k)
        } else {
            match k {
                0 => tridiagonal_step(&mut a, n, 0),
                1 => tridiagonal_step(&mut a, n, 1),
                2 => tridiagonal_step(&mut a, n, 2),
                3 => tridiagonal_step(&mut a, n, 3),
                4 => tridiagonal_step(&mut a, n, 4),
                _ => tridiagonal_step(&mut a, n, 5),
            }
        };
    }
    (d, e)
}

/// Step `k` of [`tridiagonalize`]: (d_k, e_k), reflecting the trailing
/// block of `a` when rows k+2.. have anything to eliminate.
#[inline(always)]
fn tridiagonal_step<T: Real>(a: &mut [[T; MAX_DIM]; MAX_DIM], n: usize, k: usize) -> (T, T) {
    let row = a.get(k).copied().unwrap_or([T::zero(); MAX_DIM]);
    let dk = row.get(k).copied().unwrap_or(T::zero());
    let x1 = row.get(k + 1).copied().unwrap_or(T::zero());
    let Some(tail) = row.get(k + 1..) else {
        return (dk, x1);
    };
    // x = column k below the diagonal (= row k right of it).
    let norm2 = tail.iter().fold(T::zero(), |s, x| s + *x * *x);
    if k + 2 >= n || norm2 == T::zero() {
        return (dk, x1);
    }
    let norm = norm2.root();
    let alpha = if x1 >= T::zero() { -norm } else { norm };
    // v, p and w in rows k+1..6 (entry 0 is row k + 1).
    let mut v = [T::zero(); MAX_DIM];
    for (j, (vj, x)) in v.iter_mut().zip(tail.iter()).enumerate() {
        *vj = if j == 0 { *x - alpha } else { *x };
    }
    // vᵀv = 2·norm·(norm + |x1|), as in [`Qr::new`].
    let beta = T::one() / (norm * (norm + x1.abs()));
    let Some(block) = a.get_mut(k + 1..) else {
        return (dk, alpha);
    };
    let mut p = [T::zero(); MAX_DIM];
    for (pi, ai) in p.iter_mut().zip(block.iter()) {
        *pi = beta
            * ai.get(k + 1..)
                .unwrap_or(&[])
                .iter()
                .zip(v.iter())
                .fold(T::zero(), |s, (x, y)| s + *x * *y);
    }
    let len = MAX_DIM.saturating_sub(k + 1);
    let kk = T::c(0.5)
        * beta
        * p.iter()
            .zip(v.iter())
            .take(len)
            .fold(T::zero(), |s, (x, y)| s + *x * *y);
    let w: [T; MAX_DIM] = core::array::from_fn(|i| {
        p.get(i).copied().unwrap_or(T::zero()) - kk * v.get(i).copied().unwrap_or(T::zero())
    });
    for (ai, (vi, wi)) in block.iter_mut().zip(v.iter().zip(w.iter())) {
        let Some(ai) = ai.get_mut(k + 1..) else {
            continue;
        };
        for (x, (vj, wj)) in ai.iter_mut().zip(v.iter().zip(w.iter())) {
            *x -= *vi * *wj + *wi * *vj;
        }
    }
    (dk, alpha)
}

/// Partial pivoting: the row in c..k with the largest |a[row][c]|, or `None`
/// when that is at or below `tol` (singular to working precision).
fn pivot_row<T: Real>(a: &[[T; MAX_SQ]; MAX_SQ], k: usize, c: usize, tol: T) -> Option<usize> {
    let mut p = c;
    let mut best = T::zero();
    for (r, row) in a.get(c..k)?.iter().enumerate() {
        let v = row.get(c).copied().unwrap_or(T::zero()).abs();
        if v > best {
            best = v;
            p = c + r;
        }
    }
    (best > tol).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Checks G P = Q R entry by entry and the pivoting property of R:
    /// |r_kk| is at least the norm of every later column in rows k..n (up to
    /// the √eps slack of the downdated norms).
    fn check_factorization(cols: &[[f64; MAX_DIM]], n: usize) -> Qr<f64, 8> {
        let qr = Qr::<f64, 8>::new(cols, n);
        let scale = qr.scale();
        for (k, (r, &j)) in qr.pivoted().iter().zip(qr.perm()).enumerate() {
            let back = qr.apply_q(*r);
            for (x, y) in back.iter().zip(cols[j].iter()) {
                assert!(
                    (x - y).abs() <= 1e-13 * scale,
                    "column {j}: {back:?} vs {:?}",
                    cols[j]
                );
            }
            if k < qr.rank() {
                let rkk = r[k].abs();
                for later in qr.pivoted().iter().skip(k + 1) {
                    let rest = later[k..].iter().map(|x| x * x).sum::<f64>().root();
                    assert!(
                        rest <= rkk * (1.0 + 1e-7) + 1e-13 * scale,
                        "pivot {k}: {rest} > {rkk}"
                    );
                }
            }
        }
        qr
    }

    /// `solve` and `invert` are one elimination: A A⁻¹ = I, A⁻¹ b is the
    /// solution of A x = b, both give the same determinant, and a 3 × 3
    /// case matches its hand-computed inverse and determinant.
    #[test]
    #[allow(clippy::needless_range_loop)]
    fn solve_and_invert_agree() {
        let mut a = [[0.0f64; MAX_SQ]; MAX_SQ];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 9.0 } else { 0.0 };
            }
        }
        let b: [f64; MAX_SQ] = core::array::from_fn(|i| i as f64 - 2.5);
        let (inv, d1) = invert(MAX_SQ, a, 1e-12).unwrap();
        let (x, d2) = solve(MAX_SQ, a, b, 1e-12).unwrap();
        assert_eq!(d1, d2);
        for i in 0..MAX_SQ {
            let xi: f64 = (0..MAX_SQ).map(|j| inv[i][j] * b[j]).sum();
            assert!((xi - x[i]).abs() < 1e-12, "row {i}: {xi} vs {}", x[i]);
            for j in 0..MAX_SQ {
                let e: f64 = (0..MAX_SQ).map(|k| a[i][k] * inv[k][j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((e - want).abs() < 1e-12, "(A A⁻¹)[{i}][{j}] = {e}");
            }
        }
        // [[2, 1, 0], [1, 3, 1], [0, 1, 2]]: det 8, inverse (1/8)[[5, -2, 1], [-2, 4, -2], [1, -2, 5]]
        let mut m = [[0.0f64; MAX_SQ]; MAX_SQ];
        for (i, r) in [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]]
            .iter()
            .enumerate()
        {
            m[i][..3].copy_from_slice(r);
        }
        let (inv, det) = invert(3, m, 1e-12).unwrap();
        assert!((det - 8.0).abs() < 1e-14);
        let want = [[5.0, -2.0, 1.0], [-2.0, 4.0, -2.0], [1.0, -2.0, 5.0]];
        for i in 0..3 {
            for j in 0..3 {
                assert!((inv[i][j] - want[i][j] / 8.0).abs() < 1e-15);
            }
        }
        assert!(invert(3, [[0.0; MAX_SQ]; MAX_SQ], 1e-12).is_none());
    }

    #[test]
    fn pivoted_qr_reconstructs_and_pivots_on_the_largest_remaining_norm() {
        // Eight deterministic 6-D columns of different scales (full rank 6).
        let cols: [[f64; MAX_DIM]; 8] = core::array::from_fn(|j| {
            core::array::from_fn(|i| ((3 * i + 7 * j) % 11) as f64 - 5.0 + 0.1 * (i * j) as f64)
        });
        let qr = check_factorization(&cols, 6);
        assert_eq!(qr.rank(), 6);
        // Rank 3: the later columns are combinations of the first three.
        let mut deficient = cols;
        for (j, col) in deficient.iter_mut().enumerate().skip(3) {
            let t = j as f64;
            for (i, x) in col.iter_mut().enumerate() {
                *x = cols[0][i] * t - 2.0 * cols[1][i] + cols[2][i] / t;
            }
        }
        assert_eq!(check_factorization(&deficient, 6).rank(), 3);
    }

    #[test]
    fn downdated_norm_is_resummed_after_cancellation() {
        // Column 1 is column 0 plus 1e-9 e_1: after the first step its
        // downdated squared norm 1 + 1e-18 − 1 has cancelled to 0, yet its true
        // remaining norm 1e-9 is far above the rank tolerance (~1e-13), so the
        // rank is 2 only if the norm is summed again.
        let mut cols = [[0.0; MAX_DIM]; 2];
        cols[0][0] = 1.0;
        cols[1][0] = 1.0;
        cols[1][1] = 1e-9;
        let qr = check_factorization(&cols, 6);
        assert_eq!(qr.rank(), 2);
        assert!((qr.pivoted()[1][1].abs() - 1e-9).abs() <= 1e-18);
    }
}
