//! The scalar type: everything in fixel-core is generic over `f32` and `f64`.

use nalgebra::RealField;

/// A floating-point scalar fixel-core can compute in: `f32` (what a Cortex-M4F
/// has in hardware) or `f64` (what a workstation uses).
///
/// It is nalgebra's [`RealField`] (so `sqrt`, `abs`, `max` … resolve through
/// libm on `no_std`) plus the few constants the algorithms need, and the
/// cheaper forms fixel-core uses on its hot paths: `root` (the FPU's square
/// root on a Cortex-M4F), `max_num` and `min_num` (one comparison each).
pub trait Real: RealField + Copy + core::fmt::Debug + Default {
    /// Converts a literal (exact for the constants used here).
    fn c(x: f64) -> Self;
    /// Widens to `f64` (for reports and tests).
    fn to_f64(self) -> f64;
    /// Machine epsilon of the type.
    fn eps() -> Self;
    /// `true` when the number is neither NaN nor infinite.
    fn finite(self) -> bool;
    /// `true` for NaN.
    fn nan(self) -> bool;
    /// √x, correctly rounded. In f32 it is [`fixel_fpu::sqrt`], the FPU's
    /// instruction on a Cortex-M4F (where `sqrt` would be libm's software).
    fn root(self) -> Self;
    /// A count as a number (exact below 2^24 in f32). `T::c(n as f64)`
    /// would run two software conversions on a Cortex-M4F, whose FPU has
    /// no doubles.
    fn count(n: usize) -> Self;
    /// `(m, e)` with `x = m·2^e`, `|m|` in [0.5, 1) (libm's `frexp`), in
    /// the type's own bits: the same `e` as of `x` widened to f64.
    fn frexp(self) -> (Self, i32);
    /// `x·2^e`, rounded once (libm's `ldexp`).
    fn ldexp(self, e: i32) -> Self;
    /// IEEE 754-2008 maxNum, as `max` (libm's `fmax`) computes it, by one
    /// comparison: on a Cortex-M4F `max` is a call into libm.
    #[inline]
    fn max_num(self, y: Self) -> Self {
        if self.nan() || self < y { y } else { self }
    }
    /// IEEE 754-2008 minNum, as `min` (libm's `fmin`) computes it, by one comparison.
    #[inline]
    fn min_num(self, y: Self) -> Self {
        if y.nan() || self < y { self } else { y }
    }
}

impl Real for f32 {
    #[inline]
    fn c(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn eps() -> Self {
        f32::EPSILON
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
    #[inline]
    fn nan(self) -> bool {
        self.is_nan()
    }
    #[inline]
    fn root(self) -> Self {
        fixel_fpu::sqrt(self)
    }
    #[inline]
    fn count(n: usize) -> Self {
        n as f32
    }
    #[inline]
    fn frexp(self) -> (Self, i32) {
        libm::frexpf(self)
    }
    #[inline]
    fn ldexp(self, e: i32) -> Self {
        libm::ldexpf(self, e)
    }
}

impl Real for f64 {
    #[inline]
    fn c(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn eps() -> Self {
        f64::EPSILON
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
    #[inline]
    fn nan(self) -> bool {
        self.is_nan()
    }
    #[inline]
    fn root(self) -> Self {
        nalgebra::ComplexField::sqrt(self)
    }
    #[inline]
    fn count(n: usize) -> Self {
        n as f64
    }
    #[inline]
    fn frexp(self) -> (Self, i32) {
        libm::frexp(self)
    }
    #[inline]
    fn ldexp(self, e: i32) -> Self {
        libm::ldexp(self, e)
    }
}

/// Numerical tolerances derived from the scalar type, in one place so that
/// every module decides "zero" the same way.
pub(crate) struct Tol;

impl Tol {
    /// eps^(2/3): about 2.4e-5 in f32 and 3.7e-11 in f64. Used for pivots,
    /// optimality and feasibility of the small LPs (relative to the data's scale).
    #[inline]
    pub(crate) fn lp<T: Real>() -> T {
        // eps^(2/3), written out so that no cube root runs per call.
        if T::eps().to_f64() < 1e-10 {
            T::c(3.666852862501036e-11)
        } else {
            T::c(2.4221817870423747e-5)
        }
    }
    /// √eps, written out (on a Cortex-M4F libm's sqrtf is software).
    #[inline]
    pub(crate) fn sqrt_eps<T: Real>() -> T {
        if T::eps().to_f64() < 1e-10 {
            T::c(1.4901161193847656e-8) // 2^-26
        } else {
            T::c(3.452669830012439e-4) // 2^-11.5
        }
    }
    /// Relative rank tolerance for the column-pivoted QR, times max(n, m).
    #[inline]
    pub(crate) fn rank<T: Real>() -> T {
        T::eps() * T::c(64.0)
    }
    /// Tolerance on the closure margin t* (dimensionless, t* ≤ 1/m): a grasp
    /// whose margin is at or below this is reported as not closed.
    #[inline]
    pub(crate) fn margin<T: Real>() -> T {
        Self::lp::<T>() * T::c(10.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f32's frexp and ldexp give what the f64 path gave for every f32
    /// (the exponent of the widened value; 2^k rounded to f32), subnormals
    /// and range ends included: the f32 code no longer widens, and its
    /// results are the same.
    #[test]
    fn f32_exponents_are_the_widened_ones() {
        let mut bits: u32 = 0x1234_5678;
        let specials = [1, 2, 0x007f_ffff, 0x0080_0000, 0x3f80_0000, 0x7f7f_ffff];
        for i in 0..200_000u32 {
            bits ^= bits << 13;
            bits ^= bits >> 17;
            bits ^= bits << 5;
            let b = specials.get(i as usize).copied().unwrap_or(bits) & 0x7fff_ffff;
            let x = f32::from_bits(b);
            if x == 0.0 || !x.is_finite() {
                continue;
            }
            assert_eq!(Real::frexp(x).1, libm::frexp(f64::from(x)).1, "{x:e}");
        }
        for k in -200..200 {
            let want = libm::ldexp(1.0, k) as f32;
            assert_eq!(Real::ldexp(1.0f32, k).to_bits(), want.to_bits(), "2^{k}");
        }
        assert_eq!(<f32 as Real>::count(4096), 4096.0);
    }

    /// √eps, written out, is the square root of eps in both types.
    #[test]
    fn sqrt_eps_is_the_root_of_eps() {
        assert_eq!(Tol::sqrt_eps::<f32>(), libm::sqrtf(f32::EPSILON));
        assert_eq!(Tol::sqrt_eps::<f64>(), libm::sqrt(f64::EPSILON));
    }
}
