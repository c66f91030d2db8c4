//! A small interval arithmetic for enclosures of curves over parameter ranges.
//!
//! Every operation widens its result outward by a relative `1e-15` (plus a
//! tiny absolute amount): a stand-in for directed rounding that covers the
//! rounding error of the f64 operations used here (each is exact to within a
//! few ulps, about 2.2e-16 each). Enclosures are therefore valid up to that
//! documented model of floating-point error.

use std::ops::{Add, Mul, Neg, Sub};

/// A closed interval `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct I {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

const REL: f64 = 1e-15;
const ABS: f64 = 1e-300;

#[inline]
fn widen(lo: f64, hi: f64) -> I {
    let m = lo.abs().max(hi.abs());
    let e = m * REL + ABS;
    I {
        lo: lo - e,
        hi: hi + e,
    }
}

impl I {
    /// The degenerate interval `[x, x]`.
    pub fn point(x: f64) -> I {
        I { lo: x, hi: x }
    }
    /// `[a, b]` (ends sorted).
    pub fn new(a: f64, b: f64) -> I {
        I {
            lo: a.min(b),
            hi: a.max(b),
        }
    }
    /// Width hi − lo.
    pub fn width(self) -> f64 {
        self.hi - self.lo
    }
    /// Mid-point.
    pub fn mid(self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
    /// Intersection (the tighter of two enclosures of one quantity).
    pub fn meet(self, o: I) -> I {
        let lo = self.lo.max(o.lo);
        let hi = self.hi.min(o.hi);
        if lo <= hi { I { lo, hi } } else { self }
    }
    /// Union hull.
    pub fn join(self, o: I) -> I {
        I {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }
    /// Scales by a constant.
    pub fn scale(self, c: f64) -> I {
        if c >= 0.0 {
            widen(self.lo * c, self.hi * c)
        } else {
            widen(self.hi * c, self.lo * c)
        }
    }
    /// Adds a constant.
    pub fn shift(self, c: f64) -> I {
        widen(self.lo + c, self.hi + c)
    }
    /// Applies a non-decreasing function.
    pub fn monotone(self, f: impl Fn(f64) -> f64) -> I {
        widen(f(self.lo), f(self.hi))
    }
    /// `true` when every point is > 0.
    pub fn positive(self) -> bool {
        self.lo > 0.0
    }
    /// `true` when every point is < 0.
    pub fn negative(self) -> bool {
        self.hi < 0.0
    }
}

impl Add for I {
    type Output = I;
    fn add(self, o: I) -> I {
        widen(self.lo + o.lo, self.hi + o.hi)
    }
}
impl Sub for I {
    type Output = I;
    fn sub(self, o: I) -> I {
        widen(self.lo - o.hi, self.hi - o.lo)
    }
}
impl Neg for I {
    type Output = I;
    fn neg(self) -> I {
        I {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
}
impl Mul for I {
    type Output = I;
    fn mul(self, o: I) -> I {
        let a = self.lo * o.lo;
        let b = self.lo * o.hi;
        let c = self.hi * o.lo;
        let d = self.hi * o.hi;
        widen(a.min(b).min(c).min(d), a.max(b).max(c).max(d))
    }
}

/// The exact range of cos over `[lo, hi]` (widened as above).
pub fn cos_i(lo: f64, hi: f64) -> I {
    use std::f64::consts::{PI, TAU};
    let slack = REL * (1.0 + lo.abs() + hi.abs()) * 4.0;
    if hi - lo >= TAU {
        return I { lo: -1.0, hi: 1.0 };
    }
    let (a, b) = (lo.cos(), hi.cos());
    let mut mn = a.min(b);
    let mut mx = a.max(b);
    let m = (lo / TAU).ceil();
    if m * TAU <= hi {
        mx = 1.0;
    }
    let m = ((lo - PI) / TAU).ceil();
    if PI + m * TAU <= hi {
        mn = -1.0;
    }
    I {
        lo: (mn - slack).max(-1.0),
        hi: (mx + slack).min(1.0),
    }
}

/// The exact range of sin over `[lo, hi]`.
pub fn sin_i(lo: f64, hi: f64) -> I {
    let h = std::f64::consts::FRAC_PI_2;
    cos_i(lo - h, hi - h)
}

/// A 2-vector of intervals (an axis-aligned box).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IVec {
    /// x range.
    pub x: I,
    /// y range.
    pub y: I,
}

impl IVec {
    /// The point box.
    pub fn point(p: [f64; 2]) -> IVec {
        IVec {
            x: I::point(p[0]),
            y: I::point(p[1]),
        }
    }
    /// Componentwise intersection.
    pub fn meet(self, o: IVec) -> IVec {
        IVec {
            x: self.x.meet(o.x),
            y: self.y.meet(o.y),
        }
    }
    /// Componentwise hull.
    pub fn join(self, o: IVec) -> IVec {
        IVec {
            x: self.x.join(o.x),
            y: self.y.join(o.y),
        }
    }
    /// Rotation by +90°: (x, y) → (−y, x).
    pub fn rot90(self) -> IVec {
        IVec {
            x: -self.y,
            y: self.x,
        }
    }
    /// Scaling by a constant.
    pub fn scale(self, c: f64) -> IVec {
        IVec {
            x: self.x.scale(c),
            y: self.y.scale(c),
        }
    }
    /// Interval scaling.
    pub fn times(self, c: I) -> IVec {
        IVec {
            x: self.x * c,
            y: self.y * c,
        }
    }
    /// Sum.
    pub fn plus(self, o: IVec) -> IVec {
        IVec {
            x: self.x + o.x,
            y: self.y + o.y,
        }
    }
    /// Difference.
    pub fn minus(self, o: IVec) -> IVec {
        IVec {
            x: self.x - o.x,
            y: self.y - o.y,
        }
    }
    /// Cross product a × b = a_x b_y − a_y b_x.
    pub fn cross(self, o: IVec) -> I {
        self.x * o.y - self.y * o.x
    }
}
