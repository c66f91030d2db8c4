//! V-grips: two jaws seated in concave vertices of a polygonal part
//! (Gopalakrishnan & Goldberg, ICRA 2002; ALGORITHMS.md §3), and their 3-D
//! version for sheet metal, grooved jaws with plane-cone contacts (§4.2).
//!
//! A jaw of radius r seated in a concave vertex v touches both incident edges.
//! With `n1`, `n2` the **inward** unit normals of those edges (the crate's
//! convention: the direction a contact pushes the part), the jaw centre is the
//! point at distance r from both edge lines on the free side,
//! `n_k · (c − v) = −r`, and the jaw applies forces in the cone
//! `N = cone(n1, n2)` at the single point c (each contact point is `c + r n_k`,
//! and `(c + r n_k) × n_k = c × n_k`).
//!
//! **Test** (Nguyen's two-finger theorem with the normal cones, §3.2): with
//! `u = c_b − c_a`,
//! * contracting ⟺ `u ∈ int N_a` and `−u ∈ int N_b`;
//! * expanding ⟺ `−u ∈ int N_a` and `u ∈ int N_b`.
//!
//! It is O(1) and needs no LP, so a controller can run it per tick; the
//! integration tests check it against [`crate::closure()`] on the four contacts.
//!
//! **Quality** (orientation sensitivity, §3.3): relax the jaws by δ along the
//! jaw line; to first order the part's orientation can then change by at most
//! `R·δ`. [`sensitivity`] computes R by the LP (two [`crate::lp::minimize`]
//! calls per rotation axis); [`sensitivity_closed_form`] is the closed form
//! `1 / (d tan φ_min)` used as a cross-check and a quick ranking key. Lower
//! is better.
//!
//! **3-D vg-grips** ([`contacts_3d`], [`sensitivity_3d`]): each jaw has a
//! V-groove whose two cone surfaces touch each of the two hole edges at the
//! top and bottom faces of the sheet, four contacts per jaw, with normals
//! `(cos ψ n_k, ∓ sin ψ)`. Form closure ⟺ the planar projection is a v-grip
//! and 0 < ψ < 90° (checked by the LP in the tests).

use crate::contact::{Contact2, Contact3};
use crate::lp::{Columns, MAX_ROWS, Outcome, minimize};
use crate::{Error, Real};

fn cross2<T: Real>(a: [T; 2], b: [T; 2]) -> T {
    a[0] * b[1] - a[1] * b[0]
}

fn finite2<T: Real>(p: [T; 2]) -> bool {
    p[0].finite() && p[1].finite()
}

fn unit2<T: Real>(d: [T; 2]) -> Option<[T; 2]> {
    let l = (d[0] * d[0] + d[1] * d[1]).root();
    if !(l > T::zero()) || !l.finite() {
        return None;
    }
    Some([d[0] / l, d[1] / l])
}

/// A jaw seated in a concave vertex: the vertex, the inward normals of its two
/// edges, the jaw radius and the jaw centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Notch<T> {
    /// The concave vertex.
    pub vertex: [T; 2],
    /// Inward unit normals of the two incident edges (incoming edge first).
    pub normals: [[T; 2]; 2],
    /// Jaw radius r ≥ 0.
    pub radius: T,
    /// Jaw centre: at distance r from both edge lines, on the free side.
    pub centre: [T; 2],
}

impl<T: Real> Notch<T> {
    /// A jaw at `vertex` between edges with inward unit normals `n1`, `n2`.
    /// The cone they span must open by less than π (a strictly concave vertex).
    pub fn new(vertex: [T; 2], n1: [T; 2], n2: [T; 2], radius: T) -> Result<Self, Error> {
        if !(finite2(vertex) && finite2(n1) && finite2(n2) && radius.finite()) {
            return Err(Error::NonFinite { index: 0 });
        }
        if !(radius >= T::zero()) {
            return Err(Error::Parameter("jaw radius must be >= 0"));
        }
        for (i, n) in [n1, n2].iter().enumerate() {
            let l = (n[0] * n[0] + n[1] * n[1]).root();
            if l == T::zero() {
                return Err(Error::ZeroNormal { index: i });
            }
            if (l - T::one()).abs() > T::c(1e-3) {
                return Err(Error::NonUnitNormal { index: i });
            }
        }
        let det = cross2(n1, n2);
        if !(det.abs() > T::c(1e-9)) {
            return Err(Error::Parameter(
                "notch edges are parallel (interior angle 0, π or 2π)",
            ));
        }
        // Solve n1·s = −r, n2·s = −r.
        let sx = (-radius * n2[1] + radius * n1[1]) / det;
        let sy = (-n1[0] * radius + n2[0] * radius) / det;
        Ok(Notch {
            vertex,
            normals: [n1, n2],
            radius,
            centre: [vertex[0] + sx, vertex[1] + sy],
        })
    }

    /// The jaw at corner `vertex` of a boundary traversed `prev → vertex → next`
    /// with the material on the **left** (a counter-clockwise outer boundary, a
    /// clockwise hole). `Ok(None)` when the vertex is not strictly concave.
    pub fn from_corner(
        prev: [T; 2],
        vertex: [T; 2],
        next: [T; 2],
        radius: T,
    ) -> Result<Option<Self>, Error> {
        if !(finite2(prev) && finite2(vertex) && finite2(next)) {
            return Err(Error::NonFinite { index: 0 });
        }
        let d1 = unit2([vertex[0] - prev[0], vertex[1] - prev[1]])
            .ok_or(Error::Parameter("repeated vertex"))?;
        let d2 = unit2([next[0] - vertex[0], next[1] - vertex[1]])
            .ok_or(Error::Parameter("repeated vertex"))?;
        // Material on the left: a right turn is a reflex (concave) vertex.
        if !(cross2(d1, d2) < -T::c(1e-9)) {
            return Ok(None);
        }
        let n1 = [-d1[1], d1[0]];
        let n2 = [-d2[1], d2[0]];
        Notch::new(vertex, n1, n2, radius).map(Some)
    }

    /// Coordinates (α, β) of `v` in the cone basis: `v = α n1 + β n2`.
    /// `v ∈ int N` ⟺ α > 0 and β > 0.
    pub fn cone_coords(&self, v: [T; 2]) -> (T, T) {
        let [n1, n2] = self.normals;
        let det = cross2(n1, n2);
        (cross2(v, n2) / det, cross2(n1, v) / det)
    }

    /// The jaw's two frictionless contacts: the tangency points `c + r n_k`
    /// with the inward normals.
    pub fn contacts(&self) -> [Contact2<T>; 2] {
        let c = self.centre;
        let r = self.radius;
        self.normals.map(|n| Contact2 {
            p: [c[0] + r * n[0], c[1] + r * n[1]],
            n,
        })
    }

    /// Half the notch opening: the free-space angle at the vertex is
    /// `φ = 2π − interior angle`; this returns sin(φ/2).
    pub fn half_opening_sin(&self) -> T {
        // The normals are at angle π − φ apart: n1·n2 = cos(π − φ) = −cos φ.
        let [n1, n2] = self.normals;
        let cos_phi = -(n1[0] * n2[0] + n1[1] * n2[1]);
        ((T::one() - cos_phi) / T::c(2.0)).max(T::zero()).root()
    }
}

/// Which way the jaws act.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The jaws squeeze the part (move toward each other to grip).
    Contracting,
    /// The jaws push apart (e.g. inside holes).
    Expanding,
}

impl Kind {
    /// `+1` when relaxing moves the jaws apart (contracting), `−1` otherwise.
    fn relax_sign<T: Real>(self) -> T {
        match self {
            Kind::Contracting => T::one(),
            Kind::Expanding => -T::one(),
        }
    }
}

/// The result of [`test()`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Test<T> {
    /// The kind of v-grip, or `None` when the jaws do not give form closure.
    pub kind: Option<Kind>,
    /// The four cone coordinates of the unit jaw direction (u in N_a and −u in
    /// N_b), whose signs decide the test: all > 0 contracting, all < 0 expanding.
    pub coords: [T; 4],
    /// How far the decision is from a tie: the smallest |coordinate| when all
    /// four agree in sign, else the largest |coordinate| of the minority sign
    /// (negated). A grip is reported only when this exceeds the tolerance.
    pub margin: T,
}

/// The v-grip test for jaws at notches `a` and `b` (§3.2). O(1), no LP.
pub fn test<T: Real>(a: &Notch<T>, b: &Notch<T>) -> Result<Test<T>, Error> {
    let ca = a.centre;
    let cb = b.centre;
    if !(finite2(ca) && finite2(cb)) {
        return Err(Error::NonFinite { index: 0 });
    }
    let tol = T::eps() * T::c(1024.0);
    let Some(u) = unit2([cb[0] - ca[0], cb[1] - ca[1]]) else {
        return Ok(Test {
            kind: None,
            coords: [T::zero(); 4],
            margin: T::zero(),
        });
    };
    let (aa, ba) = a.cone_coords(u);
    let (ab, bb) = b.cone_coords([-u[0], -u[1]]);
    let coords = [aa, ba, ab, bb];
    let min = coords
        .iter()
        .fold(T::max_value().unwrap_or(T::c(1e300)), |m, x| m.min(*x));
    let max = coords
        .iter()
        .fold(-T::max_value().unwrap_or(T::c(1e300)), |m, x| m.max(*x));
    let (kind, margin) = if min > T::zero() {
        (Some(Kind::Contracting), min)
    } else if max < T::zero() {
        (Some(Kind::Expanding), -max)
    } else {
        (None, -(min.abs().min(max.abs())))
    };
    let kind = if margin > tol { kind } else { None };
    Ok(Test {
        kind,
        coords,
        margin,
    })
}

/// The four frictionless contacts of the jaw pair (a's two, then b's two).
pub fn contacts<T: Real>(a: &Notch<T>, b: &Notch<T>) -> [Contact2<T>; 4] {
    let [a1, a2] = a.contacts();
    let [b1, b2] = b.contacts();
    [a1, a2, b1, b2]
}

/// The linearized relaxation LP `max c·x s.t. wᵢ·x ≥ rhsᵢ` (x a free motion of
/// dimension `nv`, wᵢ the contact wrenches) is solved as its dual, which is
/// in the standard form of [`minimize`] with `nv` rows and one column per
/// contact: `min −rhsᵀλ s.t. −Σ λᵢ wᵢ = c, λ ≥ 0`. By LP duality the two
/// optima agree; the primal is unbounded (the jaws do not immobilize the part)
/// exactly when the dual is infeasible.
struct RelaxDual<'a, T> {
    nv: usize,
    w: &'a [[T; 6]],
    rhs: &'a [T],
}

impl<T: Real> Columns<T> for RelaxDual<'_, T> {
    fn rows(&self) -> usize {
        self.nv
    }
    fn cols(&self) -> usize {
        self.w.len()
    }
    fn column(&self, j: usize, out: &mut [T; MAX_ROWS]) {
        let w = self.w.get(j).copied().unwrap_or([T::zero(); 6]);
        for (i, o) in out.iter_mut().enumerate() {
            *o = if i < self.nv {
                -w.get(i).copied().unwrap_or(T::zero())
            } else {
                T::zero()
            };
        }
    }
    fn cost(&self, j: usize) -> T {
        -self.rhs.get(j).copied().unwrap_or(T::zero())
    }
}

/// max over the relaxed motions of |x_obj| (two LPs). Errors when unbounded
/// (not form closed).
fn max_abs<T: Real>(nv: usize, w: &[[T; 6]], rhs: &[T], obj: usize) -> Result<T, Error> {
    let mut best = T::zero();
    let lp = RelaxDual { nv, w, rhs };
    for sign in [T::one(), -T::one()] {
        let mut c = [T::zero(); 6];
        if let Some(x) = c.get_mut(obj) {
            *x = sign;
        }
        match minimize(&lp, c.get(..nv).unwrap_or(&[]))? {
            Outcome::Optimal { objective, .. } => best = best.max(objective),
            Outcome::Infeasible { .. } => {
                return Err(Error::Parameter(
                    "the jaws do not form a v-grip (the relaxed motion is unbounded)",
                ));
            }
            Outcome::Unbounded => return Err(Error::Numerical),
        }
    }
    Ok(best)
}

/// Orientation sensitivity R_z of a planar v-grip to first order, by LP:
/// the largest |Δθ| (radians) per unit jaw relaxation δ (length units) along
/// the jaw line. `kind` says which way the jaws relax (apart for contracting
/// grips, toward each other for expanding ones). Lower is better.
pub fn sensitivity<T: Real>(a: &Notch<T>, b: &Notch<T>, kind: Kind) -> Result<T, Error> {
    let ca = a.centre;
    let u = unit2([b.centre[0] - ca[0], b.centre[1] - ca[1]])
        .ok_or(Error::Parameter("coincident jaw centres"))?;
    let s = kind.relax_sign::<T>();
    let mut rows = [[T::zero(); 6]; 4];
    let mut rhs = [T::zero(); 4];
    for (i, c) in contacts(a, b).iter().enumerate() {
        // Positions relative to jaw a's centre (the LP is translation invariant).
        let p = [c.p[0] - ca[0], c.p[1] - ca[1]];
        if let Some(r) = rows.get_mut(i) {
            r[0] = c.n[0];
            r[1] = c.n[1];
            r[2] = cross2(p, c.n);
        }
        if i >= 2 {
            if let Some(x) = rhs.get_mut(i) {
                *x = s * (c.n[0] * u[0] + c.n[1] * u[1]);
            }
        }
    }
    max_abs(3, &rows, &rhs, 2)
}

/// The closed form `1 / (d tan φ_min)` of the planar sensitivity, with d the
/// jaw-centre distance and φ_min the smallest angle between the jaw line and
/// any of the four edge normals (folded into [0, π/2]).
pub fn sensitivity_closed_form<T: Real>(a: &Notch<T>, b: &Notch<T>) -> T {
    let du = [b.centre[0] - a.centre[0], b.centre[1] - a.centre[1]];
    let d = (du[0] * du[0] + du[1] * du[1]).root();
    let Some(u) = unit2(du) else {
        return T::max_value().unwrap_or(T::c(1e300));
    };
    // tan of the smallest angle between the line and a normal: |sin|/|cos|.
    let mut cot_max = T::zero();
    for n in a.normals.iter().chain(b.normals.iter()) {
        let c = (n[0] * u[0] + n[1] * u[1]).abs();
        let s = cross2(*n, u).abs();
        let cot = c / s.max(T::eps());
        cot_max = cot_max.max(cot);
    }
    cot_max / d
}

/// The V-groove of a 3-D jaw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Groove<T> {
    /// ψ: angle of the cone-surface normal out of the sheet plane, in radians,
    /// strictly between 0 and π/2 for closure.
    pub cone_angle: T,
    /// Half the sheet thickness: the contacts sit at z = ±h on the sheet faces.
    pub half_thickness: T,
}

/// The eight contacts of a grooved jaw pair on a sheet in the plane z = 0:
/// for each jaw and each of its two edges, an upper contact at z = +h with
/// normal `(cos ψ n, −sin ψ)` and a lower one at z = −h with `(cos ψ n, +sin ψ)`.
pub fn contacts_3d<T: Real>(
    a: &Notch<T>,
    b: &Notch<T>,
    groove: Groove<T>,
) -> Result<[Contact3<T>; 8], Error> {
    let psi = groove.cone_angle;
    let h = groove.half_thickness;
    if !(psi.finite() && h.finite() && h >= T::zero()) {
        return Err(Error::Parameter(
            "cone angle must be finite and half thickness >= 0",
        ));
    }
    let (sp, cp) = (psi.sin(), psi.cos());
    let c2 = contacts(a, b);
    let mut out = [Contact3 {
        p: [T::zero(); 3],
        n: [T::zero(); 3],
    }; 8];
    for (k, (o, c)) in out.chunks_exact_mut(2).zip(c2.iter()).enumerate() {
        let _ = k;
        if let [up, lo] = o {
            up.p = [c.p[0], c.p[1], h];
            up.n = [cp * c.n[0], cp * c.n[1], -sp];
            lo.p = [c.p[0], c.p[1], -h];
            lo.n = [cp * c.n[0], cp * c.n[1], sp];
        }
    }
    Ok(out)
}

/// First-order sensitivities of a 3-D vg-grip per unit jaw relaxation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensitivity3<T> {
    /// R_x: rotation about the jaw line.
    pub r_x: T,
    /// R_y: tilt about the in-plane axis perpendicular to the jaw line.
    pub r_y: T,
    /// R_z: rotation in the sheet plane.
    pub r_z: T,
    /// Q = max(R_x, R_y, R_z) (lower is better).
    pub q: T,
}

/// Sensitivities R_x, R_y, R_z and Q of a grooved jaw pair by LP (six LPs on
/// the 8 linearized contact constraints). Axes: x along the jaw line (a → b),
/// z normal to the sheet, y = z × x. Errors when the grip is not form closed.
pub fn sensitivity_3d<T: Real>(
    a: &Notch<T>,
    b: &Notch<T>,
    kind: Kind,
    groove: Groove<T>,
) -> Result<Sensitivity3<T>, Error> {
    let ca = a.centre;
    let u = unit2([b.centre[0] - ca[0], b.centre[1] - ca[1]])
        .ok_or(Error::Parameter("coincident jaw centres"))?;
    let s = kind.relax_sign::<T>();
    // Jaw-line frame: x = u, y = (−u_y, u_x), z = z.
    let to_frame =
        |v: [T; 3]| -> [T; 3] { [v[0] * u[0] + v[1] * u[1], -v[0] * u[1] + v[1] * u[0], v[2]] };
    let cs = contacts_3d(a, b, groove)?;
    let mut rows = [[T::zero(); 6]; 8];
    let mut rhs = [T::zero(); 8];
    for (i, c) in cs.iter().enumerate() {
        let p = to_frame([c.p[0] - ca[0], c.p[1] - ca[1], c.p[2]]);
        let n = to_frame(c.n);
        let m = [
            p[1] * n[2] - p[2] * n[1],
            p[2] * n[0] - p[0] * n[2],
            p[0] * n[1] - p[1] * n[0],
        ];
        if let Some(r) = rows.get_mut(i) {
            *r = [n[0], n[1], n[2], m[0], m[1], m[2]];
        }
        if i >= 4 {
            // Jaw b moves by s·δ along +x of the frame.
            if let Some(x) = rhs.get_mut(i) {
                *x = s * n[0];
            }
        }
    }
    let r_x = max_abs(6, &rows, &rhs, 3)?;
    let r_y = max_abs(6, &rows, &rhs, 4)?;
    let r_z = max_abs(6, &rows, &rhs, 5)?;
    Ok(Sensitivity3 {
        r_x,
        r_y,
        r_z,
        q: r_x.max(r_y).max(r_z),
    })
}
