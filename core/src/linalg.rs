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
/// order: Householder reduction to tridiagonal form, then the implicit QL
/// method with Wilkinson-type shifts (eigenvalues only; Golub & Van Loan
/// §8.3, EISPACK tql1). At most 30 QL iterations per eigenvalue (2–3 are
/// typical); hitting the bound is [`crate::Error::IterationLimit`]. Written
/// here rather than taken from nalgebra because nalgebra's `SymmetricEigen`
/// keeps panic paths in a linked firmware image.
pub fn symmetric_eigenvalues<T: Real>(
    n: usize,
    mut a: [[T; MAX_DIM]; MAX_DIM],
) -> Result<[T; MAX_DIM], crate::Error> {
    let n = n.min(MAX_DIM);
    let at = |a: &[[T; MAX_DIM]; MAX_DIM], i: usize, j: usize| {
        a.get(i)
            .and_then(|r| r.get(j))
            .copied()
            .unwrap_or(T::zero())
    };
    let mut d = [T::zero(); MAX_DIM];
    let mut e = [T::zero(); MAX_DIM];
    // Householder tridiagonalization of the lower triangle (rows n−1 … 1).
    for i in (1..n).rev() {
        let l = i - 1;
        let mut h = T::zero();
        if l > 0 {
            let mut scale = T::zero();
            for k in 0..=l {
                scale += at(&a, i, k).abs();
            }
            if scale == T::zero() {
                set(&mut e, i, at(&a, i, l));
            } else {
                if let Some(row) = a.get_mut(i) {
                    for x in row.iter_mut().take(l + 1) {
                        *x /= scale;
                        h += *x * *x;
                    }
                }
                let f = at(&a, i, l);
                let g = if f >= T::zero() { -h.sqrt() } else { h.sqrt() };
                set(&mut e, i, scale * g);
                h -= f * g;
                set2(&mut a, i, l, f - g);
                let mut ff = T::zero();
                for j in 0..=l {
                    let mut g = T::zero();
                    for k in 0..=j {
                        g += at(&a, j, k) * at(&a, i, k);
                    }
                    for k in (j + 1)..=l {
                        g += at(&a, k, j) * at(&a, i, k);
                    }
                    let ej = g / h;
                    set(&mut e, j, ej);
                    ff += ej * at(&a, i, j);
                }
                let hh = ff / (h + h);
                for j in 0..=l {
                    let f = at(&a, i, j);
                    let g = get(&e, j) - hh * f;
                    set(&mut e, j, g);
                    for k in 0..=j {
                        let v = at(&a, j, k) - (f * get(&e, k) + g * at(&a, i, k));
                        set2(&mut a, j, k, v);
                    }
                }
            }
        } else {
            set(&mut e, i, at(&a, i, l));
        }
        let _ = h;
    }
    for (i, di) in d.iter_mut().enumerate().take(n) {
        *di = at(&a, i, i);
    }
    // Implicit QL on (d, e): e[i] is the subdiagonal entry (i, i−1); shift down.
    for i in 1..n {
        let v = get(&e, i);
        set(&mut e, i - 1, v);
    }
    set(&mut e, n.saturating_sub(1), T::zero());
    for l in 0..n {
        let mut iter = 0;
        loop {
            let mut m = l;
            while m + 1 < n {
                let dd = get(&d, m).abs() + get(&d, m + 1).abs();
                if get(&e, m).abs() <= T::eps() * dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            iter += 1;
            if iter > 30 {
                return Err(crate::Error::IterationLimit);
            }
            let el = get(&e, l);
            let mut g = (get(&d, l + 1) - get(&d, l)) / (T::c(2.0) * el);
            let mut r = (g * g + T::one()).sqrt();
            let sr = if g >= T::zero() { r } else { -r };
            g = get(&d, m) - get(&d, l) + el / (g + sr);
            let (mut s, mut c, mut p) = (T::one(), T::one(), T::zero());
            let mut underflow = false;
            let mut i = m;
            while i > l {
                i -= 1;
                let f = s * get(&e, i);
                let b = c * get(&e, i);
                r = (f * f + g * g).sqrt();
                set(&mut e, i + 1, r);
                if r == T::zero() {
                    let v = get(&d, i + 1) - p;
                    set(&mut d, i + 1, v);
                    set(&mut e, m, T::zero());
                    underflow = true;
                    break;
                }
                s = f / r;
                c = g / r;
                let gg = get(&d, i + 1) - p;
                r = (get(&d, i) - gg) * s + T::c(2.0) * c * b;
                p = s * r;
                set(&mut d, i + 1, gg + p);
                g = c * r - b;
            }
            if underflow {
                continue;
            }
            let v = get(&d, l) - p;
            set(&mut d, l, v);
            set(&mut e, l, g);
            set(&mut e, m, T::zero());
        }
    }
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

#[inline]
fn get<T: Copy + Default>(v: &[T; MAX_DIM], i: usize) -> T {
    v.get(i).copied().unwrap_or_default()
}

#[inline]
fn set<T>(v: &mut [T; MAX_DIM], i: usize, x: T) {
    if let Some(s) = v.get_mut(i) {
        *s = x;
    }
}

#[inline]
fn set2<T>(a: &mut [[T; MAX_DIM]; MAX_DIM], i: usize, j: usize, x: T) {
    if let Some(s) = a.get_mut(i).and_then(|r| r.get_mut(j)) {
        *s = x;
    }
}

/// Inverts the k × k matrix `a` (row-major) by Gauss–Jordan elimination with
/// partial pivoting. Returns `(a⁻¹, det a)`, or `None` when a pivot is at or
/// below `rel_tol` times the largest entry (singular to working precision).
pub fn invert<T: Real>(
    k: usize,
    mut a: [[T; MAX_SQ]; MAX_SQ],
    rel_tol: T,
) -> Option<([[T; MAX_SQ]; MAX_SQ], T)> {
    let k = k.min(MAX_SQ);
    let mut inv = [[T::zero(); MAX_SQ]; MAX_SQ];
    let mut amax = T::zero();
    for (i, (row, irow)) in a.iter().zip(inv.iter_mut()).enumerate().take(k) {
        for x in row.iter().take(k) {
            amax = amax.max(x.abs());
        }
        if let Some(x) = irow.get_mut(i) {
            *x = T::one();
        }
    }
    if amax == T::zero() {
        return None;
    }
    let tol = rel_tol * amax;
    let mut det = T::one();
    for c in 0..k {
        let p = pivot_row(&a, k, c, tol)?;
        if p != c {
            swap(&mut a, p, c);
            swap(&mut inv, p, c);
            det = -det;
        }
        let piv = a.get(c)?.get(c).copied()?;
        det *= piv;
        let f = T::one() / piv;
        let prow: [T; MAX_SQ] = core::array::from_fn(|j| {
            a.get(c)
                .and_then(|r| r.get(j))
                .copied()
                .unwrap_or(T::zero())
                * f
        });
        let pinv: [T; MAX_SQ] = core::array::from_fn(|j| {
            inv.get(c)
                .and_then(|r| r.get(j))
                .copied()
                .unwrap_or(T::zero())
                * f
        });
        for (r, (row, irow)) in a.iter_mut().zip(inv.iter_mut()).enumerate().take(k) {
            if r == c {
                *row = prow;
                *irow = pinv;
                continue;
            }
            let m = row.get(c).copied().unwrap_or(T::zero());
            if m != T::zero() {
                for (x, y) in row.iter_mut().zip(prow.iter()).take(k) {
                    *x -= m * *y;
                }
                for (x, y) in irow.iter_mut().zip(pinv.iter()).take(k) {
                    *x -= m * *y;
                }
            }
        }
    }
    Some((inv, det))
}

/// Partial pivoting: the row in c..k with the largest |a[row][c]|, or `None`
/// when that is at or below `tol` (singular to working precision).
fn pivot_row<T: Real>(a: &[[T; MAX_SQ]; MAX_SQ], k: usize, c: usize, tol: T) -> Option<usize> {
    let mut p = c;
    let mut best = T::zero();
    for (r, row) in a.iter().enumerate().take(k).skip(c) {
        let v = row.get(c).copied().unwrap_or(T::zero()).abs();
        if v > best {
            best = v;
            p = r;
        }
    }
    (best > tol).then_some(p)
}
