//! Small dense linear algebra on stack arrays, sized for wrench spaces (n ≤ 6).
//!
//! nalgebra's decompositions want compile-time dimensions; here n is known only
//! at run time (1..=6) and m is a const-generic capacity, and we need an
//! explicit, documented rank tolerance. So the two kernels the closure test
//! needs are written out: a column-pivoted Householder QR (rank and an
//! orthonormal basis of span G) and Gaussian elimination with partial pivoting
//! (solve and determinant of at most 7 × 7 systems).

use crate::Real;
use crate::real::Tol;
use crate::wrench::MAX_DIM;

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
/// by Householder QR with column pivoting. A remaining column norm at or below
/// `64·eps·max(n, m)·‖largest column‖` counts as zero.
pub fn span<T: Real, const W: usize>(cols: &[[T; MAX_DIM]], n: usize) -> Span<T> {
    let n = n.min(MAX_DIM);
    let m = cols.len().min(W);
    let mut a = [[T::zero(); MAX_DIM]; W];
    for (dst, src) in a.iter_mut().zip(cols.iter()) {
        *dst = *src;
    }
    // Householder vectors v_k (entries k..n) with H_k = I − 2 v vᵀ / (vᵀv).
    let mut vs = [[T::zero(); MAX_DIM]; MAX_DIM];
    let mut rank = 0;
    let mut scale = T::zero();
    let tol_factor = Tol::rank::<T>() * T::c(n.max(m) as f64);
    for k in 0..n {
        // Pivot: the column (k..m) with the largest norm in rows k..n.
        let mut best = T::zero();
        let mut piv = None;
        for (j, col) in a.iter().enumerate().take(m).skip(k) {
            let s = col
                .iter()
                .take(n)
                .skip(k)
                .fold(T::zero(), |acc, x| acc + *x * *x);
            if s > best {
                best = s;
                piv = Some(j);
            }
        }
        let Some(piv) = piv else { break };
        let norm = best.sqrt();
        if k == 0 {
            scale = norm;
        }
        if norm <= tol_factor * scale {
            break;
        }
        swap(&mut a, k, piv);
        // Householder vector for column k, rows k..n.
        let Some(col) = a.get(k).copied() else { break };
        let alpha = if col.get(k).copied().unwrap_or(T::zero()) >= T::zero() {
            -norm
        } else {
            norm
        };
        let mut v = [T::zero(); MAX_DIM];
        for i in k..n {
            if let (Some(vi), Some(ci)) = (v.get_mut(i), col.get(i)) {
                *vi = *ci;
            }
        }
        if let Some(vk) = v.get_mut(k) {
            *vk -= alpha;
        }
        let vtv = v.iter().fold(T::zero(), |acc, x| acc + *x * *x);
        if vtv > T::zero() {
            for colj in a.iter_mut().take(m).skip(k) {
                reflect(&v, vtv, colj);
            }
        }
        if let Some(slot) = vs.get_mut(k) {
            *slot = v;
        }
        rank = k + 1;
    }
    // Q = H_0 H_1 … H_{r−1}; column j is Q e_j = H_0(H_1(…(H_{r−1} e_j))).
    let mut q = [[T::zero(); MAX_DIM]; MAX_DIM];
    for (j, qj) in q.iter_mut().enumerate().take(n) {
        let mut e = [T::zero(); MAX_DIM];
        if let Some(ej) = e.get_mut(j) {
            *ej = T::one();
        }
        for v in vs.iter().take(rank).rev() {
            let vtv = v.iter().fold(T::zero(), |acc, x| acc + *x * *x);
            if vtv > T::zero() {
                reflect(v, vtv, &mut e);
            }
        }
        *qj = e;
    }
    Span { rank, q }
}

/// x ← (I − 2 v vᵀ / vᵀv) x
#[inline]
fn reflect<T: Real>(v: &[T; MAX_DIM], vtv: T, x: &mut [T; MAX_DIM]) {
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
    mut a: [[T; MAX_SQ]; MAX_SQ],
    mut b: [T; MAX_SQ],
    rel_tol: T,
) -> Option<([T; MAX_SQ], T)> {
    let k = k.min(MAX_SQ);
    let mut amax = T::zero();
    for row in a.iter().take(k) {
        for x in row.iter().take(k) {
            amax = amax.max(x.abs());
        }
    }
    if amax == T::zero() {
        return None;
    }
    let tol = rel_tol * amax;
    let mut det = T::one();
    for c in 0..k {
        // partial pivot
        let mut p = c;
        let mut best = T::zero();
        for (r, row) in a.iter().enumerate().take(k).skip(c) {
            let v = row.get(c).copied().unwrap_or(T::zero()).abs();
            if v > best {
                best = v;
                p = r;
            }
        }
        if best <= tol {
            return None;
        }
        if p != c {
            swap(&mut a, p, c);
            swap(&mut b, p, c);
            det = -det;
        }
        let prow = *a.get(c)?;
        let pb = *b.get(c)?;
        let piv = *prow.get(c)?;
        det *= piv;
        for r in (c + 1)..k {
            let row = a.get_mut(r)?;
            let f = *row.get(c)? / piv;
            if f != T::zero() {
                for (x, y) in row.iter_mut().zip(prow.iter()).take(k).skip(c) {
                    *x -= f * *y;
                }
                let br = b.get_mut(r)?;
                *br -= f * pb;
            }
        }
    }
    // back substitution
    let mut x = [T::zero(); MAX_SQ];
    for r in (0..k).rev() {
        let row = a.get(r)?;
        let mut s = *b.get(r)?;
        for (c, xc) in x.iter().enumerate().take(k).skip(r + 1) {
            s -= *row.get(c)? * *xc;
        }
        *x.get_mut(r)? = s / *row.get(r)?;
    }
    Some((x, det))
}

/// Swaps two entries without a panic path (out-of-range indices do nothing).
#[inline]
pub fn swap<E: Copy, const N: usize>(a: &mut [E; N], i: usize, j: usize) {
    if let (Some(x), Some(y)) = (a.get(i).copied(), a.get(j).copied()) {
        if let Some(s) = a.get_mut(i) {
            *s = y;
        }
        if let Some(s) = a.get_mut(j) {
            *s = x;
        }
    }
}

/// Eigenvalues of the symmetric n × n block (n ≤ 6) of `a`, in descending
/// order, by the cyclic Jacobi method: at most 32 sweeps (each zeroes every
/// off-diagonal entry once; convergence is quadratic and 6 × 6 matrices need
/// fewer than 10), ending when the off-diagonal mass is below eps² of the
/// total. Written here rather than taken from nalgebra because nalgebra's
/// `SymmetricEigen` keeps panic paths in a linked firmware image.
pub fn symmetric_eigenvalues<T: Real>(
    n: usize,
    mut a: [[T; MAX_DIM]; MAX_DIM],
) -> Result<[T; MAX_DIM], crate::Error> {
    let n = n.min(MAX_DIM);
    let get = |a: &[[T; MAX_DIM]; MAX_DIM], i: usize, j: usize| {
        a.get(i).and_then(|r| r.get(j)).copied().unwrap_or(T::zero())
    };
    let total = {
        let mut s = T::zero();
        for i in 0..n {
            for j in 0..n {
                let v = get(&a, i, j);
                s += v * v;
            }
        }
        s
    };
    let target = total * T::eps() * T::eps();
    let mut converged = false;
    for _sweep in 0..32 {
        let mut off = T::zero();
        for i in 0..n {
            for j in (i + 1)..n {
                let v = get(&a, i, j);
                off += v * v;
            }
        }
        if off <= target {
            converged = true;
            break;
        }
        for p in 0..n {
            for q in (p + 1)..n {
                let apq = get(&a, p, q);
                if apq == T::zero() {
                    continue;
                }
                let app = get(&a, p, p);
                let aqq = get(&a, q, q);
                // Rotation angle: tan(2θ) = 2 a_pq / (a_qq − a_pp), stable form.
                let theta = (aqq - app) / (T::c(2.0) * apq);
                let sign = if theta >= T::zero() { T::one() } else { -T::one() };
                let t = sign / (theta.abs() + (theta * theta + T::one()).sqrt());
                let c = T::one() / (t * t + T::one()).sqrt();
                let s = t * c;
                for k in 0..n {
                    let akp = get(&a, k, p);
                    let akq = get(&a, k, q);
                    if let Some(r) = a.get_mut(k) {
                        if let Some(x) = r.get_mut(p) {
                            *x = c * akp - s * akq;
                        }
                        if let Some(x) = r.get_mut(q) {
                            *x = s * akp + c * akq;
                        }
                    }
                }
                for k in 0..n {
                    let apk = get(&a, p, k);
                    let aqk = get(&a, q, k);
                    if let Some(r) = a.get_mut(p) {
                        if let Some(x) = r.get_mut(k) {
                            *x = c * apk - s * aqk;
                        }
                    }
                    if let Some(r) = a.get_mut(q) {
                        if let Some(x) = r.get_mut(k) {
                            *x = s * apk + c * aqk;
                        }
                    }
                }
            }
        }
    }
    if !converged {
        return Err(crate::Error::IterationLimit);
    }
    let mut ev = [T::zero(); MAX_DIM];
    for (i, e) in ev.iter_mut().enumerate().take(n) {
        *e = get(&a, i, i);
    }
    // Descending insertion sort of the n entries.
    for i in 1..n {
        let mut j = i;
        while j > 0 {
            let (Some(x), Some(y)) = (ev.get(j - 1).copied(), ev.get(j).copied()) else { break };
            if x >= y {
                break;
            }
            swap(&mut ev, j - 1, j);
            j -= 1;
        }
    }
    Ok(ev)
}
