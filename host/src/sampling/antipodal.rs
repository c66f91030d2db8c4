//! Parallel-jaw grasps by antipodal sampling, as Dex-Net samples them: a
//! surface point by area, a direction inside its friction cone, and the
//! line through them. The contacts are where two jaws closing along that
//! line from outside the part first touch it (material outside the point
//! blocks the jaw), and the grasp is kept when the line lies inside both
//! contacts' friction cones and the opening fits the jaws.

use super::{Candidate, Request, mu_of, stream};
use crate::solid::{Hit, Solid, V3, add, dot, norm, scale, sub, unit};
use rand::Rng;

/// One attempt: the grasp that attempt `k`'s random stream finds, if any.
pub fn attempt(solid: &Solid, req: &Request, k: usize) -> Option<Candidate> {
    let mut rng = stream(req.seed, k as u64);
    let start = solid.sample(rng.random());
    if !solid.has_normal(start.face) {
        return None;
    }
    let half = mu_of(&req.model).atan();
    let inward = scale(start.normal, -1.0);
    let axis = in_cone(inward, half, rng.random(), rng.random());
    let [a, b] = jaws(solid, start.point, axis)?;
    let width = dot(sub(b.point, a.point), axis);
    let ok = width > 1e-9 * solid.diagonal
        && width <= req.max_width
        && antipodal(axis, scale(a.normal, -1.0), scale(b.normal, -1.0), half);
    ok.then(|| Candidate {
        attempt: k,
        contacts: vec![
            (a.point, scale(a.normal, -1.0)),
            (b.point, scale(b.normal, -1.0)),
        ],
        jaw: Some((axis, width)),
    })
}

/// Whether jaws pushing along `axis` (first contact) and against it
/// (second) lie within friction cones of half-angle `half` about the
/// inward normals `n1`, `n2`.
pub fn antipodal(axis: V3, n1: V3, n2: V3, half: f64) -> bool {
    let c = half.cos();
    dot(axis, n1) >= c && dot(scale(axis, -1.0), n2) >= c
}

/// Where two jaws closing along the line through `centre` with unit
/// direction `axis` touch the part: the first from the `-axis` side, the
/// second from the `+axis` side. `None` when the line misses the part or
/// a jaw meets a triangle edge-on or from behind.
pub fn jaws(solid: &Solid, centre: V3, axis: V3) -> Option<[Hit; 2]> {
    let reach = 1.01 * solid.diagonal + norm(sub(centre, solid.com));
    let from = |s: f64| add(centre, scale(axis, s * reach));
    let a = solid.ray(from(-1.0), axis, 2.0 * reach)?;
    let back = scale(axis, -1.0);
    let b = solid.ray(from(1.0), back, 2.0 * reach)?;
    let facing = |h: &Hit, d: V3| solid.has_normal(h.face) && dot(h.normal, d) < 0.0;
    (facing(&a, axis) && facing(&b, back)).then_some([a, b])
}

/// A direction within `half` of the unit `d`, uniform over the cone's
/// solid angle, from two uniform numbers.
pub fn in_cone(d: V3, half: f64, u: f64, v: f64) -> V3 {
    let (t1, t2) = tangents(d);
    let cos_t = 1.0 - u * (1.0 - half.cos());
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = std::f64::consts::TAU * v;
    unit(add(
        scale(d, cos_t),
        add(scale(t1, sin_t * phi.cos()), scale(t2, sin_t * phi.sin())),
    ))
}

/// Two unit vectors completing the unit `d` to an orthonormal basis
/// (fixel-core's, the one its friction cones are built on).
pub fn tangents(d: V3) -> (V3, V3) {
    fixel_core::contact::tangent_basis(d)
}
