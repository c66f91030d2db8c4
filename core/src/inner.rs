//! Simplex grasps: force determinacy and the inner-force distribution
//! (Xiong, Ding & Wang, Thm 4, Prop. 1–2, eqs 11–15).
//!
//! A grasp of m = r + 1 wrenches spanning an r-dimensional L[G] is a
//! **simplex grasp** when they are affinely independent, i.e. the augmented
//! matrix G̃ = [G; 1ᵀ] (12), with G in orthonormal coordinates of L[G], is
//! nonsingular. Then the inner-force distribution λ = G̃⁻¹ e_{r+1} is unique
//! (the barycentric coordinates of 0 in the simplex), the grasp is relatively
//! form closed iff all λ_i > 0, the **minimax index** is (max λ, min λ) (13)
//! and the **volume measure** is m[G] = |det G̃| / r! (15).

use crate::closure::projected;
use crate::linalg::{MAX_SQ, Span, solve, span};
use crate::wrench::Wrenches;
use crate::{Error, Real};

/// A simplex grasp's inner forces and measures.
#[derive(Clone, Copy, Debug)]
pub struct SimplexGrasp<T, const W: usize> {
    /// λ (Σλ = 1, Gλ = 0), one per wrench; only the first m entries matter.
    pub lambda: [T; W],
    /// Number of wrenches m = r + 1.
    pub len: usize,
    /// max λ_i (the "maximax" part of the minimax index, eq. 13).
    pub max: T,
    /// min λ_i (eq. 13).
    pub min: T,
    /// m[G] = |det G̃| / r! (eq. 15), in orthonormal coordinates of L[G].
    pub volume: T,
}

impl<T: Real, const W: usize> SimplexGrasp<T, W> {
    /// All λ_i > 0: the simplex grasp is relatively form closed (Thm 4).
    pub fn is_closed(&self) -> bool {
        self.min > T::zero()
    }

    /// Prop. 1: the forces when wrench `index` (typically the clamp) carries
    /// `force`: λ*_i = (force / λ_index) λ_i. `None` if λ_index is not > 0.
    pub fn scaled_to(&self, index: usize, force: T) -> Option<[T; W]> {
        let li = *self.lambda.get(index.min(self.len.saturating_sub(1)))?;
        if index >= self.len || !(li > T::zero()) || !force.finite() {
            return None;
        }
        let f = force / li;
        let mut out = [T::zero(); W];
        for (o, l) in out.iter_mut().zip(self.lambda.iter()).take(self.len) {
            *o = *l * f;
        }
        Some(out)
    }
}

/// The simplex-grasp analysis, or `None` when the grasp is not a simplex grasp
/// (m ≠ r + 1, or the m wrenches are affinely dependent).
pub fn simplex_grasp<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
) -> Result<Option<SimplexGrasp<T, W>>, Error> {
    let s = span::<T, W>(g.columns(), g.dim());
    Ok(simplex_with(g, &s))
}

pub(crate) fn simplex_with<T: Real, const W: usize>(
    g: &Wrenches<T, W>,
    s: &Span<T>,
) -> Option<SimplexGrasp<T, W>> {
    let r = s.rank;
    let m = g.len();
    if r == 0 || m != r + 1 || m > MAX_SQ {
        return None;
    }
    let gr = projected(g, s);
    let mut a = [[T::zero(); MAX_SQ]; MAX_SQ];
    for (k, row) in a.iter_mut().enumerate().take(r) {
        for (x, col) in row.iter_mut().zip(gr.iter()).take(m) {
            *x = col.get(k).copied().unwrap_or(T::zero());
        }
    }
    if let Some(row) = a.get_mut(r) {
        for x in row.iter_mut().take(m) {
            *x = T::one();
        }
    }
    let mut b = [T::zero(); MAX_SQ];
    if let Some(x) = b.get_mut(r) {
        *x = T::one();
    }
    let (x, det) = solve(m, a, b, T::eps() * T::c(1e3))?;
    let mut lambda = [T::zero(); W];
    let mut max = -T::max_value()?;
    let mut min = T::max_value()?;
    for (l, xi) in lambda.iter_mut().zip(x.iter()).take(m) {
        *l = *xi;
        max = max.max(*xi);
        min = min.min(*xi);
    }
    let mut fact = T::one();
    for k in 2..=r {
        fact *= T::c(k as f64);
    }
    Some(SimplexGrasp {
        lambda,
        len: m,
        max,
        min,
        volume: det.abs() / fact,
    })
}
